"""Regenerates the Gmsh fixtures of src/section/gmsh.rs (needs the `gmsh` Python package).

Run from this folder: python3 generate.py
"""
import math

import gmsh


def two_squares(path, version, quads, order, incomplete, flip, extra_group=False):
    """[0,1]x[0,1] "steel" beside [1,2]x[0,1] "foam", sharing their edge; a curve group."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    occ = gmsh.model.occ
    a = occ.addRectangle(0, 0, 0, 1, 1)
    b = occ.addRectangle(1, 0, 0, 1, 1)
    occ.fragment([(2, a)], [(2, b)])
    if flip:  # half a turn about x: normal -z, so Gmsh writes clockwise elements
        occ.rotate([(2, a), (2, b)], 0, 0, 0, 1, 0, 0, math.pi)
    occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [a], name="steel")
    gmsh.model.addPhysicalGroup(2, [b], name="foam")
    if extra_group:
        gmsh.model.addPhysicalGroup(2, [a, b], name="section")
    curves = [c[1] for c in gmsh.model.getEntities(1)]
    gmsh.model.addPhysicalGroup(1, curves, name="edges")
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 0.5)
    gmsh.option.setNumber("Mesh.RecombineAll", 1 if quads else 0)
    gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1 if incomplete else 0)
    gmsh.model.mesh.generate(2)
    if order > 1:
        gmsh.model.mesh.setOrder(order)
    gmsh.option.setNumber("Mesh.MshFileVersion", version)
    gmsh.write(path)
    gmsh.finalize()


def disk(path, version):
    """A "steel" disk of radius 0.5 in 6-node triangles."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    d = gmsh.model.occ.addDisk(0, 0, 0, 0.5, 0.5)
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [d], name="steel")
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.3)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 0.3)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(2)
    gmsh.option.setNumber("Mesh.MshFileVersion", version)
    gmsh.write(path)
    gmsh.finalize()


two_squares("two_squares_q8_flipped_v41.msh", 4.1, True, 2, True, True)
two_squares("two_squares_t3_extra_group_v22.msh", 2.2, False, 1, False, False, extra_group=True)
two_squares("two_squares_q9_v22.msh", 2.2, True, 2, False, False)
disk("disk_t6_v41.msh", 4.1)
