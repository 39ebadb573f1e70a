"""Parameter sweep on Dask: load amplitude × controller gain on the coupled cantilever.

Every variant is an independent co-simulation (scripts/coupled.py: the PidController FMU
closing a tip-velocity loop around the LayeredCantilever FMU, fixed communication step h)
with its own FMU instances, run as one Dask task. By default the tasks go to a
`dask.distributed.LocalCluster` on this machine (`--workers` processes, one thread each);
with `--scheduler ADDRESS` (e.g. tcp://10.0.0.5:8786) they go to that cluster instead: the
FMU files and this script's two modules are sent to the workers (Client.scatter,
Client.upload_file), so the workers need only Python with fmpy, numpy and dask, not this
repository. The results are gathered into one table (CSV, one row per variant) and a plot.

Usage: python scripts/sweep.py [--scheduler ADDRESS] [--workers 2] [--loads 0.5,1,1.5]
       [--gains 0,100,300,1000] [--t-end 0.02] [--h 1e-4] [--csv out/sweep.csv]
       [--plot out/sweep.png]
"""
import argparse
import csv
import hashlib
import itertools
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import coupled  # noqa: E402

ROOT = coupled.ROOT
COLUMNS = ["load_scale", "load_N", "kp", "peak_u3", "amplitude_u3", "mean_u3",
           "max_actuation", "saturated_fraction"]

# FMU files written on this worker process, by content hash
_FILES = {}


def fmu_file(data):
    """A path to the FMU whose bytes are `data` (a path is returned as it is), written once
    per process."""
    if isinstance(data, str):
        return data
    key = hashlib.sha256(data).hexdigest()
    if key not in _FILES:
        path = os.path.join(tempfile.mkdtemp(prefix="sweep-"), key[:16] + ".fmu")
        with open(path, "wb") as f:
            f.write(data)
        _FILES[key] = path
    return _FILES[key]


def run_variant(load_scale, kp, beam, controller, t_end, h, limit):
    """One variant: the tip load scaled by `load_scale`, the controller's kp (0: the
    controller's output is 0, the open loop). `beam`, `controller`: FMU paths or bytes.
    Returns a row of COLUMNS."""
    parameters = {"controller.kp": kp, "controller.actuation_min": -limit,
                  "controller.actuation_max": limit}
    r = coupled.simulate(t_end, h, beam=fmu_file(beam), controller=fmu_file(controller),
                         parameters=parameters, load_scale=load_scale)
    u3, f = r["u3"], r["actuation"]
    tail = u3[3 * len(u3) // 4:]
    return {"load_scale": load_scale, "load_N": r["load"], "kp": kp,
            "peak_u3": float(u3.max()), "amplitude_u3": float(0.5 * (tail.max() - tail.min())),
            "mean_u3": float(tail.mean()), "max_actuation": float(np.abs(f).max()),
            "saturated_fraction": float(np.mean(np.abs(f) >= limit))}


def variants(loads, gains):
    return list(itertools.product(loads, gains))


def sweep(client, loads, gains, t_end=0.02, h=1e-4, limit=1.0e4, beam=coupled.BEAM,
          controller=coupled.CONTROLLER):
    """Runs every (load, gain) variant as a task on the Dask `client`; rows in variant
    order."""
    here = os.path.dirname(os.path.abspath(__file__))
    for module in ("coupled.py", "sweep.py"):
        client.upload_file(os.path.join(here, module))
    data = []
    for path in (beam, controller):
        with open(path, "rb") as f:
            data.append(f.read())
    beam_data, controller_data = client.scatter(data, broadcast=True)
    grid = variants(loads, gains)
    futures = client.map(run_variant, [v[0] for v in grid], [v[1] for v in grid],
                         beam=beam_data, controller=controller_data, t_end=t_end, h=h,
                         limit=limit, pure=False)
    return client.gather(futures)


def sequential(loads, gains, t_end=0.02, h=1e-4, limit=1.0e4, beam=coupled.BEAM,
               controller=coupled.CONTROLLER):
    """The same variants one after the other in this process."""
    return [run_variant(load, kp, beam, controller, t_end, h, limit)
            for load, kp in variants(loads, gains)]


def local_client(workers):
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None)
    return Client(cluster)


def write_csv(rows, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(r[k]) for k in COLUMNS})


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for load in sorted({r["load_scale"] for r in rows}):
        sel = sorted((r for r in rows if r["load_scale"] == load), key=lambda r: r["kp"])
        label = f"load {sel[0]['load_N'] * 1e-3:g} kN"
        kp = [r["kp"] for r in sel]
        ax1.plot(kp, [r["peak_u3"] * 1e3 for r in sel], "o-", label=label)
        ax2.plot(kp, [r["amplitude_u3"] * 1e3 for r in sel], "o-", label=label)
    ax1.set_xlabel("kp (N·s/m)")
    ax1.set_ylabel("peak tip u3 (mm)")
    ax2.set_xlabel("kp (N·s/m)")
    ax2.set_ylabel("tip u3 amplitude, last quarter (mm)")
    ax1.legend()
    fig.suptitle("Sweep on Dask: PidController + LayeredCantilever FMUs", fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)


def numbers(text):
    return [float(x) for x in text.split(",")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", help="address of a Dask scheduler (default: a "
                        "LocalCluster on this machine)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster processes")
    parser.add_argument("--loads", type=numbers, default=[0.5, 1.0, 1.5],
                        help="tip load scales (× 89 kN)")
    parser.add_argument("--gains", type=numbers, default=[0.0, 100.0, 300.0, 1000.0],
                        help="kp values (N·s/m)")
    parser.add_argument("--t-end", type=float, default=0.02)
    parser.add_argument("--h", type=float, default=1e-4, help="communication step (s)")
    parser.add_argument("--limit", type=float, default=1.0e4, help="|actuation| limit (N)")
    parser.add_argument("--csv", default=os.path.join(ROOT, "out", "sweep.csv"))
    parser.add_argument("--plot", default=os.path.join(ROOT, "out", "sweep.png"))
    args = parser.parse_args()
    if args.scheduler:
        from dask.distributed import Client
        client = Client(args.scheduler)
    else:
        client = local_client(args.workers)
    try:
        rows = sweep(client, args.loads, args.gains, args.t_end, args.h, args.limit)
    finally:
        cluster = client.cluster
        client.close()
        if cluster is not None and not args.scheduler:
            cluster.close()
    write_csv(rows, args.csv)
    print(f"{len(rows)} variants on {args.scheduler or f'a LocalCluster of {args.workers}'}; "
          f"wrote {args.csv}")
    for r in rows:
        print(f"  load {r['load_N'] * 1e-3:7.1f} kN  kp {r['kp']:7.1f}: peak u3 "
              f"{r['peak_u3'] * 1e3:7.2f} mm, amplitude {r['amplitude_u3'] * 1e3:6.2f} mm, "
              f"max |F| {r['max_actuation'] * 1e-3:5.2f} kN")
    if args.plot:
        plot(rows, args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
