"""Co-simulation examples at small size: the controller FMU coupled to the beam FMU
(scripts/coupled.py: convergence in the communication step, variable steps with rollback,
Discard handling) and the Dask sweep (scripts/sweep.py: a LocalCluster of 2 workers gives
exactly the numbers of the same runs one after the other)."""

import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "scripts"))
import coupled  # noqa: E402
import sweep  # noqa: E402

T_END = 0.005  # the first 5 ms: the tip's first overshoot (at 3.5 ms)
PARAMETERS = {"controller.kp": 300.0}


@pytest.fixture(scope="module")
def fmus():
    return {"beam": str(fmu_path("LayeredCantilever")),
            "controller": str(fmu_path("PidController"))}


@pytest.fixture(scope="module")
def runs(fmus):
    steps = [coupled.STEP_MAX / 2**k for k in range(4)]
    return steps, coupled.convergence(T_END, steps, parameters=PARAMETERS, **fmus)


def test_the_controller_fmu_alone_follows_its_law():
    # kp = 300, ki = 100: u = -300·2 - 100·2·t for a measurement of 2 held from t = 0
    r = simulate_fmu(str(fmu_path("PidController")), stop_time=0.01, output_interval=1e-3,
                     start_values={"measurement": 2.0, "controller.ki": 100.0})
    assert np.allclose(r["actuation"], -600.0 - 200.0 * r["time"], rtol=0, atol=1e-9)


def test_coupled_result_converges_linearly_in_the_communication_step(runs):
    steps, (results, diffs) = runs
    # d(h) = max|u3(h) - u3(h/2)| / max|u3| over 5 ms; first order: d(h) ≤ 40 s⁻¹ · h and
    # halving h roughly halves d (measured 1.01e-2, 4.26e-3, 2.44e-3 for h = 0.32, 0.16,
    # 0.08 ms)
    for h, d in zip(steps, diffs):
        assert d <= 40.0 * h, (h, d)
    for a, b in zip(diffs, diffs[1:]):
        assert 1.5 < a / b < 3.0, diffs
    # the loop damps: the first overshoot 156 mm instead of the open loop's 173 mm
    fine = results[-1]
    assert np.max(np.abs(fine["actuation"])) == pytest.approx(1.0e4), "saturates at 10 kN"
    assert fine["time"][-1] == pytest.approx(T_END, abs=1e-15)


def test_open_loop_overshoots_more(runs, fmus):
    open_loop = coupled.simulate(T_END, 1e-4, closed=False, **fmus)
    closed = runs[1][0][-1]
    assert open_loop["u3"].max() > 0.17, "the undamped overshoot, 173 mm"
    assert closed["u3"].max() < 0.95 * open_loop["u3"].max()


def test_variable_steps_with_rollback(runs, fmus):
    steps, (results, _) = runs
    var = coupled.simulate(T_END, coupled.STEP_MAX, variable=True, du_max=500.0,
                           parameters=PARAMETERS, **fmus)
    h = var["h"][1:]
    assert var["rejected"] > 0, "steps were rejected and retried after a rollback"
    assert var["time"][-1] == pytest.approx(T_END, abs=1e-15)
    # every step but the last (cut to end at T_END) is h_max / 2^k; all are multiples of
    # the beam's dt = 0.01 ms
    k = np.log2(coupled.STEP_MAX / h[:-1])
    assert np.allclose(k, np.round(k)) and h.min() >= 1e-5 * (1 - 1e-12)
    assert np.allclose(h / 1e-5, np.round(h / 1e-5))
    # accepted steps above h_min changed the actuation by at most du_max
    above = h > 1e-5 * (1 + 1e-9)
    assert np.all(np.abs(np.diff(var["actuation"]))[above] <= 500.0)
    # within 3e-3 of max|u3| of the finest fixed run here, h = 0.04 ms (measured: 1.9e-3,
    # with 158 accepted steps)
    assert coupled.difference(var, results[-1]) < 3e-3


def test_a_discarded_step_is_rolled_back(fmus):
    loop = coupled.Loop(parameters=PARAMETERS, **fmus)
    try:
        states = loop.save()
        good = loop.beam.get("tip.F[3]")
        with pytest.raises(coupled.FMICallException):
            loop.beam.set("tip.F[3]", float("nan"))  # fmi2Error: NaN is refused
        assert loop.beam.get("tip.F[3]") == good, "not applied"
        loop.beam.set("tip.F[3]", 1e30)  # far beyond what the beam carries
        assert loop.step(0.0, 1e-4) is False, "fmi2Discard"
        loop.restore(states)
        assert loop.beam.get("tip.F[3]") == good, "inputs restored with the state"
        assert loop.step(0.0, 1e-4) is True
        loop.free(states)
    finally:
        loop.close()


def test_dask_sweep_equals_sequential_runs(fmus, tmp_path):
    loads, gains = [0.5, 1.0], [0.0, 100.0, 300.0, 1000.0]
    args = dict(t_end=0.004, h=1e-4, limit=1.0e4, **fmus)
    client = sweep.local_client(2)
    try:
        assert len(client.scheduler_info()["workers"]) == 2
        parallel = sweep.sweep(client, loads, gains, **args)
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    serial = sweep.sequential(loads, gains, **args)
    assert len(parallel) == 8
    assert parallel == serial, "bit-identical numbers"
    # and the physics: a larger gain lowers the first overshoot at each load; the peak
    # scales with the load in the open loop (kp = 0: linear-ish, 90.5 vs 173.5 mm)
    for load in loads:
        peaks = [r["peak_u3"] for r in parallel if r["load_scale"] == load]
        assert all(a > b for a, b in zip(peaks, peaks[1:])), peaks
    open_peaks = [r["peak_u3"] for r in parallel if r["kp"] == 0.0]
    assert 1.8 < open_peaks[1] / open_peaks[0] < 2.0
    sweep.write_csv(parallel, tmp_path / "sweep.csv")
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0].split(",") == sweep.COLUMNS and len(lines) == 9
