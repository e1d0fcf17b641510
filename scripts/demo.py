# SPDX-License-Identifier: GPL-3.0-or-later
"""The demo: map every bundled sample with the mapping that fits its shape, export it with the new UVs
and preview it with the UV test grid: ``python scripts/demo.py --out out/demo`` (``make demo``)."""

import argparse
import sys
from pathlib import Path

from scripts import batch

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"

# The shape decides the mapping (the course material's rule); a later release chooses automatically.
CHOICES = {
    "can": "CYLINDRICAL",
    "lamp_shade": "CYLINDRICAL",
    "globe": "SPHERICAL",
    "globe_ico": "SPHERICAL",
    "crate": "CUBE",
    "monkey": "CUBE",
    "ring": "CYLINDRICAL",
    "sign": "PLANAR",
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "demo")
    parser.add_argument("--preview", type=int, default=128)
    batch.add_mapping_arguments(parser)
    args = parser.parse_args(argv)
    jobs = [(SAMPLES / f"{name}.obj", batch.options_from(args, kind)) for name, kind in CHOICES.items()]
    failures = batch.run_jobs(jobs, args.out, "Textury", SAMPLES / "uv_grid.png", args.preview)
    print(f"\nDemo outputs (OBJ with the new UVs, PNG previews with the UV grid) are in {args.out.resolve()}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
