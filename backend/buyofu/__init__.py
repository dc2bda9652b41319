"""Buyo-fu motion core.

Pure Python (numpy, scipy, PyWavelets, ezc3d): readers for BVH, ASF/AMC, C3D and six-DOF
sensor CSV into one :class:`~buyofu.motion.Motion`, the five-part body model, the
features and segmentation methods of Yukawa, Obara & Tamamoto (IPSJ 2004), and the
paper's metrics. Never imports web or worker code (enforced by import-linter).

Output convention, used everywhere: a boundary ``b`` is a 0-based frame index at the
file's own frame rate meaning "a new primitive starts at frame b". Boundaries are
sorted, unique and lie in ``1 .. n_frames - 1``. Primitives are half-open
``[start, end)`` frame ranges that tile ``[0, n_frames)``.
"""

from buyofu.errors import MotionFormatError
from buyofu.motion import IngestReport, Motion

__version__ = "0.1.0"

__all__ = ["IngestReport", "Motion", "MotionFormatError", "__version__"]
