"""buyofu.writers.bvh: a Motion written as BVH reads back to the same joint positions,
with the project's reader and with bvhio; what cannot be written is refused with why."""

from __future__ import annotations

import io

import numpy as np
import pytest

from buyofu.motion import Motion
from buyofu.readers import read_motion
from buyofu.readers.bvh import parse_bvh
from buyofu.synthetic import demo_motion
from buyofu.writers import bvh_refusal, bvh_text, write_bvh
from tests.core.conftest import needs_shared


def _read_back(text: str, units: str | None = None) -> Motion:
    return parse_bvh(text.encode(), "written.bvh", units=units)


def test_a_synthetic_take_reads_back_to_the_same_positions():
    motion, _ = demo_motion(seconds=5.0)
    back = _read_back(bvh_text(motion))
    assert back.names == motion.names and back.parents == motion.parents
    assert back.fps == motion.fps and back.n_frames == motion.n_frames
    np.testing.assert_allclose(back.positions, motion.positions, atol=2e-5)


@pytest.mark.parametrize("units", ["cm", "m", "mm", "in"])
def test_units_and_a_decimation_step_are_written(units):
    motion, _ = demo_motion(seconds=4.0, fps=60.0)
    # a BVH file does not say its unit: the reader is told (its guess is for cm files)
    back = _read_back(bvh_text(motion, frames=slice(0, None, 2), units=units), units=units)
    assert back.fps == 30.0 and back.n_frames == motion.n_frames // 2
    np.testing.assert_allclose(back.positions, motion.positions[::2], atol=5e-5)


@pytest.mark.parametrize("order", ["ZXY", "XYZ", "YZX"])
def test_every_rotation_order_reads_back(order):
    motion, _ = demo_motion(seconds=3.0)
    back = _read_back(bvh_text(motion, order=order))
    np.testing.assert_allclose(back.positions, motion.positions, atol=2e-5)


@pytest.mark.parametrize(
    "source, options",
    [("86_01.bvh", {}), ("86_01.amc", {"asf": "86.asf"})],
)
def test_the_cmu_take_from_bvh_and_from_asf_amc_reads_back(source, options, tmp_path):
    path = needs_shared("cmu", source)
    kw = {k: needs_shared("cmu", v) for k, v in options.items()}
    motion = read_motion(path, **kw)
    out = tmp_path / "out.bvh"
    write_bvh(motion, out, frames=slice(0, 600))
    back = read_motion(out)
    assert back.names == motion.names
    np.testing.assert_allclose(back.positions, motion.positions[:600], atol=1e-5)


def test_bvhio_reads_the_written_file_to_the_same_positions(tmp_path):
    bvhio = pytest.importorskip("bvhio")
    motion, _ = demo_motion(seconds=3.0)
    out = tmp_path / "out.bvh"
    write_bvh(motion, out)
    root = bvhio.readAsHierarchy(str(out))
    for frame in (0, 45, motion.n_frames - 1):
        root.loadPose(frame)
        for joint, _, _ in root.layout():
            theirs = np.array(joint.PositionWorld, dtype=np.float64) * 0.01  # cm → m
            ours = motion.point(joint.Name)[frame].astype(np.float64)
            np.testing.assert_allclose(ours, theirs, atol=5e-5)


def test_a_marker_only_motion_is_refused_with_the_reason():
    markers = Motion(np.zeros((10, 3, 3)), 30.0, ("a", "b", "c"), (-1, -1, -1))
    assert "no joint rotations" in (bvh_refusal(markers) or "")
    with pytest.raises(ValueError, match="no joint rotations"):
        write_bvh(markers, io.StringIO())


def test_missing_samples_and_bad_options_are_refused():
    motion, _ = demo_motion(seconds=2.0)
    holey = Motion(
        motion.positions.copy(),
        motion.fps,
        motion.names,
        motion.parents,
        orientations=motion.orientations,
        is_end_site=motion.is_end_site,
    )
    holey.positions[7, 0] = np.nan
    with pytest.raises(ValueError, match="frame 7"):
        bvh_text(holey)
    with pytest.raises(ValueError, match="units"):
        bvh_text(motion, units="ft")
    with pytest.raises(ValueError, match="order"):
        bvh_text(motion, order="ZZY")
    with pytest.raises(ValueError, match="no frames"):
        bvh_text(motion, frames=slice(5, 5))


def test_names_are_made_valid_and_unique():
    motion, _ = demo_motion(seconds=1.0)
    names = list(motion.names)
    names[1], names[2] = "left arm", "left arm"
    renamed = Motion(
        motion.positions,
        motion.fps,
        tuple(names),
        motion.parents,
        orientations=motion.orientations,
        is_end_site=motion.is_end_site,
    )
    back = _read_back(bvh_text(renamed))
    assert back.names[1:3] == ("left_arm", "left_arm_2")
