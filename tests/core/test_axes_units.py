"""Up axes and units across the readers: a Z-up file reads as its Y-up original, units
are guessed from the largest extent whichever way the figure lies, and an override a
reader cannot apply is refused."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.body import PARTS, auto_part_map
from buyofu.errors import MotionFormatError
from buyofu.features import heading_change, prepare_part
from buyofu.kinematics import Z_UP_TO_Y_UP
from buyofu.readers import read_motion
from buyofu.readers.acclaim import read_asf_amc
from buyofu.readers.bvh import parse_bvh
from buyofu.segment import segment
from buyofu.synthetic import SKELETON, bvh_text, generate

from .test_asf_amc import TINY_AMC, TINY_ASF, write_pair

# Y up → Z up: the inverse of the readers' (x, y, z) → (x, z, -y).
Y_UP_TO_Z_UP = Z_UP_TO_Y_UP.T


def z_up_bvh(text: bytes, scale: float = 1.0) -> bytes:
    """The same take written Z up (and its lengths times ``scale``): every OFFSET and the
    root's position turned by ``Y_UP_TO_Z_UP``, every joint's rotation conjugated by it,
    so each global position is ``W p`` and each global rotation ``W G W^T``."""
    head, motion = text.decode("ascii").split("Frame Time:", 1)
    frame_time_line, body = motion.split("\n", 1)

    def turn(m: re.Match[str]) -> str:
        v = Y_UP_TO_Z_UP @ (np.array([float(x) for x in m.groups()]) * scale)
        return "OFFSET " + " ".join(f"{x:.6f}" for x in v)

    head = re.sub(r"OFFSET (\S+) (\S+) (\S+)", turn, head)
    values = np.loadtxt(body.splitlines(), ndmin=2)
    n_joints = len(SKELETON)
    out = values.copy()
    out[:, :3] = values[:, :3] * scale @ Y_UP_TO_Z_UP.T
    world = Rotation.from_matrix(Y_UP_TO_Z_UP)
    for j in range(n_joints):
        cols = slice(3 + 3 * j, 6 + 3 * j)  # Zrotation Yrotation Xrotation: intrinsic ZYX
        local = Rotation.from_euler("ZYX", values[:, cols], degrees=True)
        out[:, cols] = (world * local * world.inv()).as_euler("ZYX", degrees=True)
    lines = [head + "Frame Time:" + frame_time_line]
    lines += [" ".join(f"{x:.6f}" for x in row) for row in out]
    return ("\n".join(lines) + "\n").encode("ascii")


@pytest.fixture(scope="module")
def take_bvh() -> bytes:
    return bvh_text(generate(seconds=6, fps=30, seed=3))


def test_a_z_up_bvh_in_mm_reads_as_its_y_up_original(take_bvh: bytes) -> None:
    original = parse_bvh(take_bvh, "y_up.bvh")
    z_up = z_up_bvh(take_bvh, scale=10.0)  # millimetres, Z up
    turned = parse_bvh(z_up, "z_up.bvh", up_axis="Z")
    assert original.report is not None and turned.report is not None
    assert original.report.source_units == "cm"
    assert turned.report.source_units == "mm"  # its Y extent (the depth) says cm
    assert (turned.report.up_axis, turned.report.up_axis_source) == ("Z", "override")
    np.testing.assert_allclose(turned.positions, original.positions, atol=2e-4)
    q0 = Rotation.from_quat(original.orientations.reshape(-1, 4).astype(np.float64))  # type: ignore[union-attr]
    q1 = Rotation.from_quat(turned.orientations.reshape(-1, 4).astype(np.float64))  # type: ignore[union-attr]
    # The body's axes are turned with the world (W G W^T): each orientation is the
    # original's (before, W G: the original's times W^T, and the legs' heading, a twist
    # about Y, took in the tilt W)
    assert np.max((q0.inv() * q1).magnitude()) < 1e-3

    # Every part's feeds (legs: turned by the waist's heading about the vertical) agree.
    for part in PARTS:
        a = prepare_part(original, auto_part_map(original), part)
        b = prepare_part(turned, auto_part_map(turned), part)
        for fa, fb in zip(a, b, strict=True):
            np.testing.assert_allclose(fb.speed, fa.speed, atol=5e-3)  # m/s
            np.testing.assert_allclose(fb.positions, fa.positions, atol=2e-4)
            if fa.rotation is not None:
                np.testing.assert_allclose(fb.rotation, fa.rotation, atol=1e-3)


def test_a_z_up_bvh_with_a_leaning_waist_keeps_the_heading_and_the_legs_boundaries(
    take_bvh: bytes,
) -> None:
    """The waist leans 20 degrees to the side, 25 forward, and turns: its heading (the twist about the
    vertical the legs are taken in) must be the Y-up original's. Before, the orientations
    were W G (the world turned, not the body's axes) and the heading took in the tilt."""
    head, motion = take_bvh.decode("ascii").split("Frame Time:", 1)
    frame_time_line, body = motion.split("\n", 1)
    values = np.loadtxt(body.splitlines(), ndmin=2)
    n = len(values)
    values[:, 4] += np.linspace(0.0, 120.0, n)  # Yrotation: a turn of 120 degrees
    values[:, 3] += 20.0  # Zrotation: leaning to the side (the first of Z Y X)
    values[:, 5] += 25.0  # Xrotation: and forward
    text = head + "Frame Time:" + frame_time_line + "\n"
    text += "\n".join(" ".join(f"{x:.6f}" for x in row) for row in values) + "\n"
    original = parse_bvh(text.encode("ascii"), "y_up.bvh")
    turned = parse_bvh(z_up_bvh(text.encode("ascii")), "z_up.bvh", up_axis="Z")
    waist = original.index("root")
    h0 = heading_change(original.orientations[:, waist].astype(np.float64))
    h1 = heading_change(turned.orientations[:, waist].astype(np.float64))
    angle = (Rotation.from_quat(h0).inv() * Rotation.from_quat(h1)).magnitude()
    assert np.degrees(angle.max()) < 0.05, np.degrees(angle.max())
    a = segment(original, method="yukawa2004", parts=["LG"])
    b = segment(turned, method="yukawa2004", parts=["LG"])
    assert b.parts["LG"].boundaries == a.parts["LG"].boundaries


def test_a_z_up_bvh_without_the_override_keeps_its_speeds_and_says_so(take_bvh: bytes) -> None:
    original = parse_bvh(take_bvh, "y_up.bvh")
    turned = parse_bvh(z_up_bvh(take_bvh, scale=10.0), "z_up.bvh")
    assert turned.report is not None
    assert turned.report.source_units == "mm"
    assert any("up_axis Z" in w for w in turned.report.warnings)
    hand = original.index("rhand")
    speed_y = np.linalg.norm(np.diff(original.positions[:, hand], axis=0), axis=1)
    speed_z = np.linalg.norm(np.diff(turned.positions[:, hand], axis=0), axis=1)
    np.testing.assert_allclose(speed_z, speed_y, atol=2e-4)


@pytest.mark.parametrize(("unit", "scale"), [("m", 0.01), ("cm", 1.0), ("mm", 10.0)])
def test_units_are_guessed_from_a_lying_figure(unit: str, scale: float) -> None:
    """A figure lying along Z (its Y extent a few centimetres) is still a person."""
    lying = (
        "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
        "  JOINT chest\n  {\n    OFFSET 0 0 {a}\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
        "    End Site\n    {\n      OFFSET 0 {d} {b}\n    }\n  }\n"
        "  JOINT leg\n  {\n    OFFSET 0 0 {c}\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
        "    End Site\n    {\n      OFFSET 0 0 {c}\n    }\n  }\n}\n"
        "MOTION\nFrames: 2\nFrame Time: 0.01\n" + "0 0 0 0 0 0 0 0 0\n" * 2
    )
    text = (
        lying.replace("{a}", f"{50 * scale:g}")
        .replace("{b}", f"{30 * scale:g}")
        .replace("{c}", f"{-45 * scale:g}")
        .replace("{d}", f"{3 * scale:g}")
    )
    m = parse_bvh(text.encode(), "lying.bvh")
    assert m.report is not None and m.report.source_units == unit
    assert m.report.extra["rest_extent"][2] == pytest.approx(170 * scale)


def z_up_acclaim(asf: str, amc: str) -> tuple[str, str]:
    """The same ASF/AMC written Z up: bone directions ``W d``, axis frames ``W C``, root
    translations ``W t`` and root rotations ``W M W^T`` (fixed axes XYZ), so every bone's
    global rotation is ``W G W^T`` and every point ``W p``."""
    world = Rotation.from_matrix(Y_UP_TO_Z_UP)

    def direction(m: re.Match[str]) -> str:
        v = Y_UP_TO_Z_UP @ np.array([float(x) for x in m.groups()])
        return "direction " + " ".join(f"{x:.9f}" for x in v)

    def axis(m: re.Match[str]) -> str:
        frame = world * Rotation.from_euler("xyz", [float(x) for x in m.groups()], degrees=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gimbal lock: other angles, the same frame
            angles = frame.as_euler("xyz", degrees=True)
        assert np.allclose(
            Rotation.from_euler("xyz", angles, degrees=True).as_matrix(), frame.as_matrix()
        )
        return "axis " + " ".join(f"{x:.9f}" for x in angles) + " XYZ"

    def root(m: re.Match[str]) -> str:
        v = np.array([float(x) for x in m.group(1).split()])
        t = Y_UP_TO_Z_UP @ v[:3]
        rot = world * Rotation.from_euler("xyz", v[3:], degrees=True) * world.inv()
        values = [*t, *rot.as_euler("xyz", degrees=True)]
        return "root " + " ".join(f"{x:.9f}" for x in values)

    asf = re.sub(r"direction (\S+) (\S+) (\S+)", direction, asf)
    asf = re.sub(r"axis (\S+) (\S+) (\S+) XYZ", axis, asf)
    amc = re.sub(r"^root (.*)$", root, amc, flags=re.MULTILINE)
    return asf, amc


def test_a_z_up_asf_amc_reads_as_its_y_up_original(tmp_path: Path) -> None:
    for sub in ("y", "z"):
        (tmp_path / sub).mkdir()
    original = read_asf_amc(*write_pair(tmp_path / "y", TINY_ASF, TINY_AMC))
    z_asf, z_amc = z_up_acclaim(TINY_ASF, TINY_AMC)
    turned = read_asf_amc(*write_pair(tmp_path / "z", z_asf, z_amc), up_axis="Z")
    assert original.report is not None and original.report.up_axis_source == "format"
    assert turned.report is not None
    assert (turned.report.up_axis, turned.report.up_axis_source) == ("Z", "override")
    np.testing.assert_allclose(turned.positions, original.positions, atol=1e-5)
    q0 = Rotation.from_quat(original.orientations.reshape(-1, 4).astype(np.float64))  # type: ignore[union-attr]
    q1 = Rotation.from_quat(turned.orientations.reshape(-1, 4).astype(np.float64))  # type: ignore[union-attr]
    assert np.max((q0.inv() * q1).magnitude()) < 1e-5  # W G W^T: the original's
    # Read as Y up, the Z-up files stand on their side.
    lying = read_asf_amc(*write_pair(tmp_path / "z", z_asf, z_amc))
    np.testing.assert_allclose(lying.positions @ Z_UP_TO_Y_UP.T, original.positions, atol=1e-5)


def test_read_motion_honours_up_axis_for_bvh(tmp_path: Path, take_bvh: bytes) -> None:
    path = tmp_path / "z.bvh"
    path.write_bytes(z_up_bvh(take_bvh))
    m = read_motion(path, up_axis="z")
    original = parse_bvh(take_bvh, "y.bvh")
    np.testing.assert_allclose(m.positions, original.positions, atol=2e-4)


def test_overrides_a_reader_cannot_apply_are_refused(tmp_path: Path, take_bvh: bytes) -> None:
    path = tmp_path / "take.bvh"
    path.write_bytes(take_bvh)
    with pytest.raises(MotionFormatError, match="up axis must be Y or Z") as err:
        read_motion(path, up_axis="X")
    assert err.value.where == "up_axis"
    with pytest.raises(MotionFormatError, match="marker map applies to C3D") as err:
        read_motion(path, markers={"points": {"root": ["a"]}})
    assert err.value.where == "markers"
    with pytest.raises(MotionFormatError, match="ASF skeleton applies to AMC") as err:
        read_motion(path, asf=tmp_path / "x.asf")
    assert err.value.where == "asf"


def test_fps_overrides_every_format(tmp_path: Path, take_bvh: bytes) -> None:
    path = tmp_path / "take.bvh"
    path.write_bytes(take_bvh)
    m = read_motion(path, fps=24)
    assert m.fps == 24.0 and m.report is not None and m.report.fps == 24.0
    assert m.report.extra["file_fps"] == 30.0
    assert any("fps 24 given" in a for a in m.report.assumptions)
    from buyofu.readers.sensor_csv import example_sensor_csv

    csv = tmp_path / "sensors.csv"
    csv.write_text(example_sensor_csv(seconds=1.0))
    c = read_motion(csv, fps=60)
    assert c.fps == 60.0 and c.report is not None and c.report.fps == 60.0


def test_an_unknown_up_axis_is_refused_for_positions_and_orientations() -> None:
    from buyofu.kinematics import quaternions_to_y_up, to_y_up

    q = np.array([[0.0, 0.0, 0.0, 1.0]])
    assert quaternions_to_y_up(q, "y") is q
    with pytest.raises(ValueError, match="unknown up axis 'X'"):
        to_y_up(np.zeros((1, 3)), "X")
    with pytest.raises(ValueError, match="unknown up axis 'X'"):
        quaternions_to_y_up(q, "X")  # it was turned as if Z were up
