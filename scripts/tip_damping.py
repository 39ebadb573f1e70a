"""Active damping of the layered cantilever (the paper's example 1) by a tip actuator in fmpy.

The FMU `out/fmu/LayeredCantilever.fmu` is stepped with FMU2Slave at a communication step of
0.1 ms (10 internal Radau steps). Open loop, the 89 kN tip load applied at t = 0 makes the tip
oscillate about its static deflection; closed loop, a velocity-feedback controller (the D of
a PD loop; no stiffness term, so the static deflection is kept) adds F = −Kd·v3 to the tip
force at every communication point, reading `tip.v[3]` and writing `tip.F[3]`.

Usage: python scripts/tip_damping.py [--t-end 0.02] [--kd 1000] [--plot out/tip_damping.png]
Prints the oscillation amplitude over the last quarter of the run, open and closed loop.
"""
import argparse
import os
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU = os.path.join(ROOT, "out", "fmu", "LayeredCantilever.fmu")


def run(t_end, kd, h=1e-4, fmu=FMU):
    """Co-simulates the FMU to t_end with the controller gain kd (0: open loop); returns the
    times, tip u3 and the actuator force."""
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="beam")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        load = slave.getReal([vr["tip.F[3]"]])[0]
        n = int(round(t_end / h))
        t, u3, force = [0.0], [slave.getReal([vr["tip.u[3]"]])[0]], [0.0]
        for k in range(n):
            v3 = slave.getReal([vr["tip.v[3]"]])[0]
            actuator = -kd * v3
            slave.setReal([vr["tip.F[3]"]], [load + actuator])
            slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            t.append((k + 1) * h)
            u3.append(slave.getReal([vr["tip.u[3]"]])[0])
            force.append(actuator)
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return np.array(t), np.array(u3), np.array(force)


def amplitude(u3):
    """Half the peak-to-peak of u3 over the last quarter of the run."""
    tail = u3[3 * len(u3) // 4:]
    return 0.5 * (tail.max() - tail.min())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=0.02)
    parser.add_argument("--kd", type=float, default=1000.0, help="N·s/m")
    parser.add_argument("--plot", default=os.path.join(ROOT, "out", "tip_damping.png"))
    args = parser.parse_args()
    t, open_u3, _ = run(args.t_end, 0.0)
    _, closed_u3, force = run(args.t_end, args.kd)
    a_open, a_closed = amplitude(open_u3), amplitude(closed_u3)
    print(f"tip u3 oscillation amplitude over the last quarter: open loop {a_open * 1e3:.2f} mm, "
          f"closed loop (Kd = {args.kd:g} N·s/m) {a_closed * 1e3:.2f} mm")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        ax1.plot(t * 1e3, open_u3 * 1e3, label="open loop")
        ax1.plot(t * 1e3, closed_u3 * 1e3, label=f"velocity feedback, Kd = {args.kd:g} N·s/m")
        ax1.set_ylabel("tip u3 (mm)")
        ax1.legend()
        ax1.set_title("Layered cantilever FMU (Wang 2015, ex. 1) in fmpy: 89 kN tip step")
        ax2.plot(t * 1e3, force * 1e-3, color="C1")
        ax2.set_ylabel("actuator force (kN)")
        ax2.set_xlabel("time (ms)")
        fig.tight_layout()
        os.makedirs(os.path.dirname(args.plot), exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
