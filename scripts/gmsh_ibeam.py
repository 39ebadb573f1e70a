"""Meshes an I-beam section with Gmsh (the `gmsh` PyPI package) for fmu/IBeamCantilever.

The section of an IPE 200 steel profile without its root fillets: height 200 mm, flange
width 100 mm, flange thickness 8.5 mm, web thickness 5.6 mm, centred on the origin with the
web along Gmsh y (the section's x3) and the flanges along Gmsh x (x2). It is built of seven
rectangles (each flange cut into two overhangs and the part over the web, and the web),
fragmented so that they share their edges, and meshed transfinite with 8-node quadrangles
(Q8): the fields of bending and extension are then represented exactly. The one physical
surface group is named after the material, "steel" (the model file's [[material]] name).

Usage: python scripts/gmsh_ibeam.py [--out fmu/IBeamCantilever/ibeam.msh]
The .msh is committed, so building and testing need no Gmsh; this script remakes it.
"""
import argparse
import os

import gmsh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# IPE 200 (m), fillets left out
HEIGHT, WIDTH, T_FLANGE, T_WEB = 0.200, 0.100, 0.0085, 0.0056
# elements through the flange and web thickness, along an overhang, along the web
N_THICK, N_OVERHANG, N_WEB = 2, 8, 24


def mesh(path):
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("ibeam")
    occ = gmsh.model.occ
    half_h, half_w, half_t = HEIGHT / 2, WIDTH / 2, T_WEB / 2
    web_h = HEIGHT - 2 * T_FLANGE
    # (x, y, dx, dy, divisions along x, along y)
    boxes = [(-half_t, -web_h / 2, T_WEB, web_h, N_THICK, N_WEB)]
    for y in (-half_h, half_h - T_FLANGE):
        boxes += [(-half_w, y, half_w - half_t, T_FLANGE, N_OVERHANG, N_THICK),
                  (-half_t, y, T_WEB, T_FLANGE, N_THICK, N_THICK),
                  (half_t, y, half_w - half_t, T_FLANGE, N_OVERHANG, N_THICK)]
    tags = [occ.addRectangle(x, y, 0, dx, dy) for x, y, dx, dy, _, _ in boxes]
    occ.fragment([(2, tags[0])], [(2, t) for t in tags[1:]])
    occ.synchronize()
    # transfinite curves: the divisions of the box each curve belongs to, by direction
    for dim, surface in gmsh.model.getEntities(2):
        x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, surface)
        # (OCC bounding boxes are padded by a tolerance: take the nearest corner)
        box = min(boxes, key=lambda b: abs(b[0] - x0) + abs(b[1] - y0))
        for _, curve in gmsh.model.getBoundary([(dim, surface)], oriented=False):
            cx0, cy0, _, cx1, cy1, _ = gmsh.model.getBoundingBox(1, curve)
            n = box[4] if abs(cx1 - cx0) > abs(cy1 - cy0) else box[5]
            gmsh.model.mesh.setTransfiniteCurve(curve, n + 1)
        gmsh.model.mesh.setTransfiniteSurface(surface)
        gmsh.model.mesh.setRecombine(dim, surface)
    surfaces = [s for _, s in gmsh.model.getEntities(2)]
    gmsh.model.addPhysicalGroup(2, surfaces, name="steel")
    gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(2)
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    gmsh.write(path)
    n = sum(len(t) for t in gmsh.model.mesh.getElements(2)[1])
    gmsh.finalize()
    return n


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "fmu", "IBeamCantilever",
                                                      "ibeam.msh"))
    args = parser.parse_args()
    n = mesh(args.out)
    print(f"wrote {args.out} ({n} Q8 elements)")


if __name__ == "__main__":
    main()
