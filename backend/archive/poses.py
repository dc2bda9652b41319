"""A few poses across a take, for the library's thumbnail (a pose strip per capture).

Reads only the frames it needs from the stored positions (little-endian float32,
frame-major, ``n_frames x n_points x 3``, metres, Y up), so a long take costs no more
than a short one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from archive.models import Capture

MAX_POSES = 12


def pose_frames(n_frames: int, n: int) -> list[int]:
    """``n`` frames spread over the take: the middles of ``n`` equal stretches."""
    n = max(1, min(n, n_frames))
    return sorted({min(n_frames - 1, int((i + 0.5) * n_frames / n)) for i in range(n)})


def pose_strip(capture: Capture, n: int = 5) -> dict[str, Any]:
    """``n`` poses seen from the front: per pose its frame, time (s) and each point's
    ``[x, y]`` in metres (x right, y up), ``None`` for a missing sample; the skeleton's
    ``parents`` to draw the bones."""
    frames = pose_frames(capture.n_frames, n)
    per_frame = capture.n_points * 3 * 4
    poses = []
    with capture.motion_file.open("rb") as f:
        for frame in frames:
            f.seek(frame * per_frame)
            xyz = np.frombuffer(f.read(per_frame), "<f4").reshape(capture.n_points, 3)
            points = [
                None if not (math.isfinite(x) and math.isfinite(y)) else [round(x, 3), round(y, 3)]
                for x, y in xyz[:, :2].astype(float).tolist()
            ]
            poses.append({"frame": frame, "time_s": frame / capture.fps, "points": points})
    skeleton = capture.skeleton or {}
    parents = list(skeleton.get("parents") or [-1] * capture.n_points)
    return {"capture": str(capture.id), "parents": parents, "poses": poses}
