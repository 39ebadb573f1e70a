"""The FMI 3.0 export (`beamfmu export --fmi 3`) of every shipped model through fmpy:
validation against the FMI 3.0 schema and rules, every function of fmi3Functions.h
exported, and simulation results equal to the FMI 2.0 FMU's (out/fmu/<Name>.fmu) to 1e-12,
vectors read as Float64 arrays."""

import os
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy import extract
from fmpy.validation import validate_fmu

from conftest import ROOT, SHIPPED, fmu_path

TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
TOOL = TARGET / "release" / "beamfmu"
LIBRARY = ROOT / "out" / "lib" / "libbeamfmu.so"

FUNCTIONS = """fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange
fmi3InstantiateCoSimulation fmi3InstantiateScheduledExecution fmi3FreeInstance
fmi3EnterInitializationMode fmi3ExitInitializationMode fmi3EnterEventMode fmi3Terminate
fmi3Reset fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16
fmi3GetUInt16 fmi3GetInt32 fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean
fmi3GetString fmi3GetBinary fmi3GetClock fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8
fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32 fmi3SetUInt32 fmi3SetInt64
fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies fmi3GetFMUState
fmi3SetFMUState fmi3FreeFMUState fmi3SerializedFMUStateSize fmi3SerializeFMUState
fmi3DeserializeFMUState fmi3GetDirectionalDerivative fmi3GetAdjointDerivative
fmi3EnterConfigurationMode fmi3ExitConfigurationMode fmi3GetIntervalDecimal
fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction fmi3SetIntervalDecimal
fmi3SetIntervalFraction fmi3SetShiftDecimal fmi3SetShiftFraction
fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates fmi3EnterContinuousTimeMode
fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates
fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators
fmi3GetNumberOfContinuousStates fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep
fmi3ActivateModelPartition""".split()


def export3(model, out):
    assert TOOL.is_file() and LIBRARY.is_file(), "run bash scripts/package.sh"
    subprocess.run([str(TOOL), "export", str(model), "-o", str(out), "--fmi", "3",
                    "--binary", str(LIBRARY)], check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def fmus3(tmp_path_factory):
    """Each shipped model exported as an FMI 3.0 FMU: {name: path}."""
    folder = tmp_path_factory.mktemp("fmi3")
    return {name: export3(ROOT / "fmu" / name / "model.toml", folder / f"{name}.fmu")
            for name in SHIPPED}


@pytest.mark.parametrize("name", SHIPPED)
def test_fmpy_validates_the_fmi3_fmu(fmus3, name):
    assert validate_fmu(str(fmus3[name])) == []
    md = read_model_description(str(fmus3[name]))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == name
    assert md.modelVariables[0].name == "time"
    assert md.modelVariables[0].causality == "independent"
    assert md.modelVariables[0].valueReference == 0


def test_every_fmi3_function_is_exported(fmus3, tmp_path):
    name = SHIPPED[0]
    so = f"binaries/x86_64-linux/{name}.so"
    with zipfile.ZipFile(fmus3[name]) as z:
        z.extract(so, tmp_path)
    r = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / so)],
                       capture_output=True, text=True, check=True)
    exported = {line.split()[-1] for line in r.stdout.splitlines()
                if line.split()[-1].startswith("fmi3")}
    assert exported == set(FUNCTIONS), set(FUNCTIONS) ^ exported
    assert len(FUNCTIONS) == 75


def element(result3, name):
    """The FMI 2.0 column `name` (`tip.u[2]` or `p1.eps11`) in an FMI 3.0 result."""
    if name in result3.dtype.names:
        return result3[name]
    base, k = name[:-1].split("[")
    return result3[base][:, int(k) - 1]


@pytest.mark.parametrize("name", SHIPPED)
def test_fmi3_results_equal_the_fmi2_fmu(fmus3, name):
    md = read_model_description(str(fmu_path(name)))
    h = md.defaultExperiment.stepSize
    h = float(h) if h else 0.1
    kwargs = dict(stop_time=3 * h, output_interval=h)
    r2 = simulate_fmu(str(fmu_path(name)), **kwargs)
    r3 = simulate_fmu(str(fmus3[name]), **kwargs)
    assert np.array_equal(r2["time"], r3["time"])
    compared = 0
    for column in r2.dtype.names[1:]:
        a, b = r2[column], element(r3, column)
        scale = max(1.0, float(np.max(np.abs(a))))
        assert np.max(np.abs(a - b)) <= 1e-12 * scale, column
        compared += 1
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert compared == len(outputs) > 0


def test_fmi3_state_serialization_continues_in_a_second_instance(tmp_path):
    fmu = export3(ROOT / "tests" / "models" / "fmu_static.toml", tmp_path / "Static3.fmu")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu), str(tmp_path / "unzipped"))

    def slave(instance):
        s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
        s.instantiate()
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    a = slave("a")
    a.doStep(0.0, 0.1)
    blob = a.serializeFMUState(a.getFMUState())
    results = []
    for k in range(3):
        a.setFloat64([vr["tip.F"]], [0.0, 0.0, -10.0 * (k + 2)])
        a.doStep(0.1 + 0.1 * k, 0.1)
        results.append(a.getFloat64([vr["tip.u"]], 3))
    b = slave("b")
    b.setFMUState(b.deserializeFMUState(blob))
    for k in range(3):
        b.setFloat64([vr["tip.F"]], [0.0, 0.0, -10.0 * (k + 2)])
        b.doStep(0.1 + 0.1 * k, 0.1)
        assert b.getFloat64([vr["tip.u"]], 3) == results[k]
    assert results[-1][2] < results[0][2] < 0.0, "a growing downward tip load"
    a.freeInstance()
    b.freeInstance()


def test_fmi3_intermediate_updates_and_early_return_in_fmpy(tmp_path):
    """fmpy's intermediateUpdate callback: called at every internal step (dt = 1 ms) with
    that step's outputs, readable from inside the callback; an early return requested at
    3 ms ends the 5 ms step there, and the next step continues from it."""
    text = (ROOT / "tests" / "models" / "fmu_static.toml").read_text()
    text = text.replace('analysis = "static"', 'analysis = "dynamic"').replace(
        "dt = 0.01", "dt = 0.001")
    model = tmp_path / "model.toml"
    model.write_text(text)
    fmu = export3(model, tmp_path / "Dynamic3.fmu")
    md = read_model_description(str(fmu))
    assert md.coSimulation.providesIntermediateUpdate
    assert md.coSimulation.canReturnEarlyAfterIntermediateUpdate
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu), str(tmp_path / "unzipped"))

    def slave(instance, **kwargs):
        s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
        s.instantiate(**kwargs)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    seen = []
    holder = {}

    def on_update(env, t, set_requested, get_allowed, finished, can_return_early,
                  early_return_requested, early_return_time):
        seen.append((t, set_requested, get_allowed, finished, can_return_early,
                     holder["s"].getFloat64([vr["tip.u"]], 3)))
        if abs(t - 3e-3) < 1e-12:
            early_return_requested[0] = True
            early_return_time[0] = t

    s = slave("observed", earlyReturnAllowed=True, intermediateUpdate=on_update,
              requiredIntermediateVariables=[vr["tip.u"]])
    holder["s"] = s
    assert s.doStep(0.0, 5e-3) == (False, False, True, 3e-3)
    assert s.doStep(3e-3, 2e-3) == (False, False, False, 5e-3)
    times = [x[0] for x in seen]
    assert np.allclose(times, [1e-3, 2e-3, 3e-3, 4e-3, 5e-3], rtol=0, atol=1e-15), times
    assert all(x[1:5] == (False, True, True, True) for x in seen)

    plain = slave("plain")
    for k in range(5):
        plain.doStep(k * 1e-3, 1e-3)
        assert seen[k][5] == plain.getFloat64([vr["tip.u"]], 3), k
    assert seen[4][5][2] < -1e-6, "the tip moves down under its load"
