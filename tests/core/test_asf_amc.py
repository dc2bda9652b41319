"""The ASF/AMC reader: against the CMU BVH conversions of the same takes, hand-computed
poses of a tiny skeleton, and every kind of bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.errors import MotionFormatError
from buyofu.readers import read_motion
from buyofu.readers.acclaim import read_asf_amc
from buyofu.readers.bvh import read_bvh

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
CMU_TAKES = [("86_01", "86.asf"), ("13_29", "13.asf")]
INCH = 0.0254


def cmu_file(name: str) -> Path:
    path = SHARED_DATA / "cmu" / name
    if not path.exists():
        pytest.skip(f"shared development data not found: {path} (tests read ../shared/data)")
    return path


# A tiny skeleton: root -> upper -> lower, and root -> side. Lengths in inches.
TINY_ASF = """# a test skeleton
:version 1.10
:name tiny
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
  Two bones in a chain and one on the side.
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name upper
    direction 1 0 0
    length 2
    axis 0 0 90 XYZ
    dof rx
    limits (-180.0 180.0)
  end
  begin
    id 2
    name lower
    direction 0 1 0
    length 1
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-180.0 180.0)
           (-180.0 180.0)
           (-180.0 180.0)
  end
  begin
    id 3
    name side
    direction 0 0 1
    length 1
    axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root upper side
    upper lower
  end
"""

# Frame 1 is the rest pose moved to (1, 2, 3); frame 2 turns upper by 90 degrees about
# its local x axis (the world y axis, since its axis frame is Rz(90)).
TINY_AMC = """#!OML:ASF tiny.asf
:FULLY-SPECIFIED
:DEGREES
1
root 1 2 3 0 0 0
upper 0
lower 0 0 0
2
root 1 2 3 0 0 0
upper 90
lower 0 0 0
"""

TINY_NAMES = ("root", "upper", "lower", "lower_end", "side", "side_end")
TINY_PARENTS = (-1, 0, 1, 2, 0, 4)


def write_pair(tmp_path: Path, asf: str = TINY_ASF, amc: str = TINY_AMC) -> tuple[Path, Path]:
    asf_path = tmp_path / "tiny.asf"
    amc_path = tmp_path / "tiny.amc"
    asf_path.write_text(asf)
    amc_path.write_text(amc)
    return asf_path, amc_path


def read_tiny(tmp_path: Path, asf: str = TINY_ASF, amc: str = TINY_AMC, **kwargs):
    asf_path, amc_path = write_pair(tmp_path, asf, amc)
    return read_asf_amc(asf_path, amc_path, **kwargs)


def relative_angles(quaternions: np.ndarray) -> np.ndarray:
    """``(F, 4)`` global orientations → ``(F,)`` angle of ``q0^-1 q(t)``, radians."""
    rotations = Rotation.from_quat(quaternions.astype(np.float64))
    return (rotations[0].inv() * rotations).magnitude()


# ---------------------------------------------------------------------------------------
# Real data: the CMU takes against their BVH conversions


@pytest.fixture(scope="module", params=CMU_TAKES, ids=[t for t, _ in CMU_TAKES])
def cmu_pair(request):
    take, skeleton = request.param
    asf, amc, bvh = cmu_file(skeleton), cmu_file(f"{take}.amc"), cmu_file(f"{take}.bvh")
    return read_asf_amc(asf, amc), read_bvh(bvh)


def test_cmu_points_match_bvh_joints(cmu_pair):
    motion, bvh = cmu_pair
    assert motion.names == bvh.names
    assert motion.parents == bvh.parents
    assert np.array_equal(motion.is_end_site, bvh.is_end_site)
    assert motion.n_frames == bvh.n_frames


def test_cmu_positions_match_bvh(cmu_pair):
    motion, bvh = cmu_pair
    difference = np.abs(motion.positions.astype(np.float64) - bvh.positions)
    assert difference.max() < 1e-6  # metres


def test_cmu_rotation_angles_match_bvh(cmu_pair):
    motion, bvh = cmu_pair
    assert motion.orientations is not None and bvh.orientations is not None
    assert motion.has_orientation.all()
    for j, name in enumerate(motion.names):
        ours = relative_angles(motion.orientations[:, j])
        theirs = relative_angles(bvh.orientations[:, j])
        assert np.abs(ours - theirs).max() < 1e-4, name


def test_cmu_length_unit_and_first_frame():
    motion = read_asf_amc(cmu_file("86.asf"), cmu_file("86_01.amc"))
    # AMC frame "1": root 17.3866 18.0959 0.17894 ... in units of 1/0.45 inch.
    expected = np.array([17.3866, 18.0959, 0.17894]) / 0.45 * INCH
    assert np.allclose(motion.positions[0, 0], expected, atol=1e-6)
    assert motion.positions[0, 0, 0] == pytest.approx(0.981377, abs=1e-6)  # BVH 98.1377 cm
    report = motion.report
    assert report is not None
    assert report.scale_to_metres == pytest.approx(INCH / 0.45)
    assert report.extra["first_frame_number"] == 1
    assert any("0.45" in a and "inches" in a for a in report.assumptions)


def test_cmu_report():
    motion = read_asf_amc(cmu_file("86.asf"), cmu_file("86_01.amc"))
    report = motion.report
    assert report is not None
    assert report.format == "asf_amc"
    assert report.file == "86_01.amc"
    assert report.fps == 120.0
    assert motion.fps == 120.0
    assert report.n_frames == motion.n_frames == 4579
    assert report.n_points == motion.n_points == 38
    assert (report.up_axis, report.up_axis_source) == ("Y", "format")
    assert report.rotation_orders["lfemur"] == "dof XYZ, axis XYZ"
    assert report.rotation_orders["root"] == "dof XYZ, axis XYZ"
    assert report.rotation_orders["lhipjoint"] == "dof -, axis XYZ"
    assert not report.mixed_rotation_orders
    assert report.channel_layout["root"] == ["tx", "ty", "tz", "rx", "ry", "rz"]
    assert report.channel_layout["lfoot"] == ["rx", "rz"]
    assert "lhipjoint" not in report.channel_layout
    assert report.extra["skeleton_name"] == "VICON"
    assert report.extra["n_bones"] == 30
    assert report.extra["units"] == {"mass": "1.0", "length": "0.45", "angle": "deg"}
    assert report.warnings == []
    assert motion.positions.dtype == np.float32
    assert motion.orientations is not None and motion.orientations.dtype == np.float32
    assert np.isfinite(motion.positions).all()
    assert np.isfinite(motion.orientations).all()


def test_cmu_read_motion_dispatch():
    motion = read_motion(cmu_file("13_29.amc"), asf=cmu_file("13.asf"))
    assert motion.report is not None and motion.report.format == "asf_amc"
    assert motion.n_frames == 4592


# ---------------------------------------------------------------------------------------
# A tiny skeleton with hand-computed poses


def test_tiny_rest_pose_and_layout(tmp_path):
    motion = read_tiny(tmp_path)
    assert motion.names == TINY_NAMES
    assert motion.parents == TINY_PARENTS
    assert motion.is_end_site.tolist() == [False, False, False, True, False, True]
    rest = np.array([[1, 2, 3], [1, 2, 3], [3, 2, 3], [3, 3, 3], [1, 2, 3], [1, 2, 4]])
    assert np.allclose(motion.positions[0], rest * INCH, atol=1e-7)
    assert np.allclose(motion.orientations[0], [0, 0, 0, 1], atol=1e-7)


def test_tiny_axis_frame_conjugates_the_dof_rotation(tmp_path):
    motion = read_tiny(tmp_path)
    # G_upper = Rz(90) Rx(90) Rz(-90): 90 degrees about world y, so (2, 0, 0) -> (0, 0, -2).
    assert np.allclose(motion.point("lower")[1], np.array([1, 2, 1]) * INCH, atol=1e-7)
    assert np.allclose(motion.point("lower_end")[1], np.array([1, 3, 1]) * INCH, atol=1e-7)
    about_y = Rotation.from_euler("y", 90, degrees=True).as_quat()
    for name in ("upper", "lower", "lower_end"):
        q = motion.orientations[1, motion.index(name)]
        assert abs(abs(float(np.dot(q, about_y))) - 1) < 1e-6, name


@pytest.mark.parametrize(
    ("dof", "values", "expected_bone_vector"),
    [
        # Fixed axes, first listed first: Ry(90) Rx(90) (0, 1, 0) = (1, 0, 0).
        ("rx ry rz", "90 90 0", (1, 0, 0)),
        # Rx(90) Ry(90) (0, 1, 0) = (0, 0, 1): the dof order is the rotation order.
        ("ry rx rz", "90 90 0", (0, 0, 1)),
        ("rz", "90", (-1, 0, 0)),
    ],
)
def test_tiny_dof_order_is_the_rotation_order(tmp_path, dof, values, expected_bone_vector):
    asf = TINY_ASF.replace("dof rx ry rz", f"dof {dof}")
    amc = TINY_AMC.replace("lower 0 0 0", "lower " + values)
    motion = read_tiny(tmp_path, asf, amc)
    bone_vector = motion.point("lower_end")[0] - motion.point("lower")[0]
    assert np.allclose(bone_vector, np.array(expected_bone_vector) * INCH, atol=1e-7)
    assert motion.report is not None
    assert motion.report.channel_layout["lower"] == dof.split()


def test_tiny_radians(tmp_path):
    asf = TINY_ASF.replace("angle deg", "angle rad").replace("axis 0 0 90", "axis 0 0 1.5707963")
    amc = TINY_AMC.replace(":DEGREES", ":RADIANS").replace("upper 90", "upper 1.5707963268")
    in_degrees = read_tiny(tmp_path)
    in_radians = read_tiny(tmp_path, asf, amc)
    assert np.allclose(in_radians.positions, in_degrees.positions, atol=1e-7)
    assert in_radians.report is not None
    assert in_radians.report.extra["amc_angle_unit"] == "rad"


def test_tiny_amc_without_angle_header_uses_the_asf_unit(tmp_path):
    motion = read_tiny(tmp_path, amc=TINY_AMC.replace(":DEGREES\n", ""))
    assert np.allclose(motion.point("lower")[1], np.array([1, 2, 1]) * INCH, atol=1e-7)
    assert motion.report is not None
    assert any("neither :DEGREES nor :RADIANS" in a for a in motion.report.assumptions)


def test_tiny_length_multiplier_and_units_override(tmp_path):
    cmu_like = read_tiny(tmp_path, TINY_ASF.replace("length 1.0", "length 0.45"))
    assert np.allclose(cmu_like.positions[0, 0], np.array([1, 2, 3]) / 0.45 * INCH, atol=1e-7)
    assert cmu_like.report is not None and cmu_like.report.source_units == "in/0.45"
    in_cm = read_tiny(tmp_path, TINY_ASF.replace("length 1.0", "length 0.45"), units="cm")
    assert np.allclose(in_cm.positions[0, 0], [0.01, 0.02, 0.03], atol=1e-7)
    assert in_cm.report is not None
    assert in_cm.report.scale_to_metres == 0.01
    assert any("units='cm'" in a for a in in_cm.report.assumptions)


def test_tiny_frames_may_start_at_zero_and_fps_from_header(tmp_path):
    amc = TINY_AMC.replace("\n1\n", "\n0\n").replace("\n2\n", "\n1\n")
    amc = amc.replace(":DEGREES", ":DEGREES\n:SAMPLES-PER-SECOND 60")
    motion = read_tiny(tmp_path, amc=amc)
    assert motion.n_frames == 2
    assert motion.fps == 60.0
    assert motion.report is not None and motion.report.extra["first_frame_number"] == 0
    assert read_tiny(tmp_path, amc=amc, fps=30).fps == 30.0


def test_tiny_crlf_tabs_comments_and_bone_order_within_a_frame(tmp_path):
    amc = TINY_AMC.replace("upper 0\nlower 0 0 0", "lower\t0 0 0 # rest\n# a comment\nupper 0")
    motion = read_tiny(tmp_path, TINY_ASF.replace("\n", "\r\n"), amc.replace("\n", "\r\n"))
    assert np.allclose(motion.positions, read_tiny(tmp_path).positions)


def test_tiny_byte_order_marks_are_read_past(tmp_path):
    # before, '\ufeff#' and '\ufeff:FULLY-SPECIFIED' were refused as the first token
    bom = "\ufeff"
    motion = read_tiny(tmp_path, bom + TINY_ASF, bom + TINY_AMC)
    assert np.allclose(motion.positions, read_tiny(tmp_path).positions)


def test_tiny_root_presets_offset_the_motion(tmp_path):
    asf = TINY_ASF.replace("position 0 0 0", "position 10 0 0")
    motion = read_tiny(tmp_path, asf)
    reference = read_tiny(tmp_path)
    assert np.allclose(motion.positions - reference.positions, [10 * INCH, 0, 0], atol=1e-7)
    assert motion.report is not None and motion.report.warnings


def test_tiny_translation_and_length_dofs(tmp_path):
    asf = TINY_ASF.replace("    axis 0 0 0 XYZ\n  end", "    axis 0 0 0 XYZ\n    dof l tx\n  end")
    amc = TINY_AMC.replace("lower 0 0 0\n", "lower 0 0 0\nside 0.5 0.25\n")
    motion = read_tiny(tmp_path, asf, amc)
    # side starts at the root shifted by tx, and is 1 + l long.
    assert np.allclose(motion.point("side")[0], np.array([1.25, 2, 3]) * INCH, atol=1e-7)
    assert np.allclose(motion.point("side_end")[0], np.array([1.25, 2, 4.5]) * INCH, atol=1e-7)


def test_tiny_bone_without_dof_lines_in_amc(tmp_path):
    amc = TINY_AMC.replace("lower 0 0 0\n", "lower 0 0 0\nside\n")
    motion = read_tiny(tmp_path, amc=amc)
    assert motion.n_frames == 2


# ---------------------------------------------------------------------------------------
# Bad input: always a MotionFormatError naming the file, the line and what was expected


def amc_error(tmp_path: Path, amc: str, asf: str = TINY_ASF) -> MotionFormatError:
    asf_path, amc_path = write_pair(tmp_path, asf, amc)
    with pytest.raises(MotionFormatError) as info:
        read_asf_amc(asf_path, amc_path)
    return info.value


def test_empty_amc(tmp_path):
    err = amc_error(tmp_path, "")
    assert err.file == "tiny.amc"
    assert "empty file" in err.message


def test_empty_asf(tmp_path):
    err = amc_error(tmp_path, TINY_AMC, asf="\n  \n# only a comment\n")
    assert err.file == "tiny.asf"
    assert "empty file" in err.message


def test_garbage_asf(tmp_path):
    err = amc_error(tmp_path, TINY_AMC, asf="hello world\nthis is not a skeleton\n")
    assert (err.file, err.where) == ("tiny.asf", "line 1")
    assert "expected an ASF keyword" in err.message


def test_binary_files(tmp_path):
    err = amc_error(tmp_path, TINY_AMC, asf="\x00\x01\x02 binary")
    assert err.file == "tiny.asf" and "not a text file" in err.message
    err = amc_error(tmp_path, "1\n\x00\x00")
    assert err.file == "tiny.amc" and "not a text file" in err.message


def test_garbage_amc(tmp_path):
    err = amc_error(tmp_path, "this is not a motion file\n1\nroot 1 2 3 0 0 0\n")
    assert (err.file, err.where) == ("tiny.amc", "line 1")
    assert "expected ':FULLY-SPECIFIED', ':DEGREES' or a frame number" in err.message


def test_missing_bonedata(tmp_path):
    asf = TINY_ASF.split(":bonedata")[0]
    err = amc_error(tmp_path, TINY_AMC, asf=asf)
    assert err.file == "tiny.asf"
    assert "no :bonedata" in err.message


def test_missing_hierarchy(tmp_path):
    err = amc_error(tmp_path, TINY_AMC, asf=TINY_ASF.split(":hierarchy")[0])
    assert "no :hierarchy" in err.message


def test_unknown_bone_in_amc(tmp_path):
    amc = TINY_AMC.replace("upper 90", "elbow 90")
    err = amc_error(tmp_path, amc)
    assert (err.file, err.where) == ("tiny.amc", "line 10")
    assert "unknown bone 'elbow'" in err.message and "tiny.asf" in err.message


def test_wrong_number_of_values(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("lower 0 0 0\n2", "lower 0 0\n2"))
    assert err.where == "line 7"
    assert "'lower' has 2 values" in err.message and "3 dof" in err.message


def test_too_many_values(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("upper 90", "upper 90 1"))
    assert err.where == "line 10"
    assert "'upper' has 2 values" in err.message


def test_non_numeric_value(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("upper 90", "upper ninety"))
    assert err.where == "line 10"
    assert "expected a number, got 'ninety'" in err.message


@pytest.mark.parametrize("token", ["nan", "NaN", "inf", "-inf", "1e999"])
def test_non_finite_value(tmp_path, token):
    err = amc_error(tmp_path, TINY_AMC.replace("upper 90", f"upper {token}"))
    assert err.where == "line 10"
    assert "expected a finite number" in err.message


def test_zero_frames(tmp_path):
    err = amc_error(tmp_path, ":FULLY-SPECIFIED\n:DEGREES\n")
    assert err.file == "tiny.amc"
    assert "no frames" in err.message


def test_truncated_last_frame(tmp_path):
    err = amc_error(tmp_path, TINY_AMC[: -len("lower 0 0 0\n")])
    assert err.where == "line 8"
    assert "frame 2 has no line for bone 'lower'" in err.message
    assert "ends inside this frame" in err.message


def test_truncated_mid_line(tmp_path):
    err = amc_error(tmp_path, TINY_AMC[: -len(" 0\n")])
    assert err.where == "line 11"
    assert "has 2 values" in err.message


def test_bone_twice_in_a_frame(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("upper 90", "upper 90\nupper 45"))
    assert err.where == "line 11"
    assert "appears twice in frame 2" in err.message


def test_frame_numbers_must_increase(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("\n2\n", "\n1\n"))
    assert err.where == "line 8"
    assert "expected increasing numbers" in err.message


def test_values_before_first_frame(tmp_path):
    err = amc_error(tmp_path, ":DEGREES\nroot 1 2 3 0 0 0\n1\n")
    assert err.where == "line 2"
    assert "before the first frame number" in err.message


def test_missing_files(tmp_path):
    with pytest.raises(MotionFormatError, match="cannot read ASF file"):
        read_asf_amc(tmp_path / "none.asf", tmp_path / "none.amc")
    asf_path, _ = write_pair(tmp_path)
    with pytest.raises(MotionFormatError, match="none.amc: cannot read AMC file"):
        read_asf_amc(asf_path, tmp_path / "none.amc")


def test_display_name_in_messages(tmp_path):
    asf_path, amc_path = write_pair(tmp_path, amc="")
    with pytest.raises(MotionFormatError) as info:
        read_asf_amc(asf_path, amc_path, name="upload.amc")
    assert info.value.file == "upload.amc"


@pytest.mark.parametrize(
    ("old", "new", "where", "message"),
    [
        ("dof rx ry rz", "dof rx ry rw", "line 31", "unknown dof 'rw'"),
        ("dof rx ry rz", "dof rx rx", "line 31", "twice"),
        ("direction 0 1 0", "direction 0 1", "line 28", "direction needs 3 numbers"),
        ("length 2", "length two", "line 20", "length: expected a number, got 'two'"),
        ("axis 0 0 90 XYZ", "axis 0 0 90 XYW", "line 21", "expected an axis order"),
        ("upper lower", "upper elbow", "line 46", "'elbow', which is not a bone"),
        ("root upper side", "root upper", "line 43", "'side' is not connected to root"),
        ("upper lower", "upper lower\n    lower upper", "line 47", "two parents"),
        ("name lower", "name upper", "line 25", "'upper' used twice"),
        ("length 1.0", "length -1", ":units", "positive multiplier"),
        ("angle deg", "angle grad", ":units", "deg or rad"),
        ("order TX TY TZ RX RY RZ", "order TX TY TZ RX RY RQ", "line 11", "unknown channel"),
        ("  end\n  begin\n    id 3", "  begin\n    id 3", "line 35", "has no 'end'"),
    ],
)
def test_bad_asf(tmp_path, old, new, where, message):
    asf = TINY_ASF.replace(old, new, 1)
    assert asf != TINY_ASF
    err = amc_error(tmp_path, TINY_AMC, asf=asf)
    assert err.file == "tiny.asf"
    assert err.where == where
    assert message in err.message


def test_fully_specified_needs_every_bone(tmp_path):
    amc = TINY_AMC.replace("upper 0\n", "").replace("upper 90\n", "")
    err = amc_error(tmp_path, amc)
    assert err.where == "line 4"
    assert "no line for bone 'upper'" in err.message
    # Without :FULLY-SPECIFIED a bone absent from every frame is held at 0, with a warning.
    motion = read_tiny(tmp_path, amc=amc.replace(":FULLY-SPECIFIED\n", ""))
    assert motion.report is not None
    assert any("'upper' has no values" in w for w in motion.report.warnings)


def test_every_truncation_is_a_motion_format_error_or_a_motion(tmp_path):
    """Cut both files at every character: never an exception other than MotionFormatError."""
    asf_path, amc_path = write_pair(tmp_path)
    for cut in range(len(TINY_ASF)):
        asf_path.write_text(TINY_ASF[:cut])
        try:
            read_asf_amc(asf_path, amc_path)
        except MotionFormatError:
            pass
    asf_path.write_text(TINY_ASF)
    for cut in range(len(TINY_AMC)):
        amc_path.write_text(TINY_AMC[:cut])
        try:
            motion = read_asf_amc(asf_path, amc_path)
        except MotionFormatError:
            continue
        assert np.isfinite(motion.positions).all()


def test_random_corruption_is_a_motion_format_error_or_a_motion(tmp_path):
    rng = np.random.default_rng(7)
    asf_path, amc_path = write_pair(tmp_path)
    alphabet = list("0123456789 .-+eE:#()\n\tabcxyzXYZ") + ["nan", "root", "begin", "end"]
    for _ in range(300):
        for path, text in ((asf_path, TINY_ASF), (amc_path, TINY_AMC)):
            chars = list(text)
            for _ in range(int(rng.integers(1, 4))):
                chars[int(rng.integers(len(chars)))] = str(rng.choice(alphabet))
            path.write_text("".join(chars))
        try:
            motion = read_asf_amc(asf_path, amc_path)
        except MotionFormatError:
            continue
        # Every frame in the file is finite; frames its numbers skip are wholly missing.
        finite = np.isfinite(motion.positions).all(axis=(1, 2))
        assert finite.sum() == motion.report.extra["n_file_frames"]
        assert np.isnan(motion.positions[~finite]).all()
        assert math.isfinite(motion.fps)


# --- frame numbers with gaps, and the frame rate ---------------------------------------

GAPPY_AMC = TINY_AMC.replace("\n2\n", "\n4\n")  # frames 1 and 4: 2 and 3 were dropped


def test_frames_with_gaps_are_placed_at_their_numbers_and_the_gaps_are_missing(tmp_path):
    full = read_tiny(tmp_path)
    motion = read_tiny(tmp_path, amc=GAPPY_AMC)
    assert motion.n_frames == 4
    present = np.isfinite(motion.positions).all(axis=(1, 2))
    assert present.tolist() == [True, False, False, True]
    # the missing frames are missing as a whole, positions and orientations (C3D, CSV alike)
    assert np.isnan(motion.positions[1:3]).all()
    assert motion.orientations is not None and np.isnan(motion.orientations[1:3]).all()
    np.testing.assert_allclose(motion.positions[[0, 3]], full.positions, atol=1e-7)
    report = motion.report
    assert report is not None and report.n_frames == 4
    assert report.extra["inserted_frames"] == 2 and report.extra["n_file_frames"] == 2
    assert report.extra["last_frame_number"] == 4
    assert report.missing_share == dict.fromkeys(TINY_NAMES, 0.5)
    assert any("2 frame(s) absent" in w for w in report.warnings)


def test_a_repeated_frame_number_is_refused(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("\n2\n", "\n1\n"))
    assert err.where == "line 8"
    assert "frame number 1 is given twice (also at line 4)" in err.message


def test_a_decreasing_frame_number_is_refused(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("\n1\n", "\n5\n"))
    assert err.where == "line 8"
    assert "frame number 2 after 5; expected increasing numbers" in err.message


def test_a_huge_gap_in_frame_numbers_is_refused(tmp_path):
    err = amc_error(tmp_path, TINY_AMC.replace("\n2\n", "\n999999999\n"))
    assert err.where == "line 8"
    assert "jump from 1 to 999999999" in err.message


def test_the_default_frame_rate_is_said_and_can_be_overridden(tmp_path):
    asf_path, amc_path = write_pair(tmp_path)
    default = read_motion(amc_path, asf=asf_path)
    assert default.fps == 120.0 and default.report is not None
    assert default.report.extra["fps_source"] == "default"
    said = [a for a in default.report.assumptions if "stores no frame rate" in a]
    assert said and "120 fps assumed" in said[0] and "--fps" in said[0]
    given = read_motion(amc_path, asf=asf_path, fps=60)
    assert given.fps == 60.0 and given.report is not None and given.report.fps == 60.0
    assert given.report.extra["fps_source"] == "given"
    assert not any("120 fps assumed" in a for a in given.report.assumptions)
    with pytest.raises(MotionFormatError, match="fps must be a positive number") as err:
        read_motion(amc_path, asf=asf_path, fps=0)
    assert err.value.where == "fps"


def test_a_root_translation_beyond_float32_is_refused_naming_the_frame(tmp_path):
    """Found by fuzzing: 1e308 is finite as read but inf once cast to float32."""
    amc = TINY_AMC.replace("2\nroot 1 2 3", "2\nroot 1e308 2 3")
    err = amc_error(tmp_path, amc)
    assert (err.file, err.where) == ("tiny.amc", "frame 2")
    assert "position of 'root' is beyond the float32 range" in err.message


def test_a_bone_length_beyond_float32_is_refused_naming_the_point(tmp_path):
    """Found by fuzzing: the length overflowed in the kinematics (a RuntimeWarning) and
    the Motion held inf."""
    asf = TINY_ASF.replace("direction 1 0 0\n    length 2", "direction 1 0 0\n    length 1e308")
    assert asf != TINY_ASF
    err = amc_error(tmp_path, TINY_AMC, asf=asf)
    assert (err.file, err.where) == ("tiny.amc", "frame 1")
    assert "position of 'lower' is beyond the float32 range" in err.message


def test_a_name_glued_to_a_parenthesis_is_read(tmp_path):
    """Found by fuzzing: ``:name(tiny`` raised IndexError."""
    motion = read_tiny(tmp_path, asf=TINY_ASF.replace(":name tiny", ":name(tiny"))
    assert motion.report is not None and motion.report.extra["skeleton_name"] == "tiny"
    bare = read_tiny(tmp_path, asf=TINY_ASF.replace(":name tiny", ":name"))
    assert bare.report is not None and bare.report.extra["skeleton_name"] == ""
    spaced = read_tiny(tmp_path, asf=TINY_ASF.replace(":name tiny", ":name  two words # c"))
    assert spaced.report is not None and spaced.report.extra["skeleton_name"] == "two words"


@pytest.mark.parametrize(
    "old",
    [
        "order TX TY TZ RX RY RZ",  # an unknown root channel
        "dof rx ry rz",  # an unknown dof
        "axis 0 0 0 XYZ\n    dof",  # an unknown axis order (of the bone 'lower')
        "root upper side",  # a bone name in :hierarchy that is no bone
    ],
)
def test_a_long_token_is_quoted_to_40_characters(tmp_path, old):
    """Found by fuzzing: 'order TX TYTYTY...' echoed a 1,364-character token whole."""
    long = "TY" * 600
    new = {
        "order TX TY TZ RX RY RZ": f"order TX {long} TZ RX RY RZ",
        "dof rx ry rz": f"dof rx {long} rz",
        "axis 0 0 0 XYZ\n    dof": f"axis 0 0 0 {long}\n    dof",
        "root upper side": f"root upper {long}",
    }[old]
    asf = TINY_ASF.replace(old, new, 1)
    assert asf != TINY_ASF
    err = amc_error(tmp_path, TINY_AMC, asf=asf)
    assert err.file == "tiny.asf"
    message = err.message.lower()  # channels and dofs are shown lower-case
    assert repr(long[:40].lower()) in message and long[:41].lower() not in message
    assert len(str(err)) < 200
