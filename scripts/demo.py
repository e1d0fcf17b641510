# SPDX-License-Identifier: GPL-3.0-or-later
"""The demo: map every bundled sample with the mapping that fits its shape, export it with the new UVs
and preview it with the UV test grid: ``python scripts/demo.py --out out/demo`` (``make demo``)."""

import argparse
import sys
from pathlib import Path

from scripts import batch

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"

# The shape decides the mapping (the course material's rule); where no analytic mapping fits, Auto finds
# the best clean layout (the unfolding for the developable lamp shade, the Fast atlas for the ring and the
# monkey) and says why.
# Some samples also get a solid texture.
CHOICES = {
    "can": ("CYLINDRICAL", None),
    "lamp_shade": ("UNFOLD", None),
    "globe": ("SPHERICAL", None),
    "globe_ico": ("SPHERICAL", "GRANITE"),
    "crate": ("CUBE", "WOOD"),
    "monkey": ("AUTO", "MARBLE"),
    "ring": ("AUTO", "MARBLE"),
    "sign": ("PLANAR", None),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "demo")
    parser.add_argument("--preview", type=int, default=128)
    batch.add_mapping_arguments(parser)
    args = parser.parse_args(argv)
    jobs = [(SAMPLES / f"{name}.obj", batch.options_from(args, kind), texture)
            for name, (kind, texture) in CHOICES.items()]
    failures = batch.run_jobs(jobs, args.out, "Textury", SAMPLES / "uv_grid.png", args.preview)
    print(f"\nDemo outputs (OBJ with the new UVs, baked marble, wood and granite maps, PNG previews) are in "
          f"{args.out.resolve()}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
