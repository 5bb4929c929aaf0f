#!/usr/bin/env python3
"""Writes a copy of an MCAP demonstration with its truth removed, using the Python `mcap`
package (independent of lfo): every channel under /truth/ is left out, and every metadata
key that starts with "truth." is dropped from the /lfo/metadata message. Everything else
(schemas, channels, messages, their times) is copied as it is.

usage: strip_truth.py IN.mcap OUT.mcap
Prints a JSON summary: the channels and keys removed, the messages kept.
"""
import json
import sys

from mcap.reader import make_reader
from mcap.writer import Writer


def strip(src, dst):
    removed_topics = set()
    removed_keys = []
    kept = 0
    with open(src, "rb") as f, open(dst, "wb") as out:
        reader = make_reader(f)
        header = reader.get_header()
        writer = Writer(out)
        writer.start(profile=header.profile, library=header.library)
        schema_ids = {}
        channel_ids = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.topic.startswith("/truth/"):
                removed_topics.add(channel.topic)
                continue
            if channel.id not in channel_ids:
                sid = 0
                if schema is not None:
                    if schema.id not in schema_ids:
                        schema_ids[schema.id] = writer.register_schema(
                            name=schema.name, encoding=schema.encoding, data=schema.data
                        )
                    sid = schema_ids[schema.id]
                channel_ids[channel.id] = writer.register_channel(
                    topic=channel.topic,
                    message_encoding=channel.message_encoding,
                    schema_id=sid,
                    metadata=dict(channel.metadata),
                )
            data = message.data
            if channel.topic == "/lfo/metadata":
                body = json.loads(data)
                extra = body.get("extra", {})
                for k in sorted(extra):
                    if k.startswith("truth."):
                        removed_keys.append(k)
                        del extra[k]
                data = json.dumps(body).encode()
            writer.add_message(
                channel_ids[channel.id],
                log_time=message.log_time,
                data=data,
                publish_time=message.publish_time,
                sequence=message.sequence,
            )
            kept += 1
        writer.finish()
    return {
        "removed_topics": sorted(removed_topics),
        "removed_keys": removed_keys,
        "kept_messages": kept,
    }


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    print(json.dumps(strip(sys.argv[1], sys.argv[2])))
