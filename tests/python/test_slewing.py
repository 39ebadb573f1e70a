"""A Python master (fmpy) driving a slewing beam (tests/models/slewing_beam.toml): it turns
the rigid hub of a flexible aluminium link through 1 rad in 1 s (bang-bang acceleration
±4 rad/s², rest to rest) through the motion-driven support's inputs hub.theta[3],
hub.omega[3], hub.alpha[3], reads back the hub moment hub.M[3], and checks the energy
balance: the work of the hub moment, W = ∫ M3 ω3 dt (trapezoids over each 1 ms step, M3
read after setting the step's inputs and after the step), equals the link's kinetic plus
strain energy (outputs link.kinetic_energy, link.strain_energy) to 1e-4 of the peak energy
(the Rust test of the same run measures 9e-6), and the tip lags the hub as a cantilever
under its inertial load."""

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT

H = 1e-3


def profile(t):
    """Hub angle, speed and acceleration (the acceleration of a step: that of its middle)."""
    if t < 0.5:
        return 2.0 * t * t, 4.0 * t, 4.0
    if t < 1.0:
        s = 1.0 - t
        return 1.0 - 2.0 * s * s, 4.0 * s, -4.0
    return 1.0, 0.0, 0.0


def test_the_work_of_the_hub_moment_is_the_energy_of_the_link(tmp_path):
    path = ROOT / "out" / "test-fmu" / "SlewingBeam.fmu"
    assert path.is_file(), f"{path} missing: run bash scripts/package.sh"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="link")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    inputs = [vr["hub.theta[3]"], vr["hub.omega[3]"], vr["hub.alpha[3]"]]
    energy = [vr["link.kinetic_energy"], vr["link.strain_energy"]]
    moment, tip_x = vr["hub.M[3]"], [vr["tip.x[1]"], vr["tip.x[2]"]]
    work, history = 0.0, []
    for k in range(1500):
        t = k * H
        theta, omega, _ = profile(t)
        alpha = profile(t + 0.5 * H)[2]
        fmu.setReal(inputs, [theta, omega, alpha])
        p0 = fmu.getReal([moment])[0] * omega
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        p1 = fmu.getReal([moment])[0] * (omega + alpha * H)
        work += 0.5 * H * (p0 + p1)
        x, y = fmu.getReal(tip_x)
        history.append((t + H, work, sum(fmu.getReal(energy)), np.arctan2(y, x)))
    fmu.terminate()
    fmu.freeInstance()
    t, w, e, angle = map(np.array, zip(*history))
    peak = e.max()
    # the rigid link's peak kinetic energy: ½ (m L³/3) ω_max², m = 0.54 kg/m, ω_max = 2
    assert abs(peak / (0.5 * 0.54 / 3.0 * 4.0) - 1.0) < 0.05, peak
    assert np.abs(w - e).max() < 1e-4 * peak, np.abs(w - e).max()
    # while the hub accelerates, the tip lags it on average by the quasi-static deflection of
    # a cantilever under the inertial load m α x: w = 11 m α L⁴/(120 EI), EI = E w³ h/12
    # (to 20 %: the mean over 2 periods of the first mode about it); after the stop it swings
    # about the hub
    hub = np.array([profile(ti)[0] for ti in t])
    lag = 11.0 * 0.54 * 4.0 / (120.0 * 70e9 * 0.005**3 * 0.04 / 12.0)
    mean = (angle - hub)[t <= 0.5].mean()
    assert abs(mean / -lag - 1.0) < 0.2, (mean, lag)
    assert (angle - hub)[t > 1.0].max() > 0.0 > (angle - hub)[t > 1.0].min()
