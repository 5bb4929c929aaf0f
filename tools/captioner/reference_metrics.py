#!/usr/bin/env python3
"""Reference values of the caption metrics for tests/it/describe_eval.rs, from independent
implementations: pycocoevalcap's Bleu(4), Rouge and Cider (pure Python; the captions are
given already tokenised, so its Java PTB tokenizer is not needed) and NLTK's meteor_score
with stemming and WordNet synonyms turned off (exact matches, as lfo's METEOR).

    pip install pycocoevalcap nltk
    python3 tools/captioner/reference_metrics.py > tests/fixtures/caption_metrics.json

Captions are tokenised as lfo does (lower case, runs of letters, digits and apostrophes).
"""

import json
import re

from nltk.translate.meteor_score import meteor_score
from pycocoevalcap.bleu.bleu import Bleu
from pycocoevalcap.cider.cider import Cider
from pycocoevalcap.rouge.rouge import Rouge


def words(text):
    return re.findall(r"[a-z0-9']+", text.lower())


class NoStem:
    def stem(self, word):
        return word


class NoWordNet:
    def synsets(self, word):
        return []


# Fixed sets: (hypothesis, [references]).
SETS = {
    "kitchen": [
        ("open the microwave door", ["open the microwave door"]),
        ("take the cup from the table", ["take the cup from the table"]),
        ("put the cup on the table", ["put the cup in the microwave"]),
        ("nothing", ["close the microwave door"]),
        ("close the microwave door", ["close the microwave door"]),
        ("take the cup", ["take the cup from the table"]),
        ("the cup take from table the", ["take the cup from the table"]),
        ("nothing", ["nothing"]),
    ],
    "multi_reference": [
        ("a man opens the door of the oven", ["a person opens the oven door", "someone opens the oven", "the man opens an oven door slowly"]),
        ("the woman puts a red cup into the microwave", ["a woman places the cup in the microwave", "she puts a cup into the microwave oven"]),
        ("someone reaches for the handle", ["a hand reaches towards the handle of the door", "the person reaches for the door handle"]),
        ("the cup is carried across the table", ["someone carries the cup over the table", "a cup is moved across the table"]),
    ],
    "baseline": [
        ("nothing", ["open the microwave door"]),
        ("nothing", ["take the cup from the table"]),
        ("nothing", ["nothing"]),
        ("nothing", ["put the cup in the microwave"]),
        ("nothing", ["nothing"]),
    ],
}


def score(pairs):
    res = {i: [" ".join(words(h))] for i, (h, _) in enumerate(pairs)}
    gts = {i: [" ".join(words(r)) for r in refs] for i, (_, refs) in enumerate(pairs)}
    bleu, _ = Bleu(4).compute_score(gts, res, verbose=0)
    rouge, _ = Rouge().compute_score(gts, res)
    cider, _ = Cider().compute_score(gts, res)
    meteors = [
        meteor_score([words(r) for r in refs], words(h), stemmer=NoStem(), wordnet=NoWordNet())
        for h, refs in pairs
    ]
    return {
        "bleu": [float(b) for b in bleu],
        "meteor": sum(meteors) / len(meteors),
        "meteor_each": meteors,
        "rouge_l": float(rouge),
        "cider": float(cider),
    }


def main():
    out = {
        "about": "caption metrics from pycocoevalcap (Bleu(4), Rouge, Cider) and NLTK meteor_score (exact matches); made by tools/captioner/reference_metrics.py",
        "sets": {
            name: {"pairs": [{"hypothesis": h, "references": refs} for h, refs in pairs], "scores": score(pairs)}
            for name, pairs in SETS.items()
        },
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
