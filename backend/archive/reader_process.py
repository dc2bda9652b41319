"""Read one upload with the core in a short-lived process of its own (issue 10, item 8).

``python -m archive.reader_process REQUEST.json`` reads the take the request names
(``{"path", "name", "asf", "markers", "fps", "up_axis", "units", "motion_out"}``), writes the viewer's
positions (little-endian float32, frames x points x 3) to ``motion_out`` and prints one
JSON line: what the capture row needs (``fps``, ``n_frames``, ``skeleton``, ``ingest``,
``part_map``, ...), or ``{"error": message}`` for a file the reader refuses.

Reading a take costs several times its size in memory (the BVH reader holds the text,
the channels and the positions at once). In this process that memory is returned to the
system when it exits, so the web process stays at its own size whatever the upload's
(``archive.storage.read_for_ingest`` starts it for files over
``BUYOFU_UPLOAD_INLINE_READ_BYTES``). Imports only the core and the standard library.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from buyofu.body import auto_part_map
from buyofu.errors import MotionFormatError
from buyofu.motion import Motion
from buyofu.readers import read_motion
from buyofu.readers.marker_maps import parse_marker_map

FRAMES_PER_WRITE = 4096


def write_positions(motion: Motion, out: Path) -> None:
    """The positions as float32 in slices of frames (no full-size copy)."""
    with open(out, "wb") as f:
        for a in range(0, motion.n_frames, FRAMES_PER_WRITE):
            f.write(motion.positions[a : a + FRAMES_PER_WRITE].astype("<f4").tobytes())


def summary(motion: Motion) -> dict[str, Any]:
    """What a capture row stores about the take it was read from."""
    return {
        "fps": motion.fps,
        "n_frames": motion.n_frames,
        "duration_s": motion.duration,
        "n_points": motion.n_points,
        "skeleton": {
            "names": list(motion.names),
            "parents": list(motion.parents),
            "end_sites": [bool(x) for x in motion.is_end_site]
            if motion.is_end_site is not None
            else [],
        },
        "ingest": motion.report.to_dict() if motion.report else {},
        "part_map": auto_part_map(motion).to_dict(),
    }


def read(request: dict[str, Any]) -> dict[str, Any]:
    """Read the take, write its positions; the summary, or ``{"error": ...}``."""
    markers = None
    try:
        if request.get("markers"):
            mpath = Path(request["markers"])
            mname = request.get("markers_name") or "markers.json"
            try:
                text = mpath.read_bytes().decode("utf-8")
            except UnicodeDecodeError:
                return {"error": f"{mname}: a marker map is UTF-8 JSON text", "error_file": mname}
            markers = parse_marker_map(text, name=mname, stem=Path(mname).stem)
        motion = read_motion(
            request["path"],
            asf=request.get("asf") or None,
            markers=markers,
            fps=request.get("fps"),
            up_axis=request.get("up_axis"),
            units=request.get("units"),
            name=request["name"],
        )
    except MotionFormatError as exc:
        return {"error": str(exc), "error_file": exc.file}
    except MemoryError:
        return {"error": f"{request['name']}: too large to read"}
    write_positions(motion, Path(request["motion_out"]))
    return summary(motion)


def main() -> None:
    request = json.loads(Path(sys.argv[1]).read_text())
    print(json.dumps(read(request)))


if __name__ == "__main__":
    main()
