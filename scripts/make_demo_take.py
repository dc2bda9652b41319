"""Make the demo take shipped in backend/archive/demo/: CMU 86_01 at 30 fps as BVH.

    .venv/bin/python scripts/make_demo_take.py [../shared/data/cmu]

Reads the original ASF/AMC (86.asf, 86_01.amc, 120 fps) with the project's own reader,
keeps every 4th frame (120 → 30 fps; a dancer's movement has little above 10 Hz, so no
filter is needed before the step), writes it with the project's BVH writer (cm, ZXY,
2 decimals = 0.1 mm and 0.01°) and gzips it. Prints the size and the largest difference
between the written take read back and the original's frames, in millimetres.
"""

from __future__ import annotations

import gzip
import io
import sys
from pathlib import Path

import numpy as np

from buyofu.readers import read_motion
from buyofu.writers.bvh import write_bvh

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "backend" / "archive" / "demo" / "cmu_86_01_30fps.bvh.gz"
STEP = 4


def main(folder: Path) -> None:
    motion = read_motion(folder / "86_01.amc", asf=folder / "86.asf", fps=120.0)
    text = io.StringIO()
    write_bvh(motion, text, frames=slice(None, None, STEP), units="cm", order="ZXY", decimals=2)
    data = text.getvalue().encode()
    OUT.write_bytes(gzip.compress(data, mtime=0))
    back_path = OUT.with_suffix("")  # read back through the reader, from a real .bvh file
    back_path.write_bytes(data)
    try:
        back = read_motion(back_path)
    finally:
        back_path.unlink()
    want = motion.positions[::STEP]
    idx = [motion.names.index(n) for n in back.names if n in motion.names]
    got = back.positions[:, [back.names.index(motion.names[i]) for i in idx]]
    err_mm = float(np.nanmax(np.abs(got - want[:, idx]))) * 1000
    print(
        f"{OUT.relative_to(REPO)}: {back.n_frames} frames at {back.fps:g} fps,"
        f" {len(data)} bytes of BVH, {OUT.stat().st_size} gzipped; largest difference"
        f" from the original's frames {err_mm:.2f} mm"
    )


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO.parent / "shared" / "data" / "cmu")
