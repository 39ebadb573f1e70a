#!/usr/bin/env python3
"""Compare two beamfmu binaries by paired runs: the wall-time ratio new/old on shipped models.

The shared 2-core hosts drift in speed by up to 2x within minutes, so the best-of-N times of
two builds measured minutes apart say little about a 5 % change. Here every pair runs the two
binaries back to back (alternating which goes first) on the same model, and the median and
quartiles of the per-pair ratios are printed: the host's slow drifts cancel within a pair.
Not part of the test command; run by hand, e.g. to compare a change against main:

    cargo build --release --features cli && cp target/release/beamfmu /tmp/new
    git stash && cargo build --release --features cli && cp target/release/beamfmu /tmp/old
    git stash pop
    python3 scripts/bench_versions.py /tmp/old /tmp/new [--pairs 30] [--only rotor]
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# the cantilever of `cargo bench --bench beam -- scaling` (benches/beam.rs), of many cubic elements
CANTILEVER = """
[model]
name = "Scaling"
[[section]]
name = "s"
stiffness = [[1e8,0,0,0,0,0],[0,4e7,0,0,0,0],[0,0,4e7,0,0,0],[0,0,0,3e3,0,0],[0,0,0,0,4e4,0],[0,0,0,0,0,7e3]]
mass = [[10,0,0,0,0,0],[0,10,0,0,0,0],[0,0,10,0,0,0],[0,0,0,3e-3,0,0],[0,0,0,0,2e-3,0],[0,0,0,0,0,1e-3]]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = {elements}
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[load]]
name = "tip"
at = "tip"
force = [0.0, 0.0, 1000.0]
[[sensor]]
name = "tip"
at = "tip"
[solver]
dt = 1.0e-5
"""


def cases(work):
    """(name, model file, simulated time, default pairs)."""
    big = work / "cantilever1000.toml"
    big.write_text(CANTILEVER.format(elements=1000))
    return [
        ("example1", ROOT / "fmu" / "LayeredCantilever" / "model.toml", 0.02, 30),
        ("rotor", ROOT / "fmu" / "Rotor" / "model.toml", 0.3, 20),
        ("cantilever1000", big, 1.6e-3, 6),
    ]


class RunError(Exception):
    pass


def wall(binary, model, t_end, out):
    start = time.perf_counter()
    run = subprocess.run([str(binary), "simulate", str(model), "--t-end", repr(t_end),
                          "--interval", "1e-3", "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if run.returncode != 0:
        raise RunError(f"{binary} on {model} exited with {run.returncode}: "
                       f"{run.stderr.strip()[-500:]}")
    return time.perf_counter() - start


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--pairs", type=int, help="pairs per model (default: per model)")
    p.add_argument("--only", choices=["example1", "rotor", "cantilever1000"],
                   help="run only this model")
    args = p.parse_args()
    if args.pairs is not None and args.pairs < 1:
        p.error("--pairs must be at least 1")
    for b in (args.old, args.new):
        if not b.is_file():
            p.error(f"no binary at {b}")
    args.old, args.new = args.old.resolve(), args.new.resolve()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        print(f"{'model':<16} {'pairs':>5} {'new/old median':>15} {'quartiles':>15} "
              f"{'old best (s)':>12} {'new best (s)':>12}")
        for name, model, t_end, pairs in cases(work):
            if args.only and args.only != name:
                continue
            pairs = args.pairs or pairs
            ratios, old_t, new_t = [], [], []
            for i in range(pairs):
                order = [(args.old, old_t), (args.new, new_t)]
                for binary, times in order if i % 2 else reversed(order):
                    times.append(wall(binary, model, t_end, work / "out.csv"))
                ratios.append(new_t[-1] / old_t[-1])
            ratios.sort()
            q1, _, q3 = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
            print(f"{name:<16} {pairs:>5} {statistics.median(ratios):>15.3f} "
                  f"{q1:>7.3f}-{q3:<7.3f} {min(old_t):>12.3f} {min(new_t):>12.3f}",
                  flush=True)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RunError as e:
        sys.exit(f"bench_versions: {e}")
