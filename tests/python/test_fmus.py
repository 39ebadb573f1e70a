"""FMU compliance and behaviour through independent tools: fmpy (validation, simulation,
FMU states, derivatives), fmutool -check, nm, ldd, and the archive's layout."""

import ctypes
import math
import os
import pathlib
import shutil
import stat
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.validation import validate_fmu

from conftest import ROOT, SHIPPED

FUNCTIONS = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate
fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode
fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal
fmi2SetInteger fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
fmi2GetBooleanStatus fmi2GetStringStatus""".split()

SYSTEM_LIBRARIES = ("linux-vdso", "libc.so", "libm.so", "libgcc_s.so", "ld-linux",
                    "libpthread.so", "libdl.so", "librt.so")


def shared_library(fmu, tmp_path):
    name = read_model_description(str(fmu)).coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu) as z:
        z.extract(f"binaries/linux64/{name}.so", tmp_path)
    return tmp_path / "binaries" / "linux64" / f"{name}.so"


def test_every_shipped_model_is_packaged():
    assert len(SHIPPED) >= 2
    for name in SHIPPED:
        assert (ROOT / "out" / "fmu" / f"{name}.fmu").is_file()


def test_fmpy_validate_reports_no_problem(shipped):
    assert validate_fmu(str(shipped)) == []


def test_fmutool_check_passes(shipped):
    tool = pathlib.Path(sys.executable).with_name("fmutool")
    r = subprocess.run([str(tool), "-input", str(shipped), "-check"],
                       capture_output=True, text=True, timeout=600)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No semantic error" in out, out
    assert "ERROR" not in out, out


def test_all_34_functions_are_exported(shipped, tmp_path):
    so = shared_library(shipped, tmp_path)
    r = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True,
                       text=True, check=True)
    exported = {line.split()[-1] for line in r.stdout.splitlines()
                if line.split()[-1].startswith("fmi2")}
    assert exported == set(FUNCTIONS), set(FUNCTIONS) ^ exported
    assert len(FUNCTIONS) == 34


def test_only_system_libraries_are_linked(shipped, tmp_path):
    so = shared_library(shipped, tmp_path)
    r = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True)
    for line in r.stdout.splitlines():
        lib = line.strip().split()[0].rsplit("/", 1)[-1]
        assert lib.startswith(SYSTEM_LIBRARIES), line
        assert "not found" not in line, line


def test_archive_layout_is_deterministic(shipped):
    with zipfile.ZipFile(shipped) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        assert names == sorted(names)
        name = read_model_description(str(shipped)).coSimulation.modelIdentifier
        for required in ["modelDescription.xml", f"binaries/linux64/{name}.so",
                         "resources/model.toml", "documentation/index.html"]:
            assert required in names
        for i in infos:
            assert "\\" not in i.filename
            assert i.date_time == (1980, 1, 1, 0, 0, 0)
            mode = i.external_attr >> 16
            assert not stat.S_ISLNK(mode)
            if not i.is_dir():
                assert i.compress_type == zipfile.ZIP_DEFLATED
        html = z.read("documentation/index.html").decode()
        xml = z.read("modelDescription.xml").decode()
        for v in read_model_description(str(shipped)).modelVariables:
            assert v.name in html
        kept = (ROOT / "modelDescription" / f"{name}.xml").read_text()
        assert xml == kept


def test_static_fmu_simulates_with_start_values(test_fmu):
    r = simulate_fmu(str(test_fmu), stop_time=0.3, output_interval=0.1)
    assert r["tip.u[3]"][-1] < -0.01
    assert np.all(np.isfinite(r["tip.u[3]"]))


def test_arch_below_its_limit_load():
    # P = 300 < 897 (the limit load): a static equilibrium; reading it twice changes nothing
    r = simulate_fmu(str(ROOT / "out" / "fmu" / "CircularArch.fmu"), stop_time=0.2,
                     output_interval=0.1, start_values={"crown.F[2]": -300.0})
    assert r["crown.u[2]"][-1] < -10.0
    assert r["crown.u[2]"][-1] == r["crown.u[2]"][1]


def test_arch_beyond_its_limit_load_is_discarded():
    # the paper's crown load, 1000, lies beyond the limit load 897 (the shipped one, 800,
    # below it): load control finds no equilibrium; the importer is told (fmi2GetReal of the
    # initial outputs returns fmi2Error, a step would be fmi2Discard) and nothing crashes
    with pytest.raises(Exception, match=r"status [23] \((error|discard)\)"):
        simulate_fmu(str(ROOT / "out" / "fmu" / "CircularArch.fmu"), stop_time=0.1,
                     output_interval=0.1, start_values={"crown.F[2]": -1000.0})


def test_dynamic_fmu_simulates():
    r = simulate_fmu(str(ROOT / "out" / "fmu" / "LayeredCantilever.fmu"), stop_time=2e-4,
                     output_interval=1e-4)
    assert r["tip.u[3]"][-1] > 0.0, "the tip load acts upwards"
    assert "tip.a[3]" in r.dtype.names


def test_resource_folder_with_space_percent_and_utf8(test_fmu, tmp_path):
    target = tmp_path / "dir with space 100% é"
    extract(str(test_fmu), str(target))
    r = simulate_fmu(str(target), stop_time=0.1, output_interval=0.1)
    assert r["tip.u[3]"][-1] < -0.01


_KEEP_ALIVE = []


def slave(fmu, tmp_path, name="inst", messages=None):
    md = read_model_description(str(fmu))
    unzip = extract(str(fmu), str(tmp_path / name))
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    callbacks = None
    if messages is not None:
        def log(env, instance, status, category, message):
            messages.append((instance.decode(), status, category.decode(), message.decode()))
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(ctypes.CDLL(None).calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(ctypes.CDLL(None).free)
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(callbacks))
        # fmpy's logger proxy keeps the last logger globally: keep ours alive for good
        _KEEP_ALIVE.append((log, callbacks))
    s.instantiate(callbacks=callbacks)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return md, s


def refs(md, names):
    by = {v.name: v.valueReference for v in md.modelVariables}
    return [by[n] for n in names]


def test_logger_gets_the_instance_name_and_errors(test_fmu, tmp_path):
    messages = []
    md, s = slave(test_fmu, tmp_path, "named instance", messages)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=5.0, communicationStepSize=0.1)
    assert any(m[0] == "named instance" and m[2] == "logStatusError"
               and "currentCommunicationPoint" in m[3] for m in messages), messages
    s.freeInstance()
    from fmpy.fmi2 import defaultCallbacks
    from fmpy.logging import addLoggerProxy
    addLoggerProxy(ctypes.byref(defaultCallbacks))  # give fmpy its own logger back


def test_serialized_state_continues_in_a_second_instance(test_fmu, tmp_path):
    md, a = slave(test_fmu, tmp_path, "a")
    f3, u3 = refs(md, ["tip.F[3]", "tip.u[3]"])
    a.doStep(0.0, 0.1)
    blob = a.serializeFMUstate(a.getFMUstate())
    results = []
    for s in [a]:
        for k in range(3):
            s.setReal([f3], [-10.0 * (k + 2)])
            s.doStep(0.1 + 0.1 * k, 0.1)
            results.append(s.getReal([u3])[0])
    md, b = slave(test_fmu, tmp_path, "b")
    b.setFMUstate(b.deSerializeFMUstate(blob))
    again = []
    for k in range(3):
        b.setReal([f3], [-10.0 * (k + 2)])
        b.doStep(0.1 + 0.1 * k, 0.1)
        again.append(b.getReal([u3])[0])
    assert again == results
    with pytest.raises(FMICallException):
        b.deSerializeFMUstate(blob[:-3])
    a.freeInstance()
    b.freeInstance()


def test_nan_input_is_refused_and_a_failed_step_discards(test_fmu, tmp_path):
    md, s = slave(test_fmu, tmp_path, "nan")
    f1, = refs(md, ["tip.F[1]"])
    s.doStep(0.0, 0.1)
    before = s.getReal([f1])
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(FMICallException) as e:
            s.setReal([f1], [bad])
        assert "status 3" in str(e.value)  # fmi2Error
        assert s.getReal([f1]) == before, "not applied"
    s.setReal([f1], [1e30])  # far beyond what the beam carries: no equilibrium
    with pytest.raises(FMICallException) as e:
        s.doStep(0.1, 0.1)
    assert "status 2" in str(e.value)
    assert s.getRealStatus(2) == 0.1  # fmi2LastSuccessfulTime
    s.freeInstance()


def test_directional_derivative_matches_finite_differences(test_fmu, tmp_path):
    md, s = slave(test_fmu, tmp_path, "dd")
    f3, u3, th2 = refs(md, ["tip.F[3]", "tip.u[3]", "tip.theta[2]"])
    s.doStep(0.0, 0.1)
    d = s.getDirectionalDerivative([u3, th2], [f3], [1.0])
    state = s.getFMUstate()
    f0 = s.getReal([f3])[0]
    out = []
    for sign in (1, -1):
        s.setFMUstate(state)
        s.setReal([f3], [f0 + sign * 0.01])
        s.doStep(0.1, 0.1)
        out.append(s.getReal([u3, th2]))
    fd = [(p - m) / 0.02 for p, m in zip(*out)]
    for a, b in zip(d, fd):
        assert abs(a - b) <= 1e-4 * abs(b)
    s.freeInstance()


def test_tip_velocity_feedback_damps_the_cantilever():
    # the README's demo (scripts/tip_damping.py) at 10 ms: the closed loop's oscillation
    # amplitude over the last quarter is below 5 mm, which the open loop exceeds tenfold
    import importlib.util
    spec = importlib.util.spec_from_file_location("tip_damping", ROOT / "scripts" / "tip_damping.py")
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    fmu = str(ROOT / "out" / "fmu" / "LayeredCantilever.fmu")
    _, open_u3, _ = demo.run(0.01, 0.0, fmu=fmu)
    _, closed_u3, _ = demo.run(0.01, 1000.0, fmu=fmu)
    assert demo.amplitude(open_u3) > 0.05
    assert demo.amplitude(closed_u3) < 0.005


def test_fmpy_reproduces_beamfmu_simulate(tmp_path):
    # the example-1 FMU in fmpy.simulate_fmu and `beamfmu simulate` of the same model, with
    # communication step = output interval = 10 dt: the same solver, 1e-10 relative
    csv = tmp_path / "ex1.csv"
    subprocess.run([str(pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "beamfmu"), "simulate",
                    str(ROOT / "fmu" / "LayeredCantilever" / "model.toml"), "--t-end", "2e-3",
                    "--interval", "1e-4", "--out", str(csv)], check=True)
    ref = np.genfromtxt(csv, delimiter=",", names=True, deletechars="")
    r = simulate_fmu(str(ROOT / "out" / "fmu" / "LayeredCantilever.fmu"), stop_time=2e-3,
                     output_interval=1e-4)
    assert len(r) == len(ref)
    for name in ("tip.u[3]", "tip.v[3]", "p1.eps22"):
        scale = np.max(np.abs(ref[name]))
        assert scale > 0
        assert np.max(np.abs(r[name] - ref[name])) <= 1e-10 * scale, name


LONG_BEAM = (ROOT / "tests" / "models" / "long_cantilever.toml").read_text()


def test_a_long_beam_on_two_threads_gives_the_bits_of_one(tmp_path):
    # tests/models/long_cantilever.toml, 300 elements: the FMU keeps a helper thread for its element loops (threads = 2, the
    # default, from 256 elements), joined in fmi2FreeInstance before fmpy unloads the
    # library; `threads = 1` must give the same outputs bit for bit, over instances loaded
    # and freed in turn
    tool = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "beamfmu"
    library = ROOT / "out" / "lib" / "libbeamfmu.so"
    results = {}
    for threads in (2, 1, 2):
        model = tmp_path / f"long{threads}.toml"
        model.write_text(LONG_BEAM.rstrip() + f"\nthreads = {threads}\n")
        fmu = tmp_path / f"long{threads}.fmu"
        subprocess.run([str(tool), "export", str(model), "-o", str(fmu), "--binary",
                        str(library)], check=True, capture_output=True)
        r = simulate_fmu(str(fmu), stop_time=2e-4, output_interval=5e-5)
        assert np.max(np.abs(r["tip.u[2]"])) > 1e-7
        if threads in results:
            assert r.tobytes() == results[threads].tobytes()
        results[threads] = r
    assert results[1].tobytes() == results[2].tobytes()
