#!/usr/bin/env bash
# WMD pairs per second, gensim 4.4 against lfo, on the same pairs and vectors.
# Run from anywhere; needs python3 with pip (gensim and POT are installed into build/pydeps).
set -euo pipefail
cd "$(dirname "$0")/../.."
python3 tools/bench/wmd_gensim.py
cargo bench --bench matching -- wmd/
