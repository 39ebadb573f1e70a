"""The arch's dynamic snap-through (fmu/ArchSnapThrough, Wang 2015 example 2): runs
`beamfmu simulate` with a ParaView series, then draws the arch's reference line before,
during and after the snap, and the crown's path against the load, to a PNG.

The load is the model's ramp P(t) = 1000 (0.85 + 0.15 t) on the crown. The jump is the first
output interval in which the crown moves by more than a tenth of the radius.

Usage: python scripts/arch_snap.py [--t-end 1.0] [--out docs/arch_snap.png]
       [--work out/arch_snap]   (takes about 10 s of CPU)
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "fmu", "ArchSnapThrough", "model.toml")
BEAMFMU = os.path.join(ROOT, "target", "release", "beamfmu")
RADIUS = 100.0
VTK_EVERY = 5  # one ParaView frame per 5 output rows (5 ms)


def load(t):
    """The crown load of the model's ramp at time t."""
    return 1000.0 * (0.85 + 0.15 * min(max(t, 0.0), 1.0))


def reference_line(vtu):
    """Deformed reference line of one .vtu frame: the points of its line cells (VTK type 3),
    in order, as an (n, 3) array."""
    piece = ET.parse(vtu).getroot().find("UnstructuredGrid/Piece")
    points = np.array(piece.find("Points/DataArray").text.split(), float).reshape(-1, 3)
    cells = {a.get("Name"): np.array(a.text.split(), int)
             for a in piece.find("Cells").findall("DataArray")}
    starts = np.concatenate(([0], cells["offsets"][:-1]))
    line = [cells["connectivity"][s:e] for s, e, k in
            zip(starts, cells["offsets"], cells["types"]) if k == 3]
    order = [line[0][0]] + [seg[-1] for seg in line]
    return points[order]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "arch_snap.png"))
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "arch_snap"))
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    table = os.path.join(args.work, "arch.csv")
    vtk = os.path.join(args.work, "vtk")
    subprocess.run([BEAMFMU, "simulate", MODEL, "--t-end", str(args.t_end), "--interval",
                    "0.001", "--out", table, "--vtk", vtk, "--vtk-every", str(VTK_EVERY),
                    "--vtk-field", "von_mises", "--stats"], check=True)
    with open(table) as f:
        rows = list(csv.reader(f))
    names, data = rows[0], np.array(rows[1:], float)
    t, u1, u2 = (data[:, names.index(c)] for c in ("time", "crown.u[1]", "crown.u[2]"))
    theta = np.degrees(data[:, names.index("crown.theta[3]")])
    jumps = np.nonzero(np.hypot(np.diff(u1), np.diff(u2)) > 0.1 * RADIUS)[0]
    if len(jumps) == 0:
        sys.exit("no snap-through before t = %g" % args.t_end)
    k = jumps[0]
    print("crown jumps between t = %.3f and %.3f s, P = %.2f to %.2f"
          % (t[k], t[k + 1], load(t[k]), load(t[k + 1])))
    after = np.searchsorted(t, (907.4 / 1000.0 - 0.85) / 0.15)
    print("at P = 907.4 (t = %.4f s) the crown has moved by (%.2f, %.2f) and turned by %.2f°"
          % (t[after], u1[after], u2[after], theta[after]))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.8))
    frames = [0, k - (k % VTK_EVERY), k + VTK_EVERY - (k % VTK_EVERY), len(t) - 1]
    frames = sorted({f - f % VTK_EVERY for f in frames})
    sweep = np.radians(np.linspace(197.5, -17.5, 200))
    ax.plot(RADIUS * np.cos(sweep), RADIUS * np.sin(sweep), "k:", lw=1, label="undeformed")
    for f in frames:
        xy = reference_line(os.path.join(vtk, "ArchSnapThrough_%06d.vtu" % (f // VTK_EVERY)))
        ax.plot(xy[:, 0], xy[:, 1], lw=1.8, label="t = %.3f s, P = %.1f" % (t[f], load(t[f])))
    ax.set_aspect("equal")
    ax.set_xlabel("x1")
    ax.set_ylabel("x2")
    ax.set_title("reference line")
    ax.legend(fontsize=8, loc="lower left")
    p = np.array([load(x) for x in t])
    bx.plot(p, -u2, label="crown −u2")
    bx.plot(p, theta, label="crown rotation θ3 (°)")
    bx.axvline(897.08, color="gray", ls="--", lw=1, label="static limit load 897.08")
    bx.axvline(907.4, color="gray", ls=":", lw=1, label="paper's snap load 907.4")
    bx.set_xlabel("crown load P")
    bx.set_title("crown against the load")
    bx.legend(fontsize=8)
    fig.suptitle("ArchSnapThrough: Wang 2015 example 2, dynamic (ρ = 1e-9)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
