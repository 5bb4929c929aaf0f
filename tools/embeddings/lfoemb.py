"""Reading and writing lfo's compact embedding format (`.lfoemb`).

Layout, all little-endian:
    8 bytes   magic b"LFOEMB01"
    u32       count (number of words)
    u32       dim (dimensions per vector)
    count f32 per-vector scales
    count*dim i8 quantised components, vector after vector
    count x (u8 length, UTF-8 bytes) words, in the same order

A component dequantises to float32(q) * float32(scale), computed in float32; lfo's Rust
loader (src/language/embeddings.rs) does the same multiplication, so both sides see
bit-identical vectors.
"""

import struct

import numpy as np

MAGIC = b"LFOEMB01"


def quantise(vectors):
    """Per-vector int8 quantisation: scale = max|v| / 127, q = round(v / scale)."""
    vectors = np.asarray(vectors, dtype=np.float32)
    peak = np.abs(vectors).max(axis=1)
    scales = np.where(peak > 0, peak / np.float32(127.0), np.float32(1.0)).astype(np.float32)
    q = np.clip(np.rint(vectors / scales[:, None]), -127, 127).astype(np.int8)
    return q, scales


def dequantise(q, scales):
    """The float32 vectors lfo uses."""
    return q.astype(np.float32) * scales.astype(np.float32)[:, None]


def write(path, words, q, scales):
    count, dim = q.shape
    with open(path, "wb") as f:
        f.write(MAGIC)
        f.write(struct.pack("<II", count, dim))
        f.write(scales.astype("<f4").tobytes())
        f.write(q.astype(np.int8).tobytes())
        for w in words:
            b = w.encode("utf-8")
            if len(b) > 255:
                raise ValueError(f"word too long for the format: {w!r}")
            f.write(struct.pack("<B", len(b)))
            f.write(b)


def read(path):
    """Returns (words, dequantised float32 vectors)."""
    data = open(path, "rb").read()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not an lfoemb file")
    count, dim = struct.unpack_from("<II", data, 8)
    off = 16
    scales = np.frombuffer(data, dtype="<f4", count=count, offset=off)
    off += 4 * count
    q = np.frombuffer(data, dtype=np.int8, count=count * dim, offset=off).reshape(count, dim)
    off += count * dim
    words = []
    for _ in range(count):
        n = data[off]
        words.append(data[off + 1 : off + 1 + n].decode("utf-8"))
        off += 1 + n
    if off != len(data):
        raise ValueError(f"{path}: {len(data) - off} trailing bytes")
    return words, dequantise(q, scales)
