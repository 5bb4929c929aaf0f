#!/usr/bin/env python3
"""Runs `lfo eval chain` on a folder of demonstrations as written and on copies stripped of
their truth by tools/strip_truth.py (the Python `mcap` package), and compares the verdicts
demonstration by demonstration: they must be the same.

usage: eval_truth_apart.py LFO DIR [--scene S] [--jobs N]
Prints one JSON line: the pass rate with the truth and without it, the demonstrations whose
verdict or failure reason differ (there must be none), and the estimator's figures from the
run with truth.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from strip_truth import strip  # noqa: E402


def eval_chain(lfo, folder, scene, jobs):
    out = subprocess.run(
        [lfo, "eval", "chain", str(folder), "--scene", scene, "--json", "-j", str(jobs)],
        check=True,
        capture_output=True,
    )
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lfo")
    ap.add_argument("dir")
    ap.add_argument("--scene", default="scenes/microwave")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    src = pathlib.Path(a.dir)
    files = sorted(src.glob("*.mcap"))
    with tempfile.TemporaryDirectory() as tmp:
        bare = pathlib.Path(tmp)
        for f in files:
            strip(str(f), str(bare / f.name))
        with_truth = eval_chain(a.lfo, src, a.scene, a.jobs)
        without = eval_chain(a.lfo, bare, a.scene, a.jobs)
    # The verdict and its reason are the chain's; `failed_at` is the eval's attribution of a
    # failure to a stage, which looks at the truth's sections where there are some.
    key = lambda r: (pathlib.Path(r["file"]).name, r["pass"], r.get("reason"))
    differ = [
        x[0]
        for x, y in zip(
            sorted(map(key, with_truth["results"])), sorted(map(key, without["results"]))
        )
        if x != y
    ]
    print(
        json.dumps(
            {
                "demos": with_truth["demos"],
                "pass_rate_with_truth": with_truth["pass_rate"],
                "pass_rate_truth_stripped": without["pass_rate"],
                "verdicts_that_differ": differ,
                "failures_by_stage": with_truth["failures_by_stage"],
                "states_rate": with_truth["states_exact_rate"],
                "states_mean_edit_distance": with_truth["mean_states_edit_distance"],
                "event_timing_ms": with_truth["median_event_timing_ms"],
                "registration_mm": with_truth["median_registration_mm"],
                "registration_deg": with_truth["median_registration_deg"],
                "hinge_axis_deg": with_truth["median_axis_deg"],
                "hinge_point_cm": with_truth["median_point_cm"],
                "hinge_radius_cm": with_truth["median_radius_cm"],
            }
        )
    )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
