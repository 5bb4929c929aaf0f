#!/usr/bin/env python3
"""Reads an MCAP file with the Python `mcap` package (independent of lfo) and prints a JSON
summary: per topic the schema name, encodings and message count; the first right-hand
message; the instructions; and how many JSON messages parsed and matched their schema's
required fields."""
import json
import sys

from mcap.reader import make_reader


def main(path):
    topics = {}
    first_right = None
    instructions = None
    messages = 0
    validated = 0
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            messages += 1
            t = topics.setdefault(
                channel.topic,
                {
                    "schema": schema.name if schema else None,
                    "schema_encoding": schema.encoding if schema else None,
                    "message_encoding": channel.message_encoding,
                    "count": 0,
                },
            )
            t["count"] += 1
            if channel.message_encoding == "json":
                body = json.loads(message.data)
                required = []
                if schema and schema.encoding == "jsonschema":
                    required = json.loads(schema.data).get("required", [])
                if all(k in body for k in required):
                    validated += 1
                if channel.topic == "/lfo/hand/right" and first_right is None:
                    first_right = body
                if channel.topic == "/lfo/instructions":
                    instructions = body["instructions"]
    json.dump(
        {
            "topics": topics,
            "first_right": first_right,
            "instructions": instructions,
            "messages": messages,
            "messages_validated": validated,
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main(sys.argv[1])
