"""Shared fixtures of the FMU compliance tests: the packaged FMUs (scripts/package.sh)."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = sorted(p.parent.name for p in (ROOT / "fmu").glob("*/model.toml"))


def fmu_path(name):
    path = ROOT / "out" / "fmu" / f"{name}.fmu"
    assert path.is_file(), f"{path} missing: run bash scripts/package.sh"
    return path


@pytest.fixture(params=SHIPPED)
def shipped(request):
    """Path of each shipped FMU."""
    return fmu_path(request.param)


@pytest.fixture
def test_fmu():
    """The FMU tests' static cantilever (tests/models/fmu_static.toml)."""
    path = ROOT / "out" / "test-fmu" / "StaticCantilever.fmu"
    assert path.is_file(), f"{path} missing: run bash scripts/package.sh"
    return path
