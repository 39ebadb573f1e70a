"""Two FMUs coupled: the PID controller FMU closes a loop around the layered cantilever FMU.

Both FMUs are built by this project (out/fmu/PidController.fmu, out/fmu/LayeredCantilever.fmu)
and driven by fmpy's FMU2Slave. At every communication point t_k the master reads the beam's
tip velocity `tip.v[3]` into the controller's `measurement`, reads the controller's
`actuation` (it has feedthrough: the law at the current inputs) and writes the beam's
`tip.F[3]` = load + actuation, then steps both FMUs to t_k + h with these inputs held. The
actuation is thus held over each step (zero-order hold), so the coupled result converges to
first order as h shrinks.

Fixed step: h constant. Variable step with rollback: before each step the master saves both
FMUs' states (fmi2GetFMUstate); after it, the step is rejected if the beam returned Discard
or if the actuation at the new point differs from the held one by more than `du_max` (the
hold error is too large); then both FMUs are restored (fmi2SetFMUstate) and the step is
retried with h/2. An accepted step whose actuation changed by less than du_max/4 lets the
next step double, up to h_max. Steps are powers-of-two fractions of h_max, so that every
communication point lies on the beam's dt grid.

Usage: python scripts/coupled.py [--t-end 0.02] [--kp 300] [--plot out/coupled.png]
Prints the convergence table (max |u3(h) − u3(h/2)| over the common points, relative to
max |u3|) and the variable-step statistics, and writes the plot.
"""
import argparse
import os
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEAM = os.path.join(ROOT, "out", "fmu", "LayeredCantilever.fmu")
CONTROLLER = os.path.join(ROOT, "out", "fmu", "PidController.fmu")
FMI2_DISCARD = 2
# the largest communication step: 32 internal steps of the beam (dt = 0.01 ms), so that
# halving it five times still gives multiples of dt
STEP_MAX = 3.2e-4


class Slave:
    """An FMU instantiated, set up and initialized, with its variables by name."""

    def __init__(self, fmu, name, start_values=None):
        md = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.dir = extract(fmu)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in (start_values or {}).items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def get(self, name):
        return self.fmu.getReal([self.vr[name]])[0]

    def set(self, name, value):
        self.fmu.setReal([self.vr[name]], [value])

    def step(self, t, h):
        """fmi2DoStep; True if done, False on Discard (other errors raise)."""
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h,
                            noSetFMUStatePriorToCurrentPoint=False)
            return True
        except FMICallException as e:
            if e.status == FMI2_DISCARD:
                return False
            raise

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


class Loop:
    """The beam and the controller FMUs, connected (beam tip.v[3] → controller measurement,
    controller actuation → beam tip.F[3] on top of the beam's start load times `load_scale`).
    `controller` holds start values of the controller's parameters (e.g. controller.kp)."""

    def __init__(self, beam=BEAM, controller=CONTROLLER, parameters=None, load_scale=1.0,
                 closed=True):
        self.beam = Slave(beam, "beam")
        self.controller = Slave(controller, "controller", parameters) if closed else None
        self.load = load_scale * self.beam.get("tip.F[3]")
        self.actuation = self.exchange()

    def exchange(self):
        """Passes the outputs at the current point: returns the actuation now held."""
        u = 0.0
        if self.controller:
            self.controller.set("measurement", self.beam.get("tip.v[3]"))
            u = self.controller.get("actuation")
        self.beam.set("tip.F[3]", self.load + u)
        return u

    def slaves(self):
        return [s for s in (self.beam, self.controller) if s]

    def step(self, t, h):
        """Steps both FMUs from t by h; False if the beam discarded the step."""
        ok = self.beam.step(t, h)
        if ok and self.controller:
            ok = self.controller.step(t, h)
        return ok

    def save(self):
        return [s.fmu.getFMUstate() for s in self.slaves()]

    def restore(self, states):
        for s, st in zip(self.slaves(), states):
            s.fmu.setFMUstate(st)

    def free(self, states):
        for s, st in zip(self.slaves(), states):
            s.fmu.freeFMUstate(st)

    def close(self):
        for s in self.slaves():
            s.close()


def simulate(t_end, h, variable=False, du_max=500.0, h_min=1e-5, **loop_args):
    """Runs the loop to t_end. Fixed step h, or with `variable` steps from h (= h_max) down to
    h_min with rollback (see the module documentation). Returns a dict of arrays: time,
    u3 (tip.u[3]), actuation, h (the step that ended at each point); and the count of
    rejected steps and the load (N)."""
    loop = Loop(**loop_args)
    t, n_rejected = 0.0, 0
    rec = {"time": [0.0], "u3": [loop.beam.get("tip.u[3]")], "actuation": [loop.actuation],
           "h": [0.0]}
    step = h
    try:
        while t < t_end * (1 - 1e-12):
            step = min(step, t_end - t)
            held = loop.actuation
            states = loop.save() if variable else None
            ok = loop.step(t, step)
            u = loop.exchange() if ok else held
            if variable and (not ok or abs(u - held) > du_max) and step > h_min * (1 + 1e-9):
                loop.restore(states)
                loop.free(states)
                n_rejected += 1
                step /= 2
                continue
            if not ok:
                raise RuntimeError(f"the beam FMU discarded the step from t = {t} by {step}")
            if states:
                loop.free(states)
            t += step
            loop.actuation = u
            for k, v in (("time", t), ("u3", loop.beam.get("tip.u[3]")), ("actuation", u),
                         ("h", step)):
                rec[k].append(v)
            if variable and abs(u - held) < du_max / 4:
                step = min(2 * step, h)
    finally:
        loop.close()
    out = {k: np.array(v) for k, v in rec.items()}
    out["rejected"] = n_rejected
    out["load"] = loop.load
    return out


def difference(coarse, fine):
    """max |u3_coarse − u3_fine| over the coarse run's points, relative to max |u3_fine|
    (the fine run interpolated linearly: exact where the points coincide)."""
    at = np.interp(coarse["time"], fine["time"], fine["u3"])
    return np.max(np.abs(coarse["u3"] - at)) / np.max(np.abs(fine["u3"]))


def convergence(t_end, steps, **loop_args):
    """Fixed-step runs at each h of `steps` (each half the one before); returns the runs and
    the differences d(h) = difference(run(h), run(h/2))."""
    runs = [simulate(t_end, h, **loop_args) for h in steps]
    return runs, [difference(a, b) for a, b in zip(runs, runs[1:])]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=0.02)
    parser.add_argument("--kp", type=float, default=300.0, help="N·s/m (velocity gain)")
    parser.add_argument("--limit", type=float, default=1.0e4, help="|actuation| limit (N)")
    parser.add_argument("--du-max", type=float, default=500.0,
                        help="variable step: largest accepted actuation change per step (N)")
    parser.add_argument("--plot", default=os.path.join(ROOT, "out", "coupled.png"))
    args = parser.parse_args()
    parameters = {"controller.kp": args.kp, "controller.actuation_min": -args.limit,
                  "controller.actuation_max": args.limit}
    steps = [STEP_MAX / 2**k for k in range(5)]
    runs, diffs = convergence(args.t_end, steps, parameters=parameters)
    print("fixed communication step h: max|u3(h) - u3(h/2)| / max|u3|")
    for h, d in zip(steps, diffs):
        print(f"  h = {h * 1e3:.4f} ms: {d:.3e}")
    print("  ratios d(h)/d(h/2):", " ".join(f"{a / b:.2f}" for a, b in zip(diffs, diffs[1:])))
    var = simulate(args.t_end, STEP_MAX, variable=True, du_max=args.du_max,
                   parameters=parameters)
    print(f"variable step (h_max {STEP_MAX * 1e3:g} ms, du_max {args.du_max:g} N): {len(var['time']) - 1} "
          f"steps accepted, {var['rejected']} rejected and retried after a rollback, h from "
          f"{var['h'][1:].min() * 1e3:.4f} to {var['h'][1:].max() * 1e3:.4f} ms; differs from "
          f"h = {steps[-1] * 1e3:.4f} ms by {difference(var, runs[-1]):.3e}")
    open_loop = simulate(args.t_end, 1e-4, closed=False)
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2, ax3) = plt.subplots(3, 1, sharex=True, figsize=(8, 8),
                                            gridspec_kw={"height_ratios": [3, 2, 1]})
        ax1.plot(open_loop["time"] * 1e3, open_loop["u3"] * 1e3, color="0.6", label="open loop")
        for h, r in zip(steps[::2], runs[::2]):
            ax1.plot(r["time"] * 1e3, r["u3"] * 1e3, label=f"coupled, h = {h * 1e3:g} ms")
        ax1.plot(var["time"] * 1e3, var["u3"] * 1e3, "k--", lw=1, label="coupled, variable h")
        ax1.set_ylabel("tip u3 (mm)")
        ax1.legend(fontsize=8)
        ax1.set_title("PidController FMU + LayeredCantilever FMU in fmpy: 89 kN tip step, "
                      f"kp = {args.kp:g} N·s/m, |F| ≤ {args.limit * 1e-3:g} kN", fontsize=9)
        for h, r in zip(steps[::2], runs[::2]):
            ax2.plot(r["time"] * 1e3, r["actuation"] * 1e-3, drawstyle="steps-pre")
        ax2.plot(var["time"] * 1e3, var["actuation"] * 1e-3, "k--", lw=1,
                 drawstyle="steps-pre")
        ax2.set_ylabel("actuation (kN)")
        ax3.semilogy(var["time"][1:] * 1e3, var["h"][1:] * 1e3, "k.", ms=3)
        ax3.set_ylabel("variable h (ms)")
        ax3.set_xlabel("time (ms)")
        fig.tight_layout()
        os.makedirs(os.path.dirname(args.plot), exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
