"""The C3D reader: against the original Qualisys TSV on the DFKI takes, the DFKI marker
map, the shipped Plug-in Gait maps on a tiny file written with ezc3d, up axes, units,
missing samples, and every kind of bad input."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import ezc3d
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.errors import MotionFormatError
from buyofu.kinematics import to_y_up
from buyofu.readers import read_motion
from buyofu.readers.c3d import read_c3d, read_c3d_markers
from buyofu.readers.marker_maps import (
    default_marker_maps,
    load_marker_map,
    marker_map_from_dict,
    role_parents,
)
from tests.core.conftest import needs_shared

RUNS = [f"subject1_run{i}" for i in range(1, 10)]


# --- helpers ----------------------------------------------------------------------------


def read_tsv(path: Path) -> tuple[list[str], float, np.ndarray, np.ndarray]:
    """Qualisys TSV: ``(labels, fps, frame numbers, positions (F, M, 3) mm)``."""
    lines = path.read_text().splitlines()
    meta: dict[str, list[str]] = {}
    start = 0
    for i, line in enumerate(lines):
        cells = line.split("\t")
        if cells[0] == "Frame":
            start = i + 1
            break
        meta[cells[0]] = cells[1:]
    labels = [c for c in meta["MARKER_NAMES"] if c]
    rows = np.array([[float(c) for c in line.split("\t") if c != ""] for line in lines[start:]])
    assert rows.shape[1] == 2 + 3 * len(labels)
    return labels, float(meta["FREQUENCY"][0]), rows[:, 0], rows[:, 2:].reshape(len(rows), -1, 3)


def write_c3d(
    path: Path,
    labels: list[str],
    positions: np.ndarray,
    *,
    rate: float = 100.0,
    units: str | None = "mm",
    y_screen: str | None = None,
    x_screen: str | None = None,
    first_frame: int = 0,
    missing: np.ndarray | None = None,
) -> Path:
    """Write ``positions`` ``(F, M, 3)`` with ezc3d; ``missing`` ``(F, M)`` → residual -1."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(labels)
    n_frames, n_markers, _ = positions.shape
    pts = np.ones((4, n_markers, n_frames))
    pts[:3] = positions.transpose(2, 1, 0)
    res = np.zeros((1, n_markers, n_frames))
    if missing is not None:
        res[0][missing.T] = -1.0
        pts[:3, missing.T] = np.nan
    c["data"]["points"] = pts
    c["data"]["meta_points"]["residuals"] = res
    if units is not None:
        c.add_parameter("POINT", "UNITS", [units])
    if x_screen is not None:
        c.add_parameter("POINT", "X_SCREEN", [x_screen])
    if y_screen is not None:
        c.add_parameter("POINT", "Y_SCREEN", [y_screen])
    c["header"]["points"]["first_frame"] = first_frame
    c.write(str(path))
    return path


PIG = (
    "LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAK LSHO LELB LWRA LWRB LFIN RSHO RELB RWRA RWRB"
    " RFIN LASI RASI LPSI RPSI LTHI LKNE LTIB LANK LHEE LTOE RTHI RKNE RTIB RANK RHEE RTOE"
).split()


# A standing subject, Z up, mm, facing +Y (+X is the subject's left): x, y, z per label.
PIG_PLACES = {
    "FHD": (60, 80, 1700),
    "BHD": (60, -60, 1690),
    "SHO": (170, 0, 1450),
    "ELB": (190, -20, 1150),
    "WRA": (200, 30, 900),
    "WRB": (190, -30, 890),
    "FIN": (200, 0, 800),
    "ASI": (120, 80, 1000),
    "PSI": (60, -90, 1010),
    "THI": (140, 20, 750),
    "KNE": (110, 20, 500),
    "TIB": (110, 30, 300),
    "ANK": (110, -10, 90),
    "HEE": (110, -60, 50),
    "TOE": (110, 120, 40),
    "BAK": (-80, -90, 1300),
}
MID_PLACES = {
    "C7": (0, -80, 1500),
    "T10": (0, -100, 1250),
    "CLAV": (0, 90, 1450),
    "STRN": (0, 110, 1300),
    "SACR": (0, -95, 1010),
}


def pig_positions(labels: list[str], n_frames: int = 5, seed: int = 0) -> np.ndarray:
    """Plug-in Gait markers (``labels``) at plausible places, translating, with noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for lab in labels:
        if lab in MID_PLACES:
            rows.append(MID_PLACES[lab])
        else:
            x, y, z = PIG_PLACES[lab[1:]]
            rows.append((x if lab[0] == "L" else -x, y, z))
    base = np.array(rows, dtype=np.float64) + rng.normal(0, 3, (len(labels), 3))
    drift = np.linspace(0, 40, n_frames)[:, None, None] * np.array([1.0, 0.5, 0.0])
    return base[None] + drift


# --- the DFKI takes against their original TSV -------------------------------------------


@pytest.mark.parametrize("run", RUNS)
def test_markers_equal_the_original_tsv(run: str) -> None:
    c3d_path = needs_shared("dfki", f"{run}.c3d")
    tsv_path = needs_shared("dfki", f"{run}.tsv")
    labels, fps, _, tsv = read_tsv(tsv_path)
    raw = read_c3d_markers(c3d_path)
    assert list(raw.labels) == labels
    assert raw.fps == fps == 60.0
    assert raw.units == "mm"
    assert raw.positions.shape == tsv.shape
    # The TSV writes a missing sample as "nan" in all three columns.
    tsv_missing = np.isnan(tsv)
    assert np.array_equal(tsv_missing.any(axis=2), tsv_missing.all(axis=2))
    ours_missing = np.isnan(raw.positions)
    assert np.array_equal(ours_missing, tsv_missing)
    valid = ~tsv_missing
    assert np.max(np.abs(raw.positions[valid] - tsv[valid])) < 1e-3  # mm
    assert tsv_missing.any()  # every take has some (the finger markers)


def test_dfki_map_gives_metre_y_up_points_with_orientations() -> None:
    c3d_path = needs_shared("dfki", "subject1_run1.c3d")
    map_path = needs_shared("dfki", "markers.json")
    m = read_c3d(c3d_path, markers=map_path)
    raw = read_c3d_markers(c3d_path)
    assert set(m.names) == {"root", "right_hand", "right_elbow", "right_shoulder"}
    assert m.fps == 60.0 and m.n_frames == raw.n_frames
    assert m.positions.dtype == np.float32 and m.orientations is not None
    hand = m.index("right_hand")
    assert m.has_orientation[hand] and m.has_orientation[m.index("root")]
    assert not m.has_orientation[m.index("right_elbow")]
    assert np.isfinite(m.orientations[:, hand]).all()

    # Metres, Y up: the file's Z becomes Y, its Y becomes -Z.
    lab = {n: i for i, n in enumerate(raw.labels)}
    elbow = raw.positions[:, lab["Elbow"]] * 0.001
    np.testing.assert_allclose(m.point("right_elbow"), to_y_up(elbow, "Z"), atol=1e-6)
    np.testing.assert_allclose(m.point("right_elbow")[:, 1], elbow[:, 2], atol=1e-6)
    trio = raw.positions[:, [lab["Hand top"], lab["Hand right"], lab["Hand left"]]] * 0.001
    np.testing.assert_allclose(m.point("right_hand"), to_y_up(trio.mean(axis=1), "Z"), atol=1e-6)
    upper_arm = np.linalg.norm(m.point("right_shoulder") - m.point("right_elbow"), axis=1)
    assert 0.2 < np.median(upper_arm) < 0.4  # metres
    # The shoulder is above the elbow (Y up).
    assert np.median(m.point("right_shoulder")[:, 1] - m.point("right_elbow")[:, 1]) > 0.1

    # The hand's orientation: its x axis points from "Hand top" to "Hand right".
    rot = Rotation.from_quat(m.orientations[:, hand].astype(np.float64))
    x_axis = to_y_up(trio[:, 1] - trio[:, 0], "Z")
    x_axis /= np.linalg.norm(x_axis, axis=1, keepdims=True)
    np.testing.assert_allclose(rot.apply([1.0, 0.0, 0.0]), x_axis, atol=1e-5)
    z_axis = np.cross(trio[:, 1] - trio[:, 0], trio[:, 2] - trio[:, 0])
    z_axis = to_y_up(z_axis / np.linalg.norm(z_axis, axis=1, keepdims=True), "Z")
    np.testing.assert_allclose(rot.apply([0.0, 0.0, 1.0]), z_axis, atol=1e-5)

    r = m.report
    assert r is not None
    assert r.format == "c3d" and r.source_units == "mm" and r.scale_to_metres == 0.001
    assert r.up_axis == "Z" and r.up_axis_source == "assumed"
    assert any("Z up assumed" in a for a in r.assumptions)
    assert r.point_sources["right_hand"] == ["Hand top", "Hand right", "Hand left"]
    assert r.missing_share == {n: 0.0 for n in m.names}
    assert r.extra["marker_missing_share"]["Middle"] > 0
    assert r.extra["first_frame"] == 0 and m.metadata["first_frame"] == 0
    assert r.extra["labels"] == list(raw.labels)
    assert r.extra["marker_map"]["source"] == "given"
    assert set(r.extra["points_with_orientation"]) == {"root", "right_hand"}
    json.dumps(r.to_dict())  # the report is plain data
    # Drawn connected along the role skeleton.
    assert m.parents[hand] == m.index("right_elbow")
    assert m.parents[m.index("right_shoulder")] == m.index("root")


def test_dfki_without_a_map_infers_the_trunk_and_lists_the_rest() -> None:
    m = read_c3d(needs_shared("dfki", "subject1_run2.c3d"))
    raw = read_c3d_markers(needs_shared("dfki", "subject1_run2.c3d"))
    # No shipped map fits; the labels name only the back (trunk) with no side needed.
    assert m.names == ("chest",)
    assert m.report is not None
    info = m.report.extra["marker_map"]
    assert info["source"] == "inferred"
    assert info["points"] == {"chest": ["Back top", "Back right", "Back left"]}
    unused = {u["marker"] for u in info["inference"]["unused"]}
    assert unused == set(raw.labels) - {"Back top", "Back right", "Back left"}
    assert "RAM" in m.metadata["unavailable_parts"]
    middle = raw.labels.index("Middle")
    assert m.report.extra["marker_missing_share"]["Middle"] == pytest.approx(
        np.isnan(raw.positions[:, middle, 0]).mean()
    )
    assert m.report.extra["marker_missing_share"]["Middle"] > 0


def test_read_motion_passes_the_map() -> None:
    m = read_motion(
        needs_shared("dfki", "subject1_run3.c3d"), markers=needs_shared("dfki", "markers.json")
    )
    assert "right_hand" in m.names


def test_dfki_map_accepts_a_parsed_dict() -> None:
    data = json.loads(needs_shared("dfki", "markers.json").read_text())
    m = read_c3d(needs_shared("dfki", "subject1_run1.c3d"), markers=data)
    assert m.names == ("root", "right_hand", "right_elbow", "right_shoulder")


# --- Plug-in Gait default maps on files written here -------------------------------------


def test_default_plug_in_gait_map_with_subject_prefix(tmp_path: Path) -> None:
    labels = [f"Subject:{lab}" for lab in PIG]
    pos = pig_positions(PIG)
    path = write_c3d(tmp_path / "pig.c3d", labels, pos, y_screen="+Z", first_frame=9)
    m = read_c3d(path)
    r = m.report
    assert r is not None
    assert r.extra["marker_map"]["name"] == "plug_in_gait"
    assert r.extra["marker_map"]["source"] == "default"
    for role in (
        "root",
        "chest",
        "head",
        "right_hand",
        "left_hand",
        "right_foot",
        "left_foot",
        "right_elbow",
        "right_shoulder",
        "left_elbow",
        "left_shoulder",
        "right_knee",
        "left_knee",
    ):
        assert role in m.names
    assert r.point_sources["head"] == [f"Subject:{x}" for x in ("LFHD", "RFHD", "LBHD", "RBHD")]
    assert r.point_sources["root"] == [f"Subject:{x}" for x in ("LASI", "RASI", "LPSI", "RPSI")]
    assert r.extra["marker_map"]["absent_labels"] == {"root": ["SACR"]}
    # Centroid, scaled and rotated into Y up.
    idx = [PIG.index(x) for x in ("RWRA", "RWRB", "RFIN")]
    expect = to_y_up(pos[:, idx].mean(axis=1) * 0.001, "Z")
    np.testing.assert_allclose(m.point("right_hand"), expect, atol=1e-6)
    assert r.up_axis == "Z" and r.up_axis_source == "parameter"
    assert r.extra["first_frame"] == 9 and r.extra["first_frame_number"] == 10
    assert r.fps == 100.0
    # Y up: the head is above the feet.
    assert (m.point("head")[:, 1] > m.point("right_foot")[:, 1] + 1.0).all()
    for role in ("head", "root", "chest", "right_hand", "left_foot"):
        assert m.has_orientation[m.index(role)]
    for role in ("right_elbow", "right_knee"):
        assert not m.has_orientation[m.index(role)]
    assert m.parents == role_parents(m.names)
    assert m.parents[m.index("head")] == m.index("neck")


def test_upper_body_file_picks_the_upper_body_map(tmp_path: Path) -> None:
    upper = [x for x in PIG if x[1:] not in ("THI", "KNE", "TIB", "ANK", "HEE", "TOE")]
    path = write_c3d(tmp_path / "upper.c3d", upper, pig_positions(upper))
    m = read_c3d(path)
    assert m.report is not None
    assert m.report.extra["marker_map"]["name"] == "plug_in_gait_upper"
    assert "right_hand" in m.names and "right_foot" not in m.names


def test_default_map_by_name(tmp_path: Path) -> None:
    path = write_c3d(tmp_path / "pig.c3d", PIG, pig_positions(PIG))
    m = read_c3d(path, markers="plug_in_gait_lower")
    assert set(m.names) == {"root", "right_knee", "right_foot", "left_knee", "left_foot"}


def test_a_shipped_map_by_name_that_finds_no_label_is_refused(tmp_path: Path) -> None:
    # before: applied leniently, every part unavailable, exit 0 (--markers plug_in_gait
    # on the DFKI runs, whose labels are Qualisys names)
    rng = np.random.default_rng(1)
    path = write_c3d(tmp_path / "x.c3d", ["a", "b", "c"], rng.normal(size=(4, 3, 3)))
    with pytest.raises(MotionFormatError, match="none of its labels is in the file") as err:
        read_c3d(path, markers="plug_in_gait")
    assert err.value.where == "marker map 'plug_in_gait'"
    assert "'a', 'b', 'c'" in str(err.value)


def test_unmatched_labels_become_points(tmp_path: Path) -> None:
    labels = ["a", "b", "c"]
    path = write_c3d(tmp_path / "x.c3d", labels, np.random.default_rng(1).normal(size=(4, 3, 3)))
    m = read_c3d(path)
    assert m.names == ("a", "b", "c")
    assert m.parents == (-1, -1, -1)
    assert m.report is not None
    assert m.report.point_sources == {"a": ["a"], "b": ["b"], "c": ["c"]}
    assert any("no body-part marker map matched" in w for w in m.report.warnings)
    assert m.report.extra["marker_map"]["inference"]["unavailable_parts"].keys() == {
        "HD",
        "BD",
        "RAM",
        "LAM",
        "LG",
    }


# --- up axis and units ---------------------------------------------------------------------


def _three(tmp_path: Path, **kw: object) -> Path:
    pos = np.array([[[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0]]] * 3)
    pos[:, :, 2] += 1000.0
    return write_c3d(tmp_path / "three.c3d", ["m0", "m1", "m2"], pos, **kw)  # type: ignore[arg-type]


MAP3 = {"name": "tri", "points": {"body": ["m0", "m1", "m2"], "tip": ["m1"]}}


def test_up_axis_from_y_screen_and_override(tmp_path: Path) -> None:
    z = read_c3d(_three(tmp_path, y_screen="+Z"), markers=MAP3)
    assert z.report is not None and z.report.up_axis_source == "parameter"
    np.testing.assert_allclose(z.point("tip")[0], [0.1, 1.0, 0.0], atol=1e-6)
    # The marker frame x = +X, z = +Z of the file → world x, world +Y.
    rot = Rotation.from_quat(z.orientations[0, 0].astype(np.float64))  # type: ignore[index]
    np.testing.assert_allclose(rot.apply([1.0, 0, 0]), [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(rot.apply([0, 0, 1.0]), [0, 1, 0], atol=1e-6)

    y = read_c3d(_three(tmp_path, y_screen="+Y"), markers=MAP3)
    assert y.report is not None and y.report.up_axis == "Y"
    np.testing.assert_allclose(y.point("tip")[0], [0.1, 0.0, 1.0], atol=1e-6)
    rot = Rotation.from_quat(y.orientations[0, 0].astype(np.float64))  # type: ignore[index]
    np.testing.assert_allclose(rot.apply([0, 0, 1.0]), [0, 0, 1], atol=1e-6)

    o = read_c3d(_three(tmp_path, y_screen="+Z"), markers=MAP3, up_axis="y")
    assert o.report is not None and o.report.up_axis_source == "override"
    np.testing.assert_allclose(o.point("tip")[0], [0.1, 0.0, 1.0], atol=1e-6)

    a = read_c3d(_three(tmp_path), markers=MAP3)
    assert a.report is not None and a.report.up_axis_source == "assumed"
    np.testing.assert_allclose(a.point("tip")[0], [0.1, 1.0, 0.0], atol=1e-6)

    odd = read_c3d(_three(tmp_path, y_screen="-Y"), markers=MAP3)
    assert odd.report is not None and odd.report.up_axis_source == "assumed"
    assert any("'-Y'" in x for x in odd.report.assumptions)

    with pytest.raises(MotionFormatError, match="up axis must be Y or Z"):
        read_c3d(_three(tmp_path), markers=MAP3, up_axis="X")


@pytest.mark.parametrize(
    ("x_screen", "y_screen", "up", "source"),
    [
        ("+Y", None, "Z", "parameter"),  # Y across the screen: Z is up
        ("-Y", "-Y", "Z", "parameter"),  # an unsupported Y_SCREEN, a usable X_SCREEN
        ("+Z", None, "Y", "parameter"),  # Z across the screen: Y is up
        ("+X", None, "Z", "assumed"),  # X across says nothing about Y or Z
        ("+Y", "+Y", "Y", "parameter"),  # Y_SCREEN wins
    ],
)
def test_up_axis_from_x_screen(
    tmp_path: Path, x_screen: str, y_screen: str | None, up: str, source: str
) -> None:
    m = read_c3d(_three(tmp_path, x_screen=x_screen, y_screen=y_screen), markers=MAP3)
    assert m.report is not None
    assert (m.report.up_axis, m.report.up_axis_source) == (up, source)
    tip = [0.1, 1.0, 0.0] if up == "Z" else [0.1, 0.0, 1.0]
    np.testing.assert_allclose(m.point("tip")[0], tip, atol=1e-6)


@pytest.mark.parametrize(("units", "scale"), [("mm", 0.001), ("cm", 0.01), ("m", 1.0)])
def test_point_units(tmp_path: Path, units: str, scale: float) -> None:
    m = read_c3d(_three(tmp_path, units=units), markers=MAP3)
    assert m.report is not None and m.report.scale_to_metres == scale
    np.testing.assert_allclose(m.point("tip")[0], np.array([100.0, 1000.0, 0.0]) * scale, rtol=1e-6)


def test_units_absent_and_overridden(tmp_path: Path) -> None:
    path = _three(tmp_path, units=None)
    raw = read_c3d_markers(path)
    if raw.units:  # ezc3d writes its own default UNITS when none is given
        assert raw.units == "mm"
    m = read_c3d(path, markers=MAP3, units="cm")
    assert m.report is not None and m.report.source_units == "cm"
    np.testing.assert_allclose(m.point("tip")[0, 0], 1.0, rtol=1e-6)
    with pytest.raises(MotionFormatError, match="unknown length unit"):
        read_c3d(path, markers=MAP3, units="furlong")


def test_unknown_point_units(tmp_path: Path) -> None:
    with pytest.raises(MotionFormatError, match="POINT:UNITS: unknown length unit 'parsec'"):
        read_c3d(_three(tmp_path, units="parsec"), markers=MAP3)
    m = read_c3d(_three(tmp_path, units="parsec"), markers=MAP3, units="mm")
    assert m.report is not None and any("'parsec'" in a for a in m.report.assumptions)


# --- missing samples ----------------------------------------------------------------------


def test_missing_samples_centroids_and_orientations(tmp_path: Path) -> None:
    n = 8
    base = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [50, 50, 50]])
    pos = base[None].repeat(n, axis=0) + np.arange(n)[:, None, None] * np.array([10.0, 0, 0])
    missing = np.zeros((n, 4), dtype=bool)
    missing[2, 1] = True  # one marker of the body gone
    missing[3, :3] = True  # all of the body's markers gone
    missing[5, 3] = True  # the single-marker point gone
    path = write_c3d(tmp_path / "gaps.c3d", ["m0", "m1", "m2", "m3"], pos, missing=missing)
    raw = read_c3d_markers(path)
    assert np.array_equal(np.isnan(raw.positions).all(axis=2), missing)
    m = read_c3d(path, markers={"points": {"body": ["m0", "m1", "m2"], "tip": ["m3"]}})
    body, tip = m.point("body"), m.point("tip")
    expect = to_y_up(pos[:, :3].mean(axis=1) * 0.001, "Z")
    # Frame 2: m1 missing, the others moved rigidly, so the offset fill is exact.
    np.testing.assert_allclose(body[2], expect[2], atol=1e-6)
    assert np.isnan(body[3]).all() and np.isfinite(body[[0, 1, 2, 4, 5, 6, 7]]).all()
    assert np.isnan(tip[5]).all()
    assert m.orientations is not None
    q = m.orientations[:, 0]
    assert np.isnan(q[[2, 3]]).all() and np.isfinite(q[[0, 1, 4, 5, 6, 7]]).all()
    r = m.report
    assert r is not None
    assert r.missing_share == {"body": pytest.approx(1 / n), "tip": pytest.approx(1 / n)}
    assert r.extra["marker_missing_share"] == {
        "m0": pytest.approx(1 / n),
        "m1": pytest.approx(2 / n),
        "m2": pytest.approx(1 / n),
        "m3": pytest.approx(1 / n),
    }
    assert r.extra["partial_share"] == {"body": pytest.approx(1 / n)}


def test_offset_fill_removes_the_jump(tmp_path: Path) -> None:
    """A marker dropping out does not make the centroid jump (plain mean would: 33 mm)."""
    n = 6
    base = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0]])
    pos = base[None].repeat(n, axis=0)
    missing = np.zeros((n, 3), dtype=bool)
    missing[3:, 2] = True
    path = write_c3d(tmp_path / "drop.c3d", ["a", "b", "c"], pos, missing=missing)
    m = read_c3d(path, markers={"points": {"p": ["a", "b", "c"]}})
    assert np.ptp(m.point("p"), axis=0).max() < 1e-7


@pytest.mark.parametrize("gone", [[3], [2, 3], [1, 2, 3]])
def test_gap_offsets_turn_with_the_segment(tmp_path: Path, gone: list[int]) -> None:
    """A segment turning a quarter turn about the vertical while markers are missing:
    the filled centroid follows the segment (a fixed room offset was off by up to
    |offset| * sqrt(2)). With two markers left the turn of their line is exact here
    (the turn is about an axis across it); with one, nothing turns the offset."""
    n = 31
    body = np.array([[0.0, 0.0, 0.0], [200.0, 0.0, 0.0], [0.0, 120.0, 0.0], [150, 100, 80]])
    angle = np.radians(np.linspace(0.0, 90.0, n))
    c, s = np.cos(angle), np.sin(angle)
    turn = np.zeros((n, 3, 3))
    turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1], turn[:, 2, 2] = c, -s, s, c, 1
    centre = np.array([500.0, 300.0, 1000.0]) + np.arange(n)[:, None] * [5.0, 0, 0]
    pos = centre[:, None, :] + np.einsum("nij,kj->nki", turn, body)
    missing = np.zeros((n, 4), dtype=bool)
    missing[5:, gone] = True  # gone from frame 5 on, while the segment turns
    path = write_c3d(tmp_path / "turn.c3d", ["a", "b", "c", "d"], pos, missing=missing)
    m = read_c3d(path, markers={"points": {"p": ["a", "b", "c", "d"]}})
    truth = to_y_up(pos.mean(axis=1) * 0.001, "Z")
    got = m.point("p")
    if len(gone) < 3:
        np.testing.assert_allclose(got, truth, atol=1e-6)
    else:  # one marker: the offset stays as it was in the room
        offset = (pos[4].mean(axis=0) - pos[4, 0]) * 0.001
        np.testing.assert_allclose(got[5:], to_y_up(pos[5:, 0] * 0.001 + offset, "Z"), atol=1e-6)


def test_collinear_markers_have_no_orientation(tmp_path: Path) -> None:
    pos = np.array([[[0.0, 0, 0], [100.0, 0, 0], [200.0, 0, 0]]] * 3)
    path = write_c3d(tmp_path / "line.c3d", ["a", "b", "c"], pos)
    m = read_c3d(path, markers={"points": {"p": ["a", "b", "c"]}})
    assert not m.has_orientation[0]
    assert m.report is not None and m.report.extra["points_with_orientation"] == []


# --- marker maps --------------------------------------------------------------------------


def test_unknown_label_in_a_map(tmp_path: Path) -> None:
    path = _three(tmp_path)
    with pytest.raises(MotionFormatError) as exc:
        read_c3d(path, markers={"name": "lab", "points": {"hand": ["m0", "m9"]}})
    msg = str(exc.value)
    assert "three.c3d" in msg and "'lab'" in msg and "'hand'" in msg and "'m9'" in msg
    assert "available labels" in msg and "'m0'" in msg and "\n" not in msg


def test_unknown_label_in_the_dfki_map_names_the_map(tmp_path: Path) -> None:
    data = json.loads(needs_shared("dfki", "markers.json").read_text())
    data["points"]["right_hand"] = ["Hand top", "Hand rigth"]
    map_path = tmp_path / "dfki_typo.json"
    map_path.write_text(json.dumps(data))
    with pytest.raises(MotionFormatError) as exc:
        read_c3d(needs_shared("dfki", "subject1_run1.c3d"), markers=map_path)
    msg = str(exc.value)
    assert "dfki_typo" in msg and "right_hand" in msg and "'Hand rigth'" in msg
    assert "'Hand right'" in msg  # the close match is offered first


def test_malformed_map_json(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"points": {\n  "root": ["a", "b"\n}}')
    with pytest.raises(MotionFormatError) as exc:
        load_marker_map(bad)
    assert exc.value.file == "bad.json"
    assert exc.value.where.startswith("line 3 column")
    assert "invalid JSON" in exc.value.message


@pytest.mark.parametrize("nesting", ["[" * 100_000, '{"points": ' * 100_000])
def test_deeply_nested_map_json_is_refused(tmp_path: Path, nesting: str) -> None:
    """Found by fuzzing: json's decoder raised RecursionError (an HTTP 500 on upload)."""
    bad = tmp_path / "deep.json"
    bad.write_text(nesting)
    with pytest.raises(MotionFormatError) as exc:
        load_marker_map(bad)
    assert exc.value.file == "deep.json"
    assert "nests too deeply" in exc.value.message


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ([], "JSON object"),
        ({}, "points"),
        ({"points": {}}, "points"),
        ({"points": {"root": []}}, "non-empty list"),
        ({"points": {"root": [1, 2]}}, "non-empty list"),
        ({"points": {"root": ["a", "a"]}}, "listed twice"),
        ({"points": {"root": ["a"], " root ": ["b"]}}, "point 'root' is listed twice"),
        ({"points": {"": ["a"]}}, "point names"),
        ({"points": {"root": ["a"]}, "min_label_share": 2}, "min_label_share"),
    ],
)
def test_invalid_maps(data: object, match: str) -> None:
    with pytest.raises(MotionFormatError, match=match):
        marker_map_from_dict(data)


def test_missing_map_file(tmp_path: Path) -> None:
    with pytest.raises(MotionFormatError, match="marker map not found"):
        load_marker_map(tmp_path / "nope.json")


def test_shipped_maps_are_valid() -> None:
    maps = default_marker_maps()
    assert [m.name for m in maps][:1] == ["plug_in_gait"]
    full = maps[0]
    assert set(PIG) - {"RBAK", "LTHI", "LTIB", "RTHI", "RTIB"} <= set(full.labels)
    for m in maps:
        assert m.source == "default"
        assert all(len(v) >= 1 for v in m.points.values())


# --- bad input ----------------------------------------------------------------------------


def _expect_error(path: Path, match: str = "") -> MotionFormatError:
    with pytest.raises(MotionFormatError) as exc:
        read_c3d(path)
    err = exc.value
    assert err.file == path.name
    assert "\n" not in str(err)
    if match:
        assert match in str(err), str(err)
    return err


def test_empty_file(tmp_path: Path) -> None:
    p = tmp_path / "empty.c3d"
    p.write_bytes(b"")
    _expect_error(p, "empty file")


def test_missing_file(tmp_path: Path) -> None:
    _expect_error(tmp_path / "nope.c3d", "cannot read file")


@pytest.mark.parametrize("size", [10, 600, 3000])
def test_garbage_bytes(tmp_path: Path, size: int) -> None:
    p = tmp_path / "garbage.c3d"
    p.write_bytes(np.random.default_rng(size).integers(0, 256, size, dtype=np.uint8).tobytes())
    _expect_error(p)


def test_text_file(tmp_path: Path) -> None:
    p = tmp_path / "text.c3d"
    p.write_text("Frame\tTime\tShoulder X\n" * 100)
    _expect_error(p, "not a C3D file")


@pytest.fixture
def good_c3d(tmp_path: Path) -> bytes:
    return write_c3d(tmp_path / "good.c3d", PIG, pig_positions(PIG, n_frames=40)).read_bytes()


def test_truncated_files(tmp_path: Path, good_c3d: bytes) -> None:
    n = len(good_c3d)
    # Inside the header, the parameter section (where ezc3d would loop forever), the data.
    for cut in [100, 511, 513, 700, 1000, 1500, n // 2, n - 200]:
        p = tmp_path / "cut.c3d"
        p.write_bytes(good_c3d[:cut])
        err = _expect_error(p)
        assert "truncated" in err.message or "zero frames" in err.message or "512" in err.message


def test_truncated_dfki_take(tmp_path: Path) -> None:
    data = needs_shared("dfki", "subject1_run1.c3d").read_bytes()
    p = tmp_path / "run1_cut.c3d"
    p.write_bytes(data[:20000])
    err = _expect_error(p, "truncated")
    assert "738 frames" in err.message


def test_corrupt_parameter_record(tmp_path: Path, good_c3d: bytes) -> None:
    """A dimension count past 7 crashed ezc3d (segfault): refused before it reads."""
    data = bytearray(good_c3d)
    p0 = (data[0] - 1) * 512
    i = p0 + 4
    while True:  # find the first parameter record and corrupt its dimension count
        n_chars, group = (
            abs(struct.unpack("b", data[i : i + 1])[0]),
            struct.unpack("b", data[i + 1 : i + 2])[0],
        )
        link = i + 2 + n_chars
        if group > 0:
            data[link + 3] = 209
            break
        i = link + struct.unpack("<h", data[link : link + 2])[0]
    p = tmp_path / "corrupt.c3d"
    p.write_bytes(bytes(data))
    _expect_error(p, "209 dimensions")


def _parameter_records(data: bytes):
    """``(start, type, n_dims, dims)`` of every parameter record (groups skipped)."""
    i = (data[0] - 1) * 512 + 4
    while True:
        n_chars = abs(struct.unpack("b", data[i : i + 1])[0])
        group = struct.unpack("b", data[i + 1 : i + 2])[0]
        if n_chars == 0 or group == 0:
            return
        link = i + 2 + n_chars
        if group > 0:
            n_dims = data[link + 3]
            yield (
                i,
                struct.unpack("b", data[link + 2 : link + 3])[0],
                n_dims,
                list(data[link + 4 : link + 4 + n_dims]),
            )
        offset = struct.unpack("<h", data[link : link + 2])[0]
        if offset == 0:
            return
        i = link + offset


def test_a_text_parameter_without_dimensions_is_refused(tmp_path: Path, good_c3d: bytes) -> None:
    """Found by the fuzzer: ezc3d 1.7.2 crashes (a segfault, the whole process) on a text
    parameter with no dimensions; here ANALOG:DESCRIPTIONS, written as ``[0, 0]``, with its
    dimension count set to 0 (its record still parses: one character, no description)."""
    data = bytearray(good_c3d)
    start, ptype, n_dims, dims = next(
        r for r in _parameter_records(bytes(data)) if r[1] == -1 and r[3] == [0, 0]
    )
    n_chars = abs(struct.unpack("b", data[start : start + 1])[0])
    data[start + 2 + n_chars + 3] = 0
    p = tmp_path / "text-scalar.c3d"
    p.write_bytes(bytes(data))
    _expect_error(p, "is text without dimensions")


def test_wrong_key_byte(tmp_path: Path, good_c3d: bytes) -> None:
    data = bytearray(good_c3d)
    data[1] = 0x51
    p = tmp_path / "key.c3d"
    p.write_bytes(bytes(data))
    _expect_error(p, "key byte")


def test_zero_frames(tmp_path: Path, good_c3d: bytes) -> None:
    # Only the header and parameters, the header saying frames 1..0.
    data_start = struct.unpack("<H", good_c3d[16:18])[0]
    data = bytearray(good_c3d[: (data_start - 1) * 512])
    data[6:10] = struct.pack("<HH", 1, 0)
    p = tmp_path / "zero.c3d"
    p.write_bytes(bytes(data))
    _expect_error(p, "zero frames")
    # As ezc3d writes an empty take (frames 1..1, no data).
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["A", "B"]
    c["data"]["points"] = np.ones((4, 2, 0))
    del c["data"]["rotations"]
    c.write(str(tmp_path / "empty_take.c3d"))
    _expect_error(tmp_path / "empty_take.c3d", "zero frames")


def test_no_markers(tmp_path: Path) -> None:
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100]
    c["parameters"]["POINT"]["LABELS"]["value"] = []
    c["data"]["points"] = np.ones((4, 0, 5))
    del c["data"]["rotations"]
    c.write(str(tmp_path / "none.c3d"))
    _expect_error(tmp_path / "none.c3d")


def test_name_is_used_in_messages(tmp_path: Path) -> None:
    p = tmp_path / "tmp123.c3d"
    p.write_bytes(b"")
    with pytest.raises(MotionFormatError) as exc:
        read_c3d(p, name="upload.c3d")
    assert exc.value.file == "upload.c3d"
