"""The Gmsh-meshed I-beam FMU (fmu/IBeamCantilever: an IPE 200 section from
scripts/gmsh_ibeam.py) in fmpy: the sudden 10 kN tip load makes the undamped tip overshoot
to about twice its static deflection, half a first-mode period after the step."""

import math
import zipfile

import numpy as np
from fmpy import simulate_fmu

from conftest import fmu_path

E, RHO, L, P = 2.1e11, 7850.0, 2.0, 1.0e4
H, B, TF, TW = 0.200, 0.100, 0.0085, 0.0056


def test_ibeam_fmu_overshoots_twice_the_static_deflection():
    fmu = fmu_path("IBeamCantilever")
    with zipfile.ZipFile(fmu) as z:
        assert "resources/ibeam.msh" in z.namelist(), "the mesh travels with the FMU"
    hw = H - 2 * TF
    area = 2 * B * TF + hw * TW
    i22 = 2 * (B * TF**3 / 12 + B * TF * ((H - TF) / 2) ** 2) + TW * hw**3 / 12
    static = P * L**3 / (3 * E * i22)  # Euler–Bernoulli, 6.88 mm; shear adds 3.4 %
    # first cantilever mode (Euler–Bernoulli): f1 = 1.8751² / (2π L²) · sqrt(EI / ρA)
    f1 = 1.8751**2 / (2 * math.pi * L**2) * math.sqrt(E * i22 / (RHO * area))
    r = simulate_fmu(str(fmu), stop_time=0.012, output_interval=1e-4)
    u3 = r["tip.u[3]"]
    k = int(np.argmax(u3))
    # measured: 14.10 mm = 2.049 · 6.88 mm at 8.5 ms (1 / (2 f1) = 8.40 ms)
    assert 1.95 < u3[k] / static < 2.15, (u3[k], static)
    assert abs(r["time"][k] - 0.5 / f1) < 3e-4, (r["time"][k], 0.5 / f1)
    # the flange near the root is in compression at the peak (top fibre, upward bending)
    assert r["root_flange.eps11"][k] < 0
