#!/usr/bin/env python3
"""Per-vertex normals of a triangle OBJ by libigl, the independent reference for shadelab-mesh.

Usage: python3 -m venv V && V/bin/pip install libigl numpy
       V/bin/python reference_normals.py MESH.obj OUT.csv

Writes one row per vertex, in the OBJ's `v` order: the position (x y z as read) and the unit
normal under libigl's three per-vertex weightings, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_UNIFORM,
_AREA (libigl's DEFAULT) and _ANGLE. libigl gives a face whose cross product is exactly zero the
normal (0, 0, 0), so such faces add nothing under any weighting (also under UNIFORM); the script
counts them. Vertices used by no face get NaN from libigl and are written as "nan".
"""
import sys

import igl
import numpy as np


def read_obj(path):
    v, f = [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            v.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            idx = [int(x.split("/")[0]) for x in t[1:]]
            idx = [i - 1 if i > 0 else len(v) + i for i in idx]
            for k in range(1, len(idx) - 1):  # fan, as shadelab and tobj do
                f.append([idx[0], idx[k], idx[k + 1]])
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64)


def main(src, out):
    V, F = read_obj(src)
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    zero = int(np.sum(np.linalg.norm(cross, axis=1) == 0.0))
    kinds = [
        ("uniform", igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_UNIFORM),
        ("area", igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA),
        ("angle", igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_ANGLE),
    ]
    normals = [igl.per_vertex_normals(V, F, w) for _, w in kinds]
    with open(out, "w") as f:
        f.write(f"# libigl per_vertex_normals of {src.split('/')[-1]}: {len(V)} vertices, ")
        f.write(f"{len(F)} triangles, {zero} with zero cross product\n")
        f.write("x,y,z," + ",".join(f"{k}_n{c}" for k, _ in kinds for c in "xyz") + "\n")
        for i in range(len(V)):
            row = [repr(float(c)) for c in V[i]]
            for n in normals:
                row += ["%.9g" % c for c in n[i]]
            f.write(",".join(row) + "\n")
    print(f"{out}: {len(V)} rows, {zero} zero-area faces")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
