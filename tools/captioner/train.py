#!/usr/bin/env python3
"""Trains lfo's motion captioner and exports it to ONNX for `lfo describe --describer onnx`.

Input: the per-segment features and reference captions that `lfo eval caption DIR --export
FILE` writes (JSON lines; see models/README.md). The model reads the kinematic features of
one segment ([N, T, D] with a mask) and the caption so far ([N, L] token ids from <bos>) and
scores the next token at every position ([N, L, V]): a per-frame MLP encoder, a GRU decoder
over the caption prefix started from the masked mean of the frames, and attention from each
decoder step to the frames. Decoding is greedy and unrolled by lfo (no Loop in the graph),
so the graph holds only operators tract runs (MatMul, Gemm, GRU, Gather, Softmax, ...).

The vocabulary is every word occurring at least five times in the training captions (as in
the paper), plus <pad>, <bos>, <eos> and <unk>.

    python3 tools/captioner/train.py FEATURES.jsonl --out models/captioner.onnx [--folds models/folds]

With --folds it also trains one model per cross-validation fold (on the other folds), for
`lfo eval caption DIR --fold-models models/folds`. CPU only; a few minutes on two cores.
"""

import argparse
import collections
import json
import os
import random
import re
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

SPECIALS = ["<pad>", "<bos>", "<eos>", "<unk>"]
PAD, BOS, EOS, UNK = 0, 1, 2, 3
MIN_COUNT = 5
MAX_TOKENS = 22


def words(text):
    """lfo's caption tokenisation: lower case, runs of letters, digits and apostrophes."""
    return re.findall(r"[a-z0-9']+", text.lower())


def load(path):
    with open(path) as f:
        header = json.loads(f.readline())
        if header.get("format") != "lfo.caption-features.v1":
            sys.exit(f"{path}: not an lfo caption feature export")
        rows = [json.loads(line) for line in f if line.strip()]
    return header, rows


def build_vocab(rows):
    counts = collections.Counter(w for r in rows for w in words(r["caption"]))
    kept = sorted((w for w, c in counts.items() if c >= MIN_COUNT), key=lambda w: (-counts[w], w))
    return SPECIALS + kept


class Captioner(nn.Module):
    def __init__(self, dim, vocab, mean, std, hidden=64, embed=32):
        super().__init__()
        self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
        self.register_buffer("inv_std", torch.tensor(1.0 / std, dtype=torch.float32))
        self.enc1 = nn.Linear(dim, hidden)
        self.enc2 = nn.Linear(hidden, hidden)
        self.init = nn.Linear(2 * hidden, hidden)
        self.embed = nn.Embedding(vocab, embed)
        self.gru = nn.GRU(embed + hidden, hidden, batch_first=True)
        self.query = nn.Linear(hidden, hidden, bias=False)
        self.out = nn.Linear(2 * hidden, vocab)

    def forward(self, features, mask, tokens):
        x = (features - self.mean) * self.inv_std
        h = torch.relu(self.enc1(x))
        h = torch.relu(self.enc2(h))  # [N, T, H]
        m = mask.unsqueeze(-1)  # [N, T, 1]
        count = m.sum(1).clamp(min=1.0)
        mean = (h * m).sum(1) / count  # [N, H]
        peak = (h * m - (1.0 - m) * 1e4).max(1).values  # [N, H]
        pooled = torch.cat([mean, peak], -1)
        h0 = torch.tanh(self.init(pooled))  # [N, H]
        e = self.embed(tokens)  # [N, L, E]
        ctx0 = mean.unsqueeze(1).expand(-1, tokens.shape[1], -1)
        y, _ = self.gru(torch.cat([e, ctx0], -1), h0.unsqueeze(0))  # [N, L, H]
        scores = torch.matmul(self.query(y), h.transpose(1, 2))  # [N, L, T]
        scores = scores + (mask.unsqueeze(1) - 1.0) * 1e4
        attn = torch.softmax(scores, -1)
        ctx = torch.matmul(attn, h)  # [N, L, H]
        return self.out(torch.cat([y, ctx], -1))  # [N, L, V]


def encode(rows, vocab, dim):
    index = {w: i for i, w in enumerate(vocab)}
    out = []
    for r in rows:
        ids = [index.get(w, UNK) for w in words(r["caption"])][: MAX_TOKENS - 1] + [EOS]
        feats = np.asarray(r["features"], dtype=np.float32).reshape(r["frames"], dim)
        out.append((feats, ids))
    return out


def batches(data, size, rng):
    order = list(range(len(data)))
    rng.shuffle(order)
    for i in range(0, len(order), size):
        chunk = [data[j] for j in order[i : i + size]]
        t = max(f.shape[0] for f, _ in chunk)
        l = max(len(ids) for _, ids in chunk)
        dim = chunk[0][0].shape[1]
        feats = np.zeros((len(chunk), t, dim), np.float32)
        mask = np.zeros((len(chunk), t), np.float32)
        inp = np.full((len(chunk), l), PAD, np.int64)
        tgt = np.full((len(chunk), l), PAD, np.int64)
        for k, (f, ids) in enumerate(chunk):
            feats[k, : f.shape[0]] = f
            mask[k, : f.shape[0]] = 1.0
            inp[k, : len(ids)] = [BOS] + ids[:-1]
            tgt[k, : len(ids)] = ids
        yield (torch.from_numpy(feats), torch.from_numpy(mask), torch.from_numpy(inp), torch.from_numpy(tgt))


def greedy(model, feats, mask):
    tokens = torch.full((feats.shape[0], 1), BOS, dtype=torch.long)
    with torch.no_grad():
        for _ in range(MAX_TOKENS):
            nxt = model(feats, mask, tokens)[:, -1].argmax(-1, keepdim=True)
            tokens = torch.cat([tokens, nxt], 1)
    return tokens[:, 1:]


def train(rows, header, vocab, epochs, seed, log):
    torch.manual_seed(seed)
    rng = random.Random(seed)
    dim = header["dim"]
    data = encode(rows, vocab, dim)
    frames = np.concatenate([f for f, _ in data])
    mean = frames.mean(0)
    std = frames.std(0) + 1e-3
    model = Captioner(dim, len(vocab), mean, std)
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, epochs)
    loss = float("nan")
    for epoch in range(epochs):
        model.train()
        total, n = 0.0, 0
        for feats, mask, inp, tgt in batches(data, 64, rng):
            logits = model(feats, mask, inp)
            l = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), tgt.reshape(-1), ignore_index=PAD)
            opt.zero_grad()
            l.backward()
            nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            total += l.item() * feats.shape[0]
            n += feats.shape[0]
        sched.step()
        loss = total / n
        if log and (epoch % 5 == 4 or epoch == epochs - 1):
            print(f"  epoch {epoch + 1}/{epochs}: loss {loss:.4f}", file=sys.stderr)
    model.eval()
    return model, loss


def export(model, header, vocab, path):
    import onnx

    dim = header["dim"]
    feats = torch.zeros(2, 7, dim)
    mask = torch.ones(2, 7)
    tokens = torch.full((2, 3), BOS, dtype=torch.long)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    torch.onnx.export(
        model,
        (feats, mask, tokens),
        tmp,
        dynamo=False,
        input_names=["features", "mask", "tokens"],
        output_names=["logits"],
        dynamic_axes={
            "features": {0: "N", 1: "T"},
            "mask": {0: "N", 1: "T"},
            "tokens": {0: "N", 1: "L"},
            "logits": {0: "N", 1: "L"},
        },
        opset_version=17,
    )
    m = onnx.load(tmp)
    stem = os.path.splitext(os.path.basename(path))[0]
    spec = header["spec"]
    meta = {
        "lfo.feature_kind": header["feature_kind"],
        "lfo.feature_rate_hz": str(spec["rate_hz"]),
        "lfo.max_frames": str(spec["max_frames"]),
        "lfo.feature_grasps": ",".join(spec["grasps"]),
        "lfo.feature_surfaces": ",".join(spec["surfaces"]),
        "lfo.vocabulary": stem + ".vocab.txt",
        "lfo.max_tokens": str(MAX_TOKENS),
    }
    del m.metadata_props[:]
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    m.producer_name = "lfo tools/captioner/train.py"
    onnx.checker.check_model(m)
    onnx.save(m, tmp)
    os.replace(tmp, path)
    vpath = os.path.join(os.path.dirname(path), stem + ".vocab.txt")
    with open(vpath + ".tmp", "w") as f:
        f.write("\n".join(vocab) + "\n")
    os.replace(vpath + ".tmp", vpath)
    ops = sorted({n.op_type for n in m.graph.node})
    return ops


def accuracy(model, rows, header, vocab):
    data = encode(rows, vocab, header["dim"])
    right = 0
    for feats, mask, _, tgt in batches(data, 256, random.Random(0)):
        out = greedy(model, feats, mask)
        for o, t in zip(out.tolist(), tgt.tolist()):
            t = [x for x in t if x != PAD]
            o = o[: o.index(EOS) + 1] if EOS in o else o
            right += o == t
    return right / max(len(data), 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("features", help="JSON lines from `lfo eval caption DIR --export FILE`")
    ap.add_argument("--out", default="models/captioner.onnx")
    ap.add_argument("--folds", help="also train one model per fold into this folder")
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    header, rows = load(args.features)
    k = header["k"]
    record = {
        "data": {
            "export": os.path.basename(args.features),
            "dataset": header.get("dataset"),
            "demos": header["demos"],
            "segments": len(rows),
            "feature_kind": header["feature_kind"],
            "feature_dim": header["dim"],
            "spec": header["spec"],
            "k": k,
        },
        "training": {"epochs": args.epochs, "seed": args.seed, "optimizer": "Adam 3e-3, cosine", "batch": 64},
        "folds": [],
    }
    if args.folds:
        for fold in range(k):
            train_rows = [r for r in rows if r["fold"] != fold]
            test_rows = [r for r in rows if r["fold"] == fold]
            vocab = build_vocab(train_rows)
            t0 = time.time()
            print(f"fold {fold}: {len(train_rows)} training segments, vocabulary {len(vocab)}", file=sys.stderr)
            model, loss = train(train_rows, header, vocab, args.epochs, args.seed + fold, True)
            export(model, header, vocab, os.path.join(args.folds, f"fold-{fold}.onnx"))
            acc = accuracy(model, test_rows, header, vocab)
            print(f"fold {fold}: held-out exact captions {acc:.3f} ({time.time() - t0:.0f} s)", file=sys.stderr)
            record["folds"].append(
                {"fold": fold, "train_segments": len(train_rows), "test_segments": len(test_rows),
                 "vocabulary": len(vocab), "final_loss": round(loss, 5), "held_out_exact": round(acc, 4)}
            )
    vocab = build_vocab(rows)
    print(f"all folds: {len(rows)} segments, vocabulary {len(vocab)}", file=sys.stderr)
    model, loss = train(rows, header, vocab, args.epochs, args.seed, True)
    ops = export(model, header, vocab, args.out)
    params = sum(p.numel() for p in model.parameters())
    record["model"] = {
        "file": os.path.basename(args.out),
        "parameters": params,
        "vocabulary": len(vocab),
        "bytes": os.path.getsize(args.out),
        "final_loss": round(loss, 5),
        "opset": 17,
        "operators": ops,
        "torch": torch.__version__,
    }
    jpath = os.path.splitext(args.out)[0] + ".json"
    with open(jpath + ".tmp", "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")
    os.replace(jpath + ".tmp", jpath)
    print(f"wrote {args.out} ({params} parameters, operators {', '.join(ops)}) and {jpath}", file=sys.stderr)


if __name__ == "__main__":
    main()
