"""Reference FLIP values for `cargo test` (tests/cli_compare.rs), from NVIDIA's own FLIP.

Runs the PyPI build of the reference implementation (`flip-evaluator`) on the images committed
beside this script and writes flip_reference.json. Run once, commit the JSON; the tests need no
Python:

    python3 -m venv /tmp/flipvenv && /tmp/flipvenv/bin/pip install flip-evaluator==1.7 numpy
    /tmp/flipvenv/bin/python tools/flip/reference_flip.py

The images are shadelab renders of uv-sphere-16x8 at 160x160 from `shadelab report --quick`
(section "shading"): gouraud.png / phong.png (8-bit, LDR) and flat.exr / phong.exr (HDR, the
Phong highlight exceeds 1).
"""

import json
import math
import os

import flip_evaluator as flip

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    out = {"flip_evaluator_version": "1.7", "ppd": 67.02064514160156}
    for key, ref, test, mode in [
        ("ldr_phong_vs_gouraud", "phong.png", "gouraud.png", "LDR"),
        ("hdr_phong_vs_flat", "phong.exr", "flat.exr", "HDR"),
    ]:
        _, mean, params = flip.evaluate(
            os.path.join(HERE, ref), os.path.join(HERE, test), mode
        )
        out[key] = {
            "reference": ref,
            "test": test,
            "mode": mode,
            "mean": float(mean),
            # LDR runs report infinite exposures; JSON has no infinity, so those become null.
            "parameters": {
                k: (v if not isinstance(v, float) or math.isfinite(v) else None)
                for k, v in params.items()
            },
        }
    with open(os.path.join(HERE, "flip_reference.json"), "w") as f:
        json.dump(out, f, indent=2, sort_keys=True)
        f.write("\n")
    print(json.dumps(out, indent=2, sort_keys=True))


if __name__ == "__main__":
    main()
