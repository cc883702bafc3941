#!/usr/bin/env python3
"""Convert the npm package `bunny` (the Stanford bunny as JS arrays) to an OBJ file.

Usage: npm pack bunny && tar xzf bunny-*.tgz && python3 bunny_to_obj.py package/index.js OUT.obj
The numbers are written with Python's shortest round-trip repr, so they are the package's own.
"""
import json
import re
import sys


def main(src, out):
    text = open(src).read()
    arrays = dict(
        (m.group(1), json.loads(m.group(2)))
        for m in re.finditer(r"exports\.(\w+)\s*=\s*(\[.*?\]\])", text, re.S)
    )
    positions, cells = arrays["positions"], arrays["cells"]
    with open(out, "w") as f:
        f.write("# Stanford bunny from the npm package `bunny` 1.0.1 (Mikola Lysenko),\n")
        f.write("# converted by tools/normals-reference/bunny_to_obj.py\n")
        for p in positions:
            f.write("v %s %s %s\n" % tuple(repr(float(c)) for c in p))
        for c in cells:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in c))
    print(f"{out}: {len(positions)} vertices, {len(cells)} triangles")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
