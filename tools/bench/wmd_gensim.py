"""gensim's side of the WMD benchmark: the same sentence pairs as `cargo bench --bench
matching` (all pairs i < j of data/language/sentences.txt), tokenised as lfo does, on the
same dequantised vectors, timed with KeyedVectors.wmdistance (norm=True, like lfo's default).

    python3 tools/bench/wmd_gensim.py          # gensim only
    bash tools/bench/wmd_vs_gensim.sh          # gensim, then lfo's criterion bench
"""

import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "embeddings"))
import pydeps  # noqa: E402

pydeps.require("numpy", "gensim", "ot")
import gensim  # noqa: E402
import numpy as np  # noqa: E402
from gensim.models import KeyedVectors  # noqa: E402

import lfoemb  # noqa: E402


def main():
    words, vecs = lfoemb.read(os.path.join(pydeps.ROOT, "data", "embeddings", "glove-6b-50d-40k.lfoemb"))
    kv = KeyedVectors(vector_size=vecs.shape[1], dtype=np.float32)
    kv.add_vectors(words, vecs)
    kv.fill_norms()
    tokenize = pydeps.tokenizer()
    toks = [tokenize(s) for s in pydeps.sentences()]
    pairs = [(i, j) for i in range(len(toks)) for j in range(i + 1, len(toks))]
    for i, j in pairs[:50]:  # warm up (imports, caches)
        kv.wmdistance(toks[i], toks[j])
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for i, j in pairs:
            kv.wmdistance(toks[i], toks[j])
        best = min(best, time.perf_counter() - t0)
    print(f"gensim {gensim.__version__} wmdistance: {len(pairs)} pairs in {best * 1e3:.1f} ms "
          f"(best of 5) = {len(pairs) / best:,.0f} pairs/s, {best / len(pairs) * 1e6:.1f} us/pair")


if __name__ == "__main__":
    main()
