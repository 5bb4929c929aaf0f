"""Small word-vector files written by gensim, to test lfo's loaders against an independent
writer.

    python3 tools/embeddings/gensim_formats.py      # from the repository root

Takes the first 100 words of lfo's embedded vectors (dequantised, as lfo reads them) and
writes them with gensim 4.4's `KeyedVectors.save_word2vec_format` as word2vec binary
(tests/fixtures/gensim-100.bin) and word2vec text (tests/fixtures/gensim-100.txt), plus the
same text without its header line, as GloVe publishes (tests/fixtures/glove-100.txt).
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import pydeps  # noqa: E402

pydeps.require("numpy", "gensim")
import numpy as np  # noqa: E402
from gensim.models import KeyedVectors  # noqa: E402

import lfoemb  # noqa: E402


def main():
    words, vecs = lfoemb.read(os.path.join(pydeps.ROOT, "data", "embeddings", "glove-6b-50d-40k.lfoemb"))
    kv = KeyedVectors(vector_size=vecs.shape[1], dtype=np.float32)
    kv.add_vectors(words[:100], vecs[:100])
    out = os.path.join(pydeps.ROOT, "tests", "fixtures")
    os.makedirs(out, exist_ok=True)
    kv.save_word2vec_format(os.path.join(out, "gensim-100.bin"), binary=True)
    kv.save_word2vec_format(os.path.join(out, "gensim-100.txt"), binary=False)
    with open(os.path.join(out, "gensim-100.txt"), encoding="utf-8") as f:
        lines = f.readlines()
    with open(os.path.join(out, "glove-100.txt"), "w", encoding="utf-8") as f:
        f.writelines(lines[1:])
    print(f"wrote {out}/gensim-100.bin, gensim-100.txt, glove-100.txt")


if __name__ == "__main__":
    main()
