"""The ParaView series of `beamfmu simulate --vtk` read by an independent reader (meshio):
counts of points and cells, point data, times in the .pvd, the tip displacement against
the CSV of the same run."""

import csv
import os
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import meshio
import numpy as np

from conftest import ROOT

BEAMFMU = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "beamfmu"


def test_meshio_reads_the_cantilever_series(tmp_path):
    out = tmp_path / "out.csv"
    subprocess.run([str(BEAMFMU), "simulate", str(ROOT / "fmu/LayeredCantilever/model.toml"),
                    "--t-end", "1e-4", "--interval", "5e-5", "--out", str(out),
                    "--vtk", str(tmp_path / "vtk"), "--vtk-field", "von_mises"], check=True)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    collection = ET.parse(tmp_path / "vtk" / "LayeredCantilever.pvd").getroot()
    datasets = collection.findall("./Collection/DataSet")
    assert [float(d.get("timestep")) for d in datasets] == [float(r["time"]) for r in rows]
    assert len(rows) == 3
    for d, row in zip(datasets, rows):
        mesh = meshio.read(tmp_path / "vtk" / d.get("file"))
        # 21 stations (5 cubic elements, 4 parts each) × (128 outline points + 1 on the line)
        assert mesh.points.shape == (21 * 129, 3)
        assert len(mesh.cells_dict["quad"]) == 20 * 128
        assert len(mesh.cells_dict["line"]) == 20
        assert set(mesh.point_data) == {"displacement", "sectional_loads", "von_mises"}
        tip = mesh.point_data["displacement"][-1]
        expected = [float(row[f"tip.u[{i}]"]) for i in (1, 2, 3)]
        assert np.allclose(tip, expected, rtol=0, atol=1e-12)
        assert (mesh.point_data["von_mises"] >= 0).all()
