#!/usr/bin/env python3
"""Peer benchmark by hand: beamfmu against exudyn on P2, side by side in one run.

P2 (scripts/peers/problems.py): a 1 m steel cantilever, 20 x 20 mm, a 1000 N transverse tip
step load held for 1 s, no damping. Every run is one whole process timed by its wall time
(best of --repeat); its accuracy is the RMS of the tip deflection history u_y(t) against a
converged reference (beamfmu radau3, 20 cubic elements, dt = 5e-5; checked by halving dt,
doubling the elements and against a fine exudyn run; cached in out/peers/).

Also measured: the time per step against the element count, the shipped Rotor (fixed and
error-controlled steps) and example 1 (LayeredCantilever), as wall times and real-time factors.

A full run writes docs/benchmarks.md and docs/benchmarks.png (its data in
out/peers/results.json); --quick or --only runs write them to out/peers/ instead (data in
results_partial.json), so that the committed pages always come from one complete run.

usage: python3 scripts/bench_peers.py [--quick] [--only beamfmu|exudyn|scaling|fmus]
           [--repeat N] [--beamfmu PATH] [--rebuild-reference] [--timeout S] [--report-only]

The script creates .venv-peers (exudyn, numpy, matplotlib from PyPI) and re-runs itself there.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PEERS = ROOT / "scripts" / "peers"
VENV = ROOT / ".venv-peers"
OUT = ROOT / "out" / "peers"
DOCS = ROOT / "docs"
P2_MODEL = PEERS / "p2.toml"
ROTOR_MODEL = ROOT / "fmu" / "Rotor" / "model.toml"
EXAMPLE1_MODEL = ROOT / "fmu" / "LayeredCantilever" / "model.toml"
PACKAGES = ["exudyn", "numpy", "matplotlib"]

T_END = 1.0                # P2 span (s)
GRID = 1e-3                # output interval of the P2 runs (s): the common time grid
RMS_BAR = 8e-4             # accuracy bar of the speed goals (m)
TIP = "tip.u[2]"           # beamfmu CSV column of the tip deflection along y
ROTOR_COLUMN = "disk.u[3]"
ROTOR_BAR = 1e-4           # adaptive rotor: max |u3 - reference| within this fraction of the peak

# the reference and its two checks: (integrator, elements, order, dt, output interval)
REFERENCE = dict(integrator="radau3", elements=20, order=3, dt=5e-5, interval=1e-4)
REFERENCE_EXUDYN = (80, 1e-4)   # the exudyn cross-check: elements, dt
EXUDYN_README = (10, 1e-4)      # the exudyn setting of the peer benchmarks' README
SCALING_DT = 1e-5


class BenchError(Exception):
    """A failed step of the benchmark, with a message for the user."""


def ensure_venv():
    """Re-execute this script in .venv-peers, creating it and installing PACKAGES if missing."""
    if Path(sys.prefix).resolve() == VENV.resolve():
        return
    python = VENV / "bin" / "python"
    if not python.exists():
        print(f"creating {VENV} (Python {platform.python_version()})", file=sys.stderr)
        check_call([sys.executable, "-m", "venv", str(VENV)], "creating the virtual environment")
    probe = subprocess.run([str(python), "-c", "import " + ", ".join(PACKAGES)],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        print(f"installing {' '.join(PACKAGES)} into {VENV}", file=sys.stderr)
        check_call([str(python), "-m", "pip", "install", *PACKAGES],
                   "pip install (does exudyn have a wheel for this Python? "
                   "try `pip download --no-deps exudyn`)")
    os.execv(str(python), [str(python), str(Path(__file__).resolve()), *sys.argv[1:]])


def check_call(cmd, what):
    """Run cmd with its output on the terminal; raise BenchError naming `what` if it fails."""
    try:
        code = subprocess.run(cmd).returncode
    except OSError as e:
        raise BenchError(f"{what}: {e}") from e
    if code != 0:
        raise BenchError(f"{what} failed (exit code {code}): {shlex.join(map(str, cmd))}")


if __name__ == "__main__":
    try:
        ensure_venv()
    except BenchError as err:
        sys.exit(f"error: {err}")

import numpy as np  # noqa: E402  (after the virtual environment is in place)


@dataclass
class Run:
    """One finished process: wall and CPU time (s) and its captured output."""
    wall: float
    cpu: float
    stdout: str
    stderr: str


@dataclass
class Ctx:
    """What every run needs: the binary (a copy of origin), repeats, timeout, --stats support,
    a scratch directory; failures collects the runs that failed."""
    binary: Path
    origin: Path
    repeat: int
    timeout: float
    work: Path
    stats: bool = False
    failures: list = field(default_factory=list)


# ---------------------------------------------------------------- processes and timing

def run_process(cmd, timeout, env=None):
    """Run cmd to the end; return a Run, or raise BenchError on a timeout or a nonzero exit."""
    cmd = [str(c) for c in cmd]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired as e:
        raise BenchError(f"timed out after {timeout:g} s: {shlex.join(cmd)}") from e
    except OSError as e:
        raise BenchError(f"cannot run {shlex.join(cmd)}: {e}") from e
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise BenchError(f"exit code {proc.returncode}: {shlex.join(cmd)}\n"
                         f"{proc.stderr.strip()[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Run(wall, cpu, proc.stdout, proc.stderr)


def best_of(ctx, cmd, env=None, repeat=None):
    """Run cmd `repeat` (default ctx.repeat) times; return the run of least wall time."""
    runs = [run_process(cmd, ctx.timeout, env) for _ in range(repeat or ctx.repeat)]
    return min(runs, key=lambda r: r.wall)


# ---------------------------------------------------------------- beamfmu models and runs

def toml_value(value):
    """A Python value as a TOML literal (bool, int, float or string)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return json.dumps(value)


def edit_model(text, changes):
    """Return the model text with `changes` {(table, key): value} set in its [table] tables.

    Keys present in the table are replaced in place; missing ones are appended to it.
    Only plain tables ([solver], [beam]) are edited, never arrays of tables ([[...]]).
    """
    pending = dict(changes)
    lines, table = [], None

    def flush():
        for (tab, key), value in list(pending.items()):
            if tab == table:
                lines.append(f"{key} = {toml_value(value)}")
                del pending[(tab, key)]

    for line in text.splitlines():
        header = re.match(r"^\s*\[([^\[\]]+)\]\s*(#.*)?$", line)
        if header or line.lstrip().startswith("[["):
            flush()
            table = header.group(1).strip() if header else None
        else:
            key = re.match(r"^\s*([A-Za-z0-9_]+)\s*=", line)
            if key and (table, key.group(1)) in pending:
                line = f"{key.group(1)} = {toml_value(pending.pop((table, key.group(1))))}"
        lines.append(line)
    flush()
    if pending:
        missing = ", ".join(f"[{t}] {k}" for t, k in pending)
        raise BenchError(f"the model has no table for {missing}")
    return "\n".join(lines) + "\n"


def write_variant(ctx, base, name, changes):
    """Write base (a model file) with `changes` applied as ctx.work/name.toml; return its path."""
    path = ctx.work / f"{name}.toml"
    path.write_text(edit_model(base.read_text(), changes))
    return path


def p2_variant(ctx, name, integrator, dt=None, elements=5, order=3, adaptive=None):
    """A P2 model: fixed dt, or adaptive = (tolerance, atol or None, error_norm or None)
    error-controlled steps."""
    changes = {("solver", "integrator"): integrator, ("beam", "elements"): elements,
               ("beam", "order"): order}
    if dt is not None:
        changes[("solver", "dt")] = dt
    if adaptive:
        tolerance, atol, norm = adaptive
        changes[("solver", "adaptive")] = True
        changes[("solver", "tolerance")] = tolerance
        if atol is not None:
            changes[("solver", "atol")] = atol
        if norm is not None:
            changes[("solver", "error_norm")] = norm
    return write_variant(ctx, P2_MODEL, name, changes)


def simulate_cmd(ctx, model, out_csv, t_end=None, interval=None):
    """The `beamfmu simulate` command line (with --stats when the binary supports it)."""
    cmd = [ctx.binary, "simulate", model, "--out", out_csv]
    if t_end is not None:
        cmd += ["--t-end", repr(t_end)]
    if interval is not None:
        cmd += ["--interval", repr(interval)]
    return cmd + (["--stats"] if ctx.stats else [])


def supports_stats(binary, work, timeout):
    """Whether `beamfmu simulate` accepts --stats (tried once on two steps of P2)."""
    cmd = [binary, "simulate", P2_MODEL, "--t-end", "0.0002", "--interval", "0.0002",
           "--out", work / "stats_probe.csv", "--stats"]
    try:
        run_process(cmd, timeout)
        return True
    except BenchError as e:
        if "unexpected argument '--stats'" in str(e):
            return False
        raise


def parse_stats(text):
    """The `name: value` statistics lines of a run's stderr, as {name: value as printed}."""
    stats = {}
    for line in text.splitlines():
        m = re.match(r"^\s*([A-Za-z][^:]*?)\s*:\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
                     r"\s*(\S*)\s*$", line)
        if m:
            stats[m.group(1)] = (m.group(2) + " " + m.group(3)).strip()
    return stats


def read_column(path, column):
    """Time and one named column of a beamfmu CSV file, as arrays."""
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    if column not in header:
        raise BenchError(f"{path} has no column {column} (columns: {', '.join(header[:8])}, ...)")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, header.index("time")], data[:, header.index(column)]


def run_beamfmu(ctx, model, t_end=None, interval=None, column=TIP, repeat=None):
    """Time a beamfmu simulation (best of N); return (Run, stats, t, column values)."""
    out_csv = ctx.work / (model.stem + ".csv")
    run = best_of(ctx, simulate_cmd(ctx, model, out_csv, t_end, interval), repeat=repeat)
    t, y = read_column(out_csv, column)
    return run, parse_stats(run.stderr), t, y


def output_interval(dt):
    """The P2 output interval for a step dt: GRID, or dt when dt is longer."""
    return round(max(1, round(GRID / dt)) * dt, 12)


# ---------------------------------------------------------------- exudyn runs

def run_exudyn(ctx, elements, dt, repeat=None):
    """Time scripts/peers/exudyn_p2.py (3D, best of N); return (Run, its JSON, t, u_y)."""
    out_dir = ctx.work / f"exudyn_n{elements}_dt{dt:g}"
    env = dict(os.environ, PEER_OUT=str(out_dir))
    cmd = [sys.executable, PEERS / "exudyn_p2.py", elements, repr(dt), "3d"]
    run = best_of(ctx, cmd, env=env, repeat=repeat)
    lines = [ln for ln in run.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        raise BenchError(f"exudyn printed no JSON line:\n{run.stdout[-1000:]}")
    info = json.loads(lines[-1])
    if not info.get("converged"):
        raise BenchError(f"exudyn did not converge (n = {elements}, dt = {dt:g})")
    files = sorted(out_dir.glob("exudyn_p2_3d_*.txt"))
    if len(files) != 1:
        raise BenchError(f"expected one exudyn history in {out_dir}, found {len(files)}")
    data = np.loadtxt(files[0], ndmin=2)
    return run, info, data[:, 0], data[:, 2]


# ---------------------------------------------------------------- accuracy

def rms_error(t, y, ref):
    """RMS of y - u_y,ref over the run's output times in [0, T_END] (reference interpolated)."""
    if t[0] > 1e-9 or t[-1] < T_END - 1e-6:
        raise BenchError(f"the history covers [{t[0]:g}, {t[-1]:g}], not [0, {T_END:g}]")
    keep = t <= T_END + 1e-6
    diff = y[keep] - np.interp(t[keep], ref["t"], ref["uy"])
    return float(np.sqrt(np.mean(diff**2)))


def history_figures(history):
    """First peak (value, time), maximum and mean of a tip deflection history.

    The first peak is the largest value of the first lobe above half the maximum (so that the
    ripples of the higher modes on the lobe do not count as peaks).
    """
    t, y = history["t"], history["uy"]
    half = 0.5 * y.max()
    up = int(np.argmax(y > half))
    below = y[up:] < half
    down = up + int(np.argmax(below)) if below.any() else len(y)
    first = up + int(np.argmax(y[up:down]))
    return dict(first_peak=float(y[first]), t_first_peak=float(t[first]),
                maximum=float(y.max()), mean=float(y.mean()))


def build_reference(ctx):
    """Build the P2 reference and its checks (halved dt, doubled elements, fine exudyn)."""
    r = REFERENCE
    print("reference: beamfmu {integrator}, {elements} elements of order {order}, "
          "dt = {dt:g}".format(**r), file=sys.stderr)
    histories = {}
    for name, elements, dt in [("reference", r["elements"], r["dt"]),
                               ("halved_dt", r["elements"], r["dt"] / 2),
                               ("doubled_elements", 2 * r["elements"], r["dt"])]:
        model = p2_variant(ctx, f"ref_{name}", r["integrator"], dt, elements, r["order"])
        run, _, t, y = run_beamfmu(ctx, model, interval=r["interval"], repeat=1)
        histories[name] = dict(t=t, uy=y, wall=run.wall)
        print(f"  {name}: {run.wall:.1f} s", file=sys.stderr)
    ref = histories["reference"]
    n, dt = REFERENCE_EXUDYN
    run, _, t, y = run_exudyn(ctx, n, dt, repeat=1)
    exudyn = dict(t=t, uy=y)
    checks = {name: rms_error(h["t"], h["uy"], ref) for name, h in histories.items()
              if name != "reference"}
    checks["exudyn_fine"] = rms_error(t, y, ref)
    meta = dict(config=dict(REFERENCE, exudyn=list(REFERENCE_EXUDYN)), checks=checks,
                walls={k: h["wall"] for k, h in histories.items()} | {"exudyn_fine": run.wall},
                binary=str(ctx.origin), date=utc_now())
    return ref, exudyn, meta


def load_reference(ctx, rebuild):
    """The cached P2 reference (out/peers/reference*), built first when missing or asked.

    Returns the reference history and its description: the checks, and the figures of the
    reference and of the fine exudyn run (derived from the cached histories).
    """
    paths = dict(ref=OUT / "reference.csv", exudyn=OUT / "reference_exudyn.csv")
    meta_path = OUT / "reference.json"
    config = dict(REFERENCE, exudyn=list(REFERENCE_EXUDYN))
    cached = not rebuild and meta_path.exists() and all(p.exists() for p in paths.values())
    if cached and json.loads(meta_path.read_text()).get("config") == config:
        meta = json.loads(meta_path.read_text())
        ref, exudyn = (read_history(p) for p in paths.values())
        print(f"reference: cached in {OUT} (--rebuild-reference to rebuild)", file=sys.stderr)
    else:
        ref, exudyn, meta = build_reference(ctx)
        OUT.mkdir(parents=True, exist_ok=True)
        for history, path in zip([ref, exudyn], paths.values()):
            np.savetxt(path, np.column_stack([history["t"], history["uy"]]), delimiter=",",
                       header="time,uy", comments="")
        meta_path.write_text(json.dumps(meta, indent=1))
    return ref, meta | dict(figures=history_figures(ref),
                            exudyn_fine_figures=history_figures(exudyn))


def read_history(path):
    """A cached (time, u_y) history."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return dict(t=data[:, 0], uy=data[:, 1])


# ---------------------------------------------------------------- the P2 runs

def p2_settings(quick):
    """The beamfmu P2 settings: (series, name, integrator, dt, elements, adaptive)."""
    dts = [1e-4, 1e-3] if quick else [1e-4, 2e-4, 5e-4, 1e-3, 2e-3]
    tolerances = [1e-3] if quick else [1e-2, 1e-3, 1e-4]
    settings = []
    for integrator in ["radau2", "radau3"]:
        settings += [(f"beamfmu {integrator}, 5 el", f"dt {dt:g}", integrator, dt, 5, None)
                     for dt in dts]
    for integrator in ["radau2", "radau3"]:
        settings += [(f"beamfmu {integrator} adaptive, 5 el", f"tol {tol:g}", integrator, None,
                      5, (tol, None, None)) for tol in tolerances]
    if not quick:
        settings += [("beamfmu radau3 adaptive, 3 el", f"tol {tol:g}", "radau3", None, 3,
                      (tol, None, None)) for tol in tolerances[:2]]
        # velocity errors judged per step (error_norm = "displacements"): the undamped beam's
        # fast modes are not resolved for their velocities alone
        settings += [("beamfmu radau3 adaptive (displacements, atol = tol/100), 5 el",
                      f"tol {tol:g}", "radau3", None, 5, (tol, tol / 100, "displacements"))
                     for tol in [1e-3, 1e-4, 1e-5]]
    return settings


def exudyn_settings(quick):
    """The exudyn P2 settings: (elements, dt); the first is the README's."""
    return [EXUDYN_README] if quick else [EXUDYN_README, (10, 2e-4), (20, 1e-4), (40, 1e-4)]


def bench_beamfmu_p2(ctx, ref, quick):
    """Time and score every beamfmu P2 setting; return one row (dict) per setting."""
    rows = []
    for series, label, integrator, dt, elements, adaptive in p2_settings(quick):
        name = f"p2_{integrator}_e{elements}_" + (
            f"dt{dt:g}" if dt else f"tol{adaptive[0]:g}" + (f"_{adaptive[2]}" if adaptive[2] else ""))
        model = p2_variant(ctx, name, integrator, dt, elements, adaptive=adaptive)
        interval = output_interval(dt) if dt else GRID

        def measure():
            run, stats, t, y = run_beamfmu(ctx, model, T_END, interval)
            steps = round(T_END / dt) if dt else stat_number(stats, "steps accepted")
            return result_row(series, f"{elements} cubic el, {label}", label, run, steps,
                              rms_error(t, y, ref), stats)

        rows.append(attempt(ctx, f"{series} {label}", measure))
    return [r for r in rows if r is not None]


def bench_exudyn_p2(ctx, ref, quick):
    """Time and score every exudyn P2 setting; return one row (dict) per setting."""
    rows = []
    for elements, dt in exudyn_settings(quick):

        def measure():
            run, info, t, y = run_exudyn(ctx, elements, dt)
            counts = {k: str(info[k]) for k in ["newtonIterations", "jacobians"]}
            counts["solve µs/step"] = f"{info['t_per_step_us']:.0f}"
            row = result_row(f"exudyn 3D, {elements} el", f"{elements} el, dt {dt:g}",
                             f"dt {dt:g}", run, round(T_END / dt), rms_error(t, y, ref), counts)
            return row | dict(readme=(elements, dt) == EXUDYN_README)

        rows.append(attempt(ctx, f"exudyn n = {elements} dt = {dt:g}", measure))
    return [r for r in rows if r is not None]


def attempt(ctx, what, action):
    """Run action(); on a BenchError report it, record it in ctx.failures and return None."""
    print(f"  {what} ...", file=sys.stderr, flush=True)
    try:
        return action()
    except BenchError as e:
        print(f"  FAILED {what}: {e}", file=sys.stderr)
        ctx.failures.append(f"{what}: {e}")
        return None


def stat_number(stats, name):
    """A statistic as a number (None when the run did not report it)."""
    value = stats.get(name)
    return float(value.split()[0]) if value else None


def result_row(series, settings, short, run, steps, rms, counts):
    """A P2 result row (short: the label of its point in the chart)."""
    return dict(series=series, settings=settings, short=short, wall=run.wall, cpu=run.cpu,
                us_per_step=run.wall / steps * 1e6 if steps else None, steps=steps,
                rms=rms, counts=counts)


# ---------------------------------------------------------------- scaling and shipped FMUs

def bench_scaling(ctx, quick):
    """µs per step against the element count: P2 runs of N0 and N0 + 100 steps, dt = 1e-5.

    The difference of the two best wall times, over 100, is the time per step without the
    set-up (process start, model, first Jacobian and factorisation, which the N0 = 10 steps
    also pay). dt = 1e-5 as in `cargo bench --bench beam scaling`: at 1e-4 the fine meshes'
    Newton iterations fail in the first steps of the step load and the steps are cut.
    """
    dt, n0, n = SCALING_DT, 10, 100
    rows = []
    for integrator in ["radau2"] if quick else ["radau2", "radau3"]:
        for elements in [10, 100, 1000]:
            model = p2_variant(ctx, f"scale_{integrator}_{elements}", integrator, dt, elements)
            runs = []
            for steps in [n0, n0 + n]:
                t_end = round(steps * dt, 12)
                runs.append(attempt(ctx, f"scaling {integrator} {elements} el {steps} steps",
                                    lambda: best_of(ctx, simulate_cmd(
                                        ctx, model, ctx.work / "scale.csv", t_end, t_end))))
            if None not in runs:
                rows.append(dict(integrator=integrator, elements=elements, setup=runs[0].wall,
                                 us_per_step=(runs[1].wall - runs[0].wall) / n * 1e6,
                                 stats=parse_stats(runs[1].stderr)))
    return rows


def bench_rotor(ctx, quick):
    """The shipped Rotor over 1 s: fixed dt as shipped, and the loosest adaptive tolerance
    whose disk u3 stays within ROTOR_BAR of its peak against a dt/4 reference."""
    t_end, interval = 1.0, 1e-3
    shipped_dt = tomllib.loads(ROTOR_MODEL.read_text())["solver"]["dt"]
    fine = write_variant(ctx, ROTOR_MODEL, "rotor_ref", {("solver", "dt"): shipped_dt / 4})
    _, _, t_ref, u_ref = run_beamfmu(ctx, fine, t_end, interval, ROTOR_COLUMN, repeat=1)
    peak = float(np.abs(u_ref).max())

    def deviation(t, u):
        return float(np.abs(u - np.interp(t, t_ref, u_ref)).max()) / peak

    rows = []
    done = attempt(ctx, "rotor fixed", lambda: run_beamfmu(ctx, ROTOR_MODEL, t_end, interval,
                                                          ROTOR_COLUMN))
    if done:
        run, stats, t, u = done
        rows.append(dict(run=f"Rotor, radau3, fixed dt {shipped_dt:g} (as shipped)", wall=run.wall,
                         simulated=t_end, deviation=deviation(t, u), stats=stats))
    tried = {}
    for norm in ["state", "displacements"]:
        tried[norm] = []
        for tol in [1e-1, 1e-2] if quick else [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
            model = write_variant(ctx, ROTOR_MODEL, f"rotor_{norm}_tol{tol:g}", {
                ("solver", "adaptive"): True, ("solver", "tolerance"): tol,
                ("solver", "atol"): tol / 100, ("solver", "error_norm"): norm})
            done = attempt(ctx, f"rotor adaptive {norm} tol {tol:g}", lambda: run_beamfmu(
                ctx, model, t_end, interval, ROTOR_COLUMN, repeat=1))
            if done is None:
                continue
            _, _, t, u = done
            tried[norm].append((tol, deviation(t, u)))
            if tried[norm][-1][1] <= ROTOR_BAR:
                run, stats, t, u = run_beamfmu(ctx, model, t_end, interval, ROTOR_COLUMN)
                rows.append(dict(run=f"Rotor, radau3, adaptive tol {tol:g}, atol {tol / 100:g}, "
                                     f"error_norm {norm}",
                                 wall=run.wall, simulated=t_end, deviation=deviation(t, u),
                                 stats=stats))
                break
        else:
            ctx.failures.append(f"rotor adaptive ({norm}): no tolerance met {ROTOR_BAR:g} of "
                                f"the peak (tried {tried[norm]})")
    return dict(rows=rows, tried=tried, peak=peak, reference_dt=shipped_dt / 4)


def bench_example1(ctx):
    """Example 1 (LayeredCantilever) over 20 ms as shipped (radau2, dt = 1e-5)."""
    t_end = 0.02
    done = attempt(ctx, "example 1", lambda: best_of(
        ctx, simulate_cmd(ctx, EXAMPLE1_MODEL, ctx.work / "example1.csv", t_end)))
    if done is None:
        return []
    return [dict(run="LayeredCantilever (example 1), radau2, dt 1e-5 (as shipped)",
                 wall=done.wall, simulated=t_end, deviation=None,
                 stats=parse_stats(done.stderr))]


# ---------------------------------------------------------------- report

def utc_now():
    """The current UTC time, to the minute."""
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def machine():
    """nproc, load (uptime), CPU model and the versions in use."""
    cpu = "unknown"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    return dict(nproc=os.cpu_count(), uptime=uptime, cpu=cpu, python=platform.python_version())


def versions(ctx):
    """beamfmu's --version and path, exudyn's version and the repository's commit."""
    import exudyn
    beam = subprocess.run([str(ctx.binary), "--version"], capture_output=True, text=True).stdout
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    return dict(beamfmu=beam.strip().removeprefix("beamfmu "), binary=str(ctx.origin),
                exudyn=exudyn.__version__, commit=commit or "unknown")


def ratios(rows):
    """exudyn (README setting, and its fastest under the bar) over the fastest beamfmu under it."""
    beam = [r for r in rows if r["series"].startswith("beamfmu") and r["rms"] <= RMS_BAR]
    exu = [r for r in rows if r["series"].startswith("exudyn")]
    readme = [r for r in exu if r["readme"]]
    if not beam or not readme:
        return {}
    fastest = min(beam, key=lambda r: r["wall"])
    out = dict(fastest_beamfmu=fastest, exudyn_readme=readme[0],
               readme_ratio=readme[0]["wall"] / fastest["wall"])
    exu_bar = [r for r in exu if r["rms"] <= RMS_BAR]
    if exu_bar:
        best = min(exu_bar, key=lambda r: r["wall"])
        out |= dict(fastest_exudyn=best, bar_ratio=best["wall"] / fastest["wall"])
    return out


def plot(rows, path):
    """The work-precision chart: RMS error against whole-process wall time, log-log."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import ticker
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for series in dict.fromkeys(r["series"] for r in rows):
        pts = [r for r in rows if r["series"] == series]   # in the order of dt or tolerance
        style = "s--" if series.startswith("exudyn") else "o-"
        ax.plot([r["wall"] for r in pts], [r["rms"] for r in pts], style, label=series)
        for r in pts:
            ax.annotate(r["short"], (r["wall"], r["rms"]), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
    ax.axhline(RMS_BAR, color="grey", lw=1, ls=":", label=f"RMS {RMS_BAR:g} m bar")
    ax.set(xscale="log", yscale="log", xlabel="whole-process wall time (s)",
           ylabel="RMS error of the tip deflection u_y(t) over [0, 1] s (m)",
           title="P2 work-precision: beamfmu and exudyn, same machine, one run")
    ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(ticker.FormatStrFormatter("%g"))
    ax.tick_params(axis="x", which="minor", labelsize=7)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def counts_text(counts, times=False):
    """A run's solver counts (or, with times, its `time ...` statistics) as `name value` pairs."""
    pairs = [f"{k.removeprefix('time ')} {v}" for k, v in counts.items()
             if k.startswith("time ") == times]
    return "; ".join(pairs) or "—"


def fmt(value, spec):
    """A number formatted with spec, or a dash for None."""
    return "—" if value is None else format(value, spec)


def report(res, png_name):
    """The Markdown page of a benchmark run."""
    m, v, ref = res["machine"], res["versions"], res.get("reference")
    out = ["# Benchmarks: beamfmu against exudyn (P2) and the shipped models", "",
           f"Generated by `scripts/bench_peers.py` on {res['date']} ({res['mode']}); "
           f"beamfmu {v['beamfmu']} (commit {v['commit']}), exudyn {v['exudyn']}, "
           f"Python {m['python']}.",
           f"Machine: {m['nproc']} cores, {m['cpu']}; load at the start `{m['uptime']}`, "
           f"at the end `{res['uptime_end']}`. The machine is shared: absolute times vary "
           "with the load; the runs of one page are side by side, so their ratios are "
           "what counts.", "",
           f"Every time is the wall time of a whole process (best of {res['repeat']}), "
           "start-up and set-up included; CPU is the user + system time of that process.", ""]
    if ref:
        out += reference_section(ref)
    if res.get("p2"):
        out += p2_section(res["p2"], png_name)
    if res.get("scaling"):
        out += scaling_section(res["scaling"])
    if res.get("fmus"):
        out += fmus_section(res["fmus"])
    if res["failures"]:
        out += ["## Failed runs", ""] + [f"- {f}" for f in res["failures"]] + [""]
    return "\n".join(out)


def reference_section(ref):
    """How the P2 reference was built and how well it is converged."""
    c, k, f = ref["config"], ref["checks"], ref["figures"]
    e = ref["exudyn_fine_figures"]
    return [
        "## P2 and its reference", "",
        "P2: L = 1 m steel cantilever, 20 × 20 mm (EA = 8.4e7 N, κGA = 2.69e7 N, "
        "EI = 2800 N·m²), clamped, a 1000 N transverse dead tip force from t = 0, no damping, "
        "1 s (`scripts/peers/problems.py`, model `scripts/peers/p2.toml`). Accuracy: the RMS "
        "of the tip deflection u_y(t) against the reference at each run's output times "
        f"(every {GRID:g} s; every 2 ms for dt = 2e-3 and exudyn at dt = 2e-4), the "
        "reference interpolated linearly from its 1e-4 s output.", "",
        f"Reference: beamfmu {c['integrator']}, {c['elements']} elements of order "
        f"{c['order']}, dt = {c['dt']:g}, built {ref['date']}. Self-convergence: "
        f"halving dt changes it by RMS {k['halved_dt']:.1e} m, doubling the elements by "
        f"{k['doubled_elements']:.1e} m. exudyn 3D at {c['exudyn'][0]} elements, "
        f"dt = {c['exudyn'][1]:g} differs by RMS {k['exudyn_fine']:.1e} m.", "",
        "| history | first peak (m) | at t (s) | maximum (m) | mean (m) |", "|---|---|---|---|---|",
        f"| reference | {f['first_peak']:.4f} | {f['t_first_peak']:.4f} | {f['maximum']:.4f} "
        f"| {f['mean']:.4f} |",
        f"| exudyn {c['exudyn'][0]} el | {e['first_peak']:.4f} | {e['t_first_peak']:.4f} | "
        f"{e['maximum']:.4f} | {e['mean']:.4f} |",
        "| converged figures of the peer benchmarks | 0.2265 | ≈ 0.0305 | ≈ 0.2313 "
        "| ≈ 0.1168 |",
        ""]


def p2_section(rows, png_name):
    """The P2 table, the chart and the ratios."""
    out = ["## P2: work and precision", "", f"![work-precision chart]({png_name})", "",
           "| solver | settings | wall (s) | CPU (s) | µs/step | RMS (m) | counts | "
           "phase times |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['series']} | {r['settings']} | {r['wall']:.2f} | {r['cpu']:.2f} | "
                   f"{fmt(r['us_per_step'], '.0f')} | {r['rms']:.1e} | "
                   f"{counts_text(r['counts'])} | {counts_text(r['counts'], True)} |")
    out += ["", "µs/step: whole-process wall time over the nominal steps T/dt (over the "
            "accepted steps for the adaptive runs). Counts and phase times: what each run "
            "reports (exudyn's JSON line, beamfmu's `--stats`)."]
    q = ratios(rows)
    if q:
        fb, ex = q["fastest_beamfmu"], q["exudyn_readme"]
        out += ["", f"Fastest beamfmu at RMS ≤ {RMS_BAR:g} m: {fb['series']}, {fb['settings']}, "
                f"{fb['wall']:.2f} s (RMS {fb['rms']:.1e} m).",
                f"**Ratio exudyn-3D wall ({ex['settings']}, RMS {ex['rms']:.1e} m) / fastest "
                f"beamfmu wall at RMS ≤ {RMS_BAR:g}: {q['readme_ratio']:.2f}.**"]
        if "bar_ratio" in q:
            fe = q["fastest_exudyn"]
            out.append(f"Fastest exudyn at RMS ≤ {RMS_BAR:g} ({fe['settings']}, {fe['wall']:.2f} "
                       f"s) / fastest beamfmu: {q['bar_ratio']:.2f}.")
        else:
            out.append(f"No exudyn setting run here reaches RMS ≤ {RMS_BAR:g} m.")
    elif rows:
        out += ["", f"No ratio: no beamfmu run at RMS ≤ {RMS_BAR:g} m, or no exudyn run in "
                f"the README setting ({EXUDYN_README[0]} elements, dt = {EXUDYN_README[1]:g})."]
    return out + [""]


def scaling_section(rows):
    """µs per step against the element count."""
    out = ["## Time per step against the element count", "",
           f"P2 with 10, 100 and 1000 cubic elements, dt = {SCALING_DT:g}: the best wall time "
           "of 110 steps minus that of 10 steps, over 100 (the set-up: process start, model, "
           "first Jacobian and factorisation, is in both and cancels). Counts: the 110-step "
           "run.", "",
           "| integrator | elements | set-up + 10 steps (s) | µs/step | counts |",
           "|---|---|---|---|---|"]
    out += [f"| {r['integrator']} | {r['elements']} | {r['setup']:.2f} | "
            f"{r['us_per_step']:.0f} | {counts_text(r['stats'])} |" for r in rows]
    return out + [""]


def fmus_section(fmus):
    """The shipped Rotor and example 1: wall times and real-time factors."""
    rotor = fmus["rotor"]
    out = ["## Shipped models", "",
           "Real-time factor = wall time / simulated time. Deviation: max |disk.u[3] − "
           f"reference| / peak |disk.u[3]|, the reference the same model at dt = "
           f"{rotor['reference_dt']:g} (peak {rotor['peak']:.3e} m).", "",
           "| run | simulated (s) | wall (s) | real-time factor | deviation | counts | "
           "phase times |", "|---|---|---|---|---|---|---|"]
    for r in rotor["rows"] + fmus["example1"]:
        out.append(f"| {r['run']} | {r['simulated']:g} | {r['wall']:.2f} | "
                   f"{r['wall'] / r['simulated']:.2f} | {fmt(r['deviation'], '.1e')} | "
                   f"{counts_text(r['stats'])} | {counts_text(r['stats'], True)} |")
    tried = "; ".join(f"error_norm {norm}: " + (", ".join(
        f"{tol:g} → {dev:.1e}" for tol, dev in runs) or "none")
        for norm, runs in rotor["tried"].items())
    out += ["", f"Rotor adaptive (radau3, atol = tolerance/100, 1 ms output): tolerances tried, "
            f"loosest first, with their deviation: {tried}; per error norm, the first within "
            f"{ROTOR_BAR:g} of the peak is timed."]
    return out + [""]


# ---------------------------------------------------------------- main

def parse_args():
    """The command line."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer settings, 1 repeat")
    p.add_argument("--only", choices=["beamfmu", "exudyn", "scaling", "fmus"],
                   help="run one part only")
    p.add_argument("--repeat", type=int, help="runs per setting, best kept (default 3, quick 1)")
    p.add_argument("--beamfmu", type=Path, help="use this binary instead of building one")
    p.add_argument("--rebuild-reference", action="store_true", help="rebuild the P2 reference")
    p.add_argument("--timeout", type=float, default=1800, help="per process (s), default 1800")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite docs/ from the last full run's out/peers/results.json, "
                   "run nothing")
    args = p.parse_args()
    args.repeat = args.repeat or (1 if args.quick else 3)
    if args.repeat < 1:
        p.error("--repeat must be at least 1")
    return args


def beamfmu_binary(args):
    """The given binary, or one built by `cargo build --release` in this repository."""
    if args.beamfmu is None:
        check_call(["cargo", "build", "--release", "--manifest-path", ROOT / "Cargo.toml"],
                   "cargo build --release")
        binary = ROOT / "target" / "release" / "beamfmu"
    else:
        binary = args.beamfmu.resolve()
    if not os.access(binary, os.X_OK):
        raise BenchError(f"{binary} is not an executable beamfmu binary")
    return binary


def benchmark(args, ctx):
    """Run the chosen parts; return the results."""
    parts = [args.only] if args.only else ["beamfmu", "exudyn", "scaling", "fmus"]
    res = dict(date=utc_now(), machine=machine(), versions=versions(ctx),
               repeat=ctx.repeat, mode=("quick, " if args.quick else "") +
               ("only " + args.only if args.only else "all parts"), stats=ctx.stats)
    if "beamfmu" in parts or "exudyn" in parts:
        ref, res["reference"] = load_reference(ctx, args.rebuild_reference)
        res["p2"] = []
        if "exudyn" in parts:
            print("P2 exudyn:", file=sys.stderr)
            res["p2"] += bench_exudyn_p2(ctx, ref, args.quick)
        if "beamfmu" in parts:
            print("P2 beamfmu:", file=sys.stderr)
            res["p2"] += bench_beamfmu_p2(ctx, ref, args.quick)
    if "scaling" in parts:
        res["scaling"] = attempt(ctx, "scaling", lambda: bench_scaling(ctx, args.quick))
    if "fmus" in parts:
        res["fmus"] = attempt(ctx, "shipped models", lambda: dict(
            rotor=bench_rotor(ctx, args.quick), example1=bench_example1(ctx)))
    res["uptime_end"] = machine()["uptime"]
    res["failures"] = ctx.failures
    return res


def write_outputs(res):
    """The page and the chart of a run: in docs/ for a full run, else in out/peers/."""
    target = DOCS if res["mode"] == "all parts" else OUT
    target.mkdir(parents=True, exist_ok=True)
    if res.get("p2"):
        plot(res["p2"], target / "benchmarks.png")
    (target / "benchmarks.md").write_text(report(res, "benchmarks.png"))
    print(f"wrote {target / 'benchmarks.md'}" + (", benchmarks.png" if res.get("p2") else ""),
          file=sys.stderr)


def main():
    """Build or take the binary, run the benchmark, write the JSON, the page and the chart."""
    args = parse_args()
    # the last full run's results stay apart from those of --quick and --only runs
    full = not (args.quick or args.only)
    results = OUT / ("results.json" if full or args.report_only else "results_partial.json")
    if args.report_only:
        if not results.exists():
            raise BenchError(f"no {results}: run the benchmark first")
        write_outputs(json.loads(results.read_text()))
        return
    binary = beamfmu_binary(args)
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="bench_peers_") as work:
        # a copy, so that a rebuild of the original during the run cannot mix two binaries
        snapshot = Path(work) / "beamfmu"
        shutil.copy2(binary, snapshot)
        ctx = Ctx(binary=snapshot, origin=binary, repeat=args.repeat, timeout=args.timeout,
                  work=Path(work))
        ctx.stats = supports_stats(snapshot, ctx.work, args.timeout)
        print(f"beamfmu {binary} (copied): --stats "
              f"{'supported' if ctx.stats else 'not supported'}", file=sys.stderr)
        res = benchmark(args, ctx)
    results.write_text(json.dumps(res, indent=1, default=str))
    print(f"wrote {results}", file=sys.stderr)
    write_outputs(res)
    if res["failures"]:
        sys.exit(f"error: {len(res['failures'])} run(s) failed (listed in the page)")


if __name__ == "__main__":
    # on SIGTERM too: kill the running child and remove the scratch directory
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("terminated"))
    try:
        main()
    except BenchError as err:
        sys.exit(f"error: {err}")
    except KeyboardInterrupt:
        sys.exit("interrupted")
