"""The six-DOF sensor CSV reader: the shipped example, angle conventions, units and up
axes, missing samples, frame gaps and time columns, and every kind of bad input."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from buyofu.errors import MotionFormatError
from buyofu.kinematics import Z_UP_TO_Y_UP
from buyofu.readers import read_motion
from buyofu.readers.sensor_csv import EXAMPLE_SENSORS, example_sensor_csv, read_sensor_csv


def write(tmp_path: Path, text: str, name: str = "s.csv") -> Path:
    p = tmp_path / name
    p.write_bytes(text.encode("utf-8"))
    return p


def same_rotation(q: np.ndarray, r: Rotation) -> None:
    np.testing.assert_allclose(
        Rotation.from_quat(np.asarray(q, dtype=np.float64)).as_matrix(), r.as_matrix(), atol=1e-5
    )


SIMPLE = """# fps: 30
# units: cm
frame,head.x,head.y,head.z,head.rx,head.ry,head.rz,right_hand.x,right_hand.y,right_hand.z
0,0,160,0,10,20,30,-20,90,10
1,0,161,0,10,20,30,-20,91,10
2,0,162,0,10,20,30,-20,92,10
"""


# --- the shipped example -------------------------------------------------------------------


def example_path() -> Path:
    return Path(str(resources.files("buyofu") / "data" / "example_sensors.csv"))


def test_example_file_reads() -> None:
    path = example_path()
    assert path.stat().st_size < 200_000
    m = read_sensor_csv(path)
    assert m.names == EXAMPLE_SENSORS and len(m.names) == 15
    assert m.fps == 30.0 and m.n_frames == 180
    assert np.isfinite(m.positions).all()
    assert m.orientations is not None and np.isfinite(m.orientations).all()
    assert m.has_orientation.all()
    # Metres, Y up: head about 1.6 m, feet on the floor, root about 1 m.
    assert 1.5 < m.point("head")[:, 1].mean() < 1.7
    assert (m.point("right_foot")[:, 1] < 0.15).all()
    assert 0.8 < m.point("root")[:, 1].mean() < 1.05
    # The right hand reaches forward (+Z) and up; the left hand goes out to the side (+X).
    rh, lh = m.point("right_hand"), m.point("left_hand")
    assert rh[:, 2].max() - rh[0, 2] > 0.4 and rh[:, 1].max() - rh[0, 1] > 0.4
    assert lh[:, 0].max() - lh[0, 0] > 0.4
    r = m.report
    assert r is not None
    assert r.format == "sensor_csv" and r.source_units == "cm" and r.scale_to_metres == 0.01
    assert r.up_axis == "Y" and r.up_axis_source == "parameter"
    assert r.rotation_orders == {s: "XYZ" for s in EXAMPLE_SENSORS}
    assert r.point_sources["head"] == [f"head.{a}" for a in ("x", "y", "z", "rx", "ry", "rz")]
    assert r.missing_share == {s: 0.0 for s in EXAMPLE_SENSORS}
    assert r.warnings == []
    assert r.extra["metadata"]["subject"].startswith("synthetic")
    # Drawn along the role skeleton.
    assert m.parents[m.index("right_hand")] == m.index("right_elbow")
    assert m.parents[m.index("root")] == -1


def test_example_file_is_the_generator_output(tmp_path: Path) -> None:
    shipped = read_sensor_csv(example_path())
    fresh = read_sensor_csv(write(tmp_path, example_sensor_csv()))
    np.testing.assert_allclose(shipped.positions, fresh.positions, atol=1.1e-4)  # 0.01 cm
    assert shipped.orientations is not None and fresh.orientations is not None
    dots = np.abs(np.sum(shipped.orientations * fresh.orientations, axis=2))
    assert dots.min() > 1 - 1e-6


def test_read_motion_picks_the_sensor_reader() -> None:
    m = read_motion(example_path())
    assert m.report is not None and m.report.format == "sensor_csv"


# --- conventions ---------------------------------------------------------------------------


def test_simple_file(tmp_path: Path) -> None:
    m = read_sensor_csv(write(tmp_path, SIMPLE))
    assert m.names == ("head", "right_hand")
    np.testing.assert_allclose(m.point("head")[:, 1], [1.60, 1.61, 1.62], rtol=1e-6)
    assert m.has_orientation.tolist() == [True, False]
    assert m.orientations is not None
    same_rotation(m.orientations[0, 0], Rotation.from_euler("XYZ", [10, 20, 30], degrees=True))
    r = m.report
    assert r is not None
    assert r.up_axis_source == "assumed" and any("Y up" in a for a in r.assumptions)
    assert r.channel_layout["right_hand"] == ["right_hand.x", "right_hand.y", "right_hand.z"]


@pytest.mark.parametrize("order", ["XYZ", "ZYX", "YXZ", "xyz", "zyx"])
@pytest.mark.parametrize("angle", ["deg", "rad"])
def test_euler_orders(tmp_path: Path, order: str, angle: str) -> None:
    rx, ry, rz = 25.0, -40.0, 70.0
    if angle == "rad":
        rx, ry, rz = np.radians([rx, ry, rz])
    text = (
        f"# fps: 10\n# angle: {angle}\n# euler_order: {order}\n"
        "s.rx,s.x,s.ry,s.y,s.rz,s.z\n"  # columns in any order
        f"{rx},1,{ry},2,{rz},3\n{rx},1,{ry},2,{rz},3\n"
    )
    m = read_sensor_csv(write(tmp_path, text))
    by_axis = {"x": rx, "y": ry, "z": rz}
    expect = Rotation.from_euler(order, [by_axis[a] for a in order.lower()], degrees=angle == "deg")
    assert m.orientations is not None
    same_rotation(m.orientations[1, 0], expect)
    np.testing.assert_allclose(m.positions[0, 0], [1, 2, 3])
    assert m.report is not None
    assert m.report.extra["euler_convention"] == ("intrinsic" if order.isupper() else "extrinsic")


def test_intrinsic_xyz_is_rx_ry_rz_product(tmp_path: Path) -> None:
    m = read_sensor_csv(write(tmp_path, "# fps: 1\ns.x,s.y,s.z,s.rx,s.ry,s.rz\n0,0,0,30,40,50\n"))

    def axis(a: str, deg: float) -> Rotation:
        return Rotation.from_euler(a, [deg], degrees=True)

    assert m.orientations is not None
    same_rotation(m.orientations[0, 0], axis("x", 30) * axis("y", 40) * axis("z", 50))


def motionstar_matrix(azimuth: float, elevation: float, roll: float) -> np.ndarray:
    """The direction cosines an Ascension MotionStar / Flock of Birds reports for its
    angles (azimuth A about Z, then elevation E about the new Y, then roll R about the
    new X), written out: ``M`` takes transmitter (world) coordinates to sensor ones."""
    a, e, r = np.radians([azimuth, elevation, roll])
    sa, ca, se, ce, sr, cr = np.sin(a), np.cos(a), np.sin(e), np.cos(e), np.sin(r), np.cos(r)
    return np.array(
        [
            [ce * ca, ce * sa, -se],
            [-cr * sa + sr * se * ca, cr * ca + sr * se * sa, sr * ce],
            [sr * sa + cr * se * ca, -sr * ca + cr * se * sa, cr * ce],
        ]
    )


def test_motionstar_angles_need_euler_order_zyx(tmp_path: Path) -> None:
    """The paper's tracker reports azimuth, elevation, roll: with ``euler_order: ZYX``
    and azimuth in rz, elevation in ry, roll in rx, the reader's orientation (sensor to
    world) is ``M^T``. The format's default (XYZ) is another rotation, so MotionStar
    data must say ZYX; without the key the report says so."""
    azimuth, elevation, roll = 35.0, -20.0, 50.0
    row = f"0,0,0,{roll},{elevation},{azimuth}\n"
    header = "s.x,s.y,s.z,s.rx,s.ry,s.rz\n"
    m = read_sensor_csv(write(tmp_path, "# fps: 30\n# euler_order: ZYX\n" + header + row))
    assert m.orientations is not None
    got = Rotation.from_quat(m.orientations[0, 0].astype(np.float64)).as_matrix()
    expect = motionstar_matrix(azimuth, elevation, roll).T
    np.testing.assert_allclose(got, expect, atol=1e-6)

    default = read_sensor_csv(write(tmp_path, "# fps: 30\n" + header + row))
    assert default.orientations is not None and default.report is not None
    other = Rotation.from_quat(default.orientations[0, 0].astype(np.float64)).as_matrix()
    assert np.abs(other - expect).max() > 0.1
    note = [a for a in default.report.assumptions if "euler_order" in a]
    assert note and "XYZ" in note[0] and "MotionStar" in note[0] and "ZYX" in note[0]
    assert not any("euler_order" in a for a in m.report.assumptions)  # type: ignore[union-attr]


def test_z_up_and_units(tmp_path: Path) -> None:
    text = "# fps: 50\n# units: mm\n# up: Z\ns.x,s.y,s.z,s.rx,s.ry,s.rz\n100,200,1500,0,0,90\n"
    m = read_sensor_csv(write(tmp_path, text))
    np.testing.assert_allclose(m.positions[0, 0], [0.1, 1.5, -0.2], rtol=1e-6)
    assert m.orientations is not None
    world = Rotation.from_matrix(Z_UP_TO_Y_UP)
    same_rotation(
        m.orientations[0, 0], world * Rotation.from_euler("XYZ", [0, 0, 90], degrees=True)
    )
    r = m.report
    assert r is not None and r.up_axis == "Z" and r.up_axis_source == "parameter"
    # Overrides win over the header.
    o = read_sensor_csv(write(tmp_path, text), units="cm", up_axis="Y")
    np.testing.assert_allclose(o.positions[0, 0], [1.0, 2.0, 15.0], rtol=1e-6)
    assert o.report is not None and o.report.up_axis_source == "override"
    assert o.report.source_units == "cm"


def test_defaults_metres(tmp_path: Path) -> None:
    m = read_sensor_csv(write(tmp_path, "# fps: 30\na.x,a.y,a.z\n1,2,3\n"))
    np.testing.assert_allclose(m.positions[0, 0], [1, 2, 3])
    assert m.report is not None and m.report.source_units == "m"
    assert m.orientations is not None and not m.has_orientation.any()


def test_time_column_gives_fps(tmp_path: Path) -> None:
    text = "time,a.x,a.y,a.z\n0.00,0,0,0\n0.04,1,0,0\n0.08,2,0,0\n0.12,3,0,0\n"
    m = read_sensor_csv(write(tmp_path, text))
    assert m.fps == pytest.approx(25.0)
    assert m.report is not None and any("time column" in a for a in m.report.assumptions)


def test_time_and_header_fps_disagree(tmp_path: Path) -> None:
    text = "# fps: 30\ntime,a.x,a.y,a.z\n0.00,0,0,0\n0.04,1,0,0\n0.08,2,0,0\n"
    m = read_sensor_csv(write(tmp_path, text))
    assert m.fps == 30.0
    assert m.report is not None and any("25 fps" in w for w in m.report.warnings)


def test_irregular_time_warns(tmp_path: Path) -> None:
    text = "time,a.x,a.y,a.z\n0,0,0,0\n0.1,1,0,0\n0.2,2,0,0\n0.5,3,0,0\n0.6,3,0,0\n"
    m = read_sensor_csv(write(tmp_path, text))
    assert m.report is not None and any("irregular" in w for w in m.report.warnings)


def test_frame_gaps_are_filled_with_missing_frames(tmp_path: Path) -> None:
    text = "# fps: 30\nframe,a.x,a.y,a.z\n10,0,0,0\n11,1,0,0\n14,4,0,0\n15,5,0,0\n"
    m = read_sensor_csv(write(tmp_path, text))
    assert m.n_frames == 6
    x = m.point("a")[:, 0]
    np.testing.assert_array_equal(np.isnan(x), [False, False, True, True, False, False])
    np.testing.assert_allclose(x[[0, 1, 4, 5]], [0, 1, 4, 5])
    r = m.report
    assert r is not None
    assert r.extra["first_frame"] == 10 and r.extra["inserted_frames"] == 2
    assert r.missing_share["a"] == pytest.approx(2 / 6)


def test_missing_cells(tmp_path: Path) -> None:
    text = (
        "# fps: 30\n"
        "a.x,a.y,a.z,a.rx,a.ry,a.rz,b.x,b.y,b.z\n"
        ",,,,,,1,2,3\n"  # a missing entirely (and an empty first cell)
        "1,2,3,0,0,0,nan,NaN,nan\n"  # b missing as nan
        "1,,3,0,,0,1,2,3\n"  # partial position and orientation of a
        "1,2,3,0,0,0,1,2,\n"  # empty last cell
    )
    m = read_sensor_csv(write(tmp_path, text))
    a, b = m.point("a"), m.point("b")
    np.testing.assert_array_equal(np.isnan(a[:, 0]), [True, False, True, False])
    np.testing.assert_array_equal(np.isnan(b).all(axis=1), [False, True, False, True])
    assert m.orientations is not None
    np.testing.assert_array_equal(np.isnan(m.orientations[:, 0, 3]), [True, False, True, False])
    r = m.report
    assert r is not None
    assert r.missing_share == {"a": 0.5, "b": 0.5}
    assert r.extra["orientation_missing_share"] == {"a": 0.5}
    assert any("only some of x, y, z" in w for w in r.warnings)
    assert any("only some of rx, ry, rz" in w for w in r.warnings)


def test_crlf_bom_comments_blank_lines_and_trailing_commas(tmp_path: Path) -> None:
    text = (
        "\ufeff# a comment without a colon\r\n"
        "# FPS: 60\r\n"
        "# subject: Kaho\r\n"
        "\r\n"
        "Frame,A.X,A.Y,A.Z,\r\n"
        "0,1,2,3,\r\n"
        "   \r\n"
        "# a comment between rows\r\n"
        "1,1.5,2.5,3.5, # a trailing comment\r\n"
        " 2 , 2e0 , 3 , 4 ,\r\n"
    )
    m = read_sensor_csv(write(tmp_path, text))
    assert m.names == ("A",) and m.fps == 60.0 and m.n_frames == 3
    np.testing.assert_allclose(m.point("A")[:, 0], [1, 1.5, 2])
    assert m.metadata["subject"] == "Kaho"


def test_unknown_key_close_to_a_known_one_warns(tmp_path: Path) -> None:
    m = read_sensor_csv(write(tmp_path, "# fps: 30\n# unit: cm\na.x,a.y,a.z\n1,2,3\n"))
    assert m.report is not None and any("'units'" in w for w in m.report.warnings)
    assert m.report.source_units == "m"


@pytest.mark.parametrize(
    ("key", "meant"),
    [("fsp", "fps"), ("FPS ", None), ("uints", "units"), ("eular_order", "euler_order")],
)
def test_a_slipped_header_key_warns_with_the_key_meant(
    tmp_path: Path, key: str, meant: str | None
) -> None:
    # "fsp" (two letters swapped) scored 0.67 by difflib and gave no warning at all
    m = read_sensor_csv(write(tmp_path, f"# {key}: 30\nframe,a.x,a.y,a.z\n1,2,3,4\n"), fps=30)
    assert m.report is not None
    said = [w for w in m.report.warnings if "is not known" in w]
    if meant is None:  # the key itself, in any case and with spaces: no warning
        assert said == []
    else:
        assert said == [f"header key {key!r} is not known; did you mean {meant!r}?"], said


def test_a_slipped_fps_line_is_named_when_there_is_no_rate(tmp_path: Path) -> None:
    bad = write(tmp_path, "# fsp: 30\nframe,a.x,a.y,a.z\n1,2,3,4\n")
    with pytest.raises(MotionFormatError, match=r"no frame rate.*'fsp' is not known; did you"):
        read_sensor_csv(bad)


def test_many_rows_are_parsed_vectorised(tmp_path: Path) -> None:
    n = 20_000
    rng = np.random.default_rng(0)
    data = rng.normal(size=(n, 6 * 15))
    header = ",".join(f"s{i}.{a}" for i in range(15) for a in ("x", "y", "z", "rx", "ry", "rz"))
    body = "\n".join(",".join(f"{v:.4f}" for v in row) for row in data)
    m = read_sensor_csv(write(tmp_path, f"# fps: 30\n{header}\n{body}\n"))
    assert m.n_frames == n and m.n_points == 15
    np.testing.assert_allclose(m.positions[:, 3], data[:, 18:21], atol=1e-4)


# --- bad input -----------------------------------------------------------------------------

BAD = [
    ("", "", "empty file"),
    ("  \n\n", "", "empty file"),
    ("# fps: 30\n# only comments\n", "line 2", "no header row"),
    ("# fps: 30\n1,2,3\n4,5,6\n", "line 2", "no header row"),
    ("# fps: 30\na.x;a.y;a.z\n1;2;3\n", "line 2", "semicolons"),
    ("# fps: 30\na.x\ta.y\ta.z\n1\t2\t3\n", "line 2", "tabs"),
    ("# fps: 30\na.x,a.y,a.w\n1,2,3\n", "line 2, column 3", "axis x, y, z"),
    ("# fps: 30\nframe,a,a.y,a.z\n1,2,3,4\n", "line 2, column 2", "'<sensor>.<axis>'"),
    ("# fps: 30\na.x,,a.z\n1,2,3\n", "line 2, column 2", "empty column name"),
    ("# fps: 30\na.x,a.z\n1,2\n", "line 2", "lacks column(s) a.y"),
    ("# fps: 30\na.x,a.y,a.z,a.rx\n1,2,3,4\n", "line 2", "all three angles or none"),
    ("# fps: 30\na.x,a.y,a.z,a.X\n1,2,3,4\n", "line 2, column 4", "repeats column 1"),
    ("# fps: 30\nframe,time\n1,2\n", "line 2", "no sensor columns"),
    ("# fps: 30\na.x,a.y,a.z\n1,2,3\n4,5\n", "line 4", "row has 2 values"),
    ("# fps: 30\na.x,a.y,a.z\n1,2,3,4\n", "line 3", "4 values"),
    ("# fps: 30\na.x,a.y,a.z\n1,2,3\n\n4,abc,6\n", "line 5, column 2", "a.y: expected a number"),
    ("# fps: 30\na.x,a.y,a.z\n1,2,3\n4,inf,6\n", "line 4, column 2", "finite"),
    ("# fps: 30\na.x,a.y,a.z\n", "line 2", "no data rows"),
    ("# fps: 30\na.x,a.y,a.z\n# nothing\n\n", "line 2", "no data rows"),
    ("time,a.x,a.y,a.z\n0,1,2,3\n0.1,1,2,3\n0.1,1,2,3\n", "line 4, column 1", "time must increase"),
    ("time,a.x,a.y,a.z\n0,1,2,3\n,1,2,3\n", "line 3, column 1", "time is required"),
    (
        "# fps: 30\nframe,a.x,a.y,a.z\n0,1,2,3\n2,1,2,3\n1,1,2,3\n",
        "line 5, column 1",
        "must increase",
    ),
    ("# fps: 30\nframe,a.x,a.y,a.z\n0,1,2,3\n1.5,1,2,3\n", "line 4, column 1", "whole number"),
    (
        "# fps: 30\nframe,a.x,a.y,a.z\n0,1,2,3\n99999999,1,2,3\n",
        "line 4, column 1",
        "too large a gap",
    ),
    ("a.x,a.y,a.z\n1,2,3\n", "line 1", "no frame rate"),
    ("time,a.x,a.y,a.z\n0,1,2,3\n", "line 1", "with at least two rows"),
    ("# fps: fast\na.x,a.y,a.z\n1,2,3\n", "line 1", "fps: expected a number"),
    ("# fps: -3\na.x,a.y,a.z\n1,2,3\n", "line 1", "positive"),
    ("# fps: 30\n# fps: 60\na.x,a.y,a.z\n1,2,3\n", "line 2", "given twice"),
    ("# fps: 30\n# units: furlong\na.x,a.y,a.z\n1,2,3\n", "line 2", "unknown length unit"),
    ("# fps: 30\n# angle: grad\na.x,a.y,a.z\n1,2,3\n", "line 2", "deg or rad"),
    ("# fps: 30\n# euler_order: XYX\na.x,a.y,a.z\n1,2,3\n", "line 2", "permutation of XYZ"),
    ("# fps: 30\n# euler_order: XyZ\na.x,a.y,a.z\n1,2,3\n", "line 2", "permutation of XYZ"),
    ("# fps: 30\n# up: X\na.x,a.y,a.z\n1,2,3\n", "line 2", "up: expected Y or Z"),
    ("# fps: 30\na.x,a.y,a.z,\n1,2,3,4\n", "line 3, column 4", "unnamed column"),
]


@pytest.mark.parametrize(("text", "where", "match"), BAD)
def test_bad_input(tmp_path: Path, text: str, where: str, match: str) -> None:
    with pytest.raises(MotionFormatError) as exc:
        read_sensor_csv(write(tmp_path, text, "bad.csv"))
    err = exc.value
    assert err.file == "bad.csv"
    assert err.where == where, str(err)
    assert match in err.message, str(err)
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    "text",
    [
        # found by fuzzing: a header row of 1,000 characters was echoed whole in the message
        "# fps: 30\n" + "1 2 3 " * 200 + "x,a.x,a.y,a.z\n1,2,3,4\n",
        "# fps: 30\n" + "s" * 1000 + ".x," + "s" * 1000 + ".rx\n1,2\n",
        "# fps: " + "9 " * 600 + "\na.x,a.y,a.z\n1,2,3\n",
        "# fps: 30\n# units: " + "furlong" * 100 + "\na.x,a.y,a.z\n1,2,3\n",
    ],
)
def test_a_long_bad_value_is_quoted_in_part(tmp_path: Path, text: str) -> None:
    with pytest.raises(MotionFormatError) as exc:
        read_sensor_csv(write(tmp_path, text, "bad.csv"))
    assert len(str(exc.value)) < 300, str(exc.value)


def test_not_utf8(tmp_path: Path) -> None:
    p = tmp_path / "latin.csv"
    p.write_bytes(b"# fps: 30\n# subject: J\xe9r\xf4me\na.x,a.y,a.z\n1,2,3\n")
    with pytest.raises(MotionFormatError, match="line 2: not UTF-8"):
        read_sensor_csv(p)


def test_binary_garbage(tmp_path: Path) -> None:
    p = tmp_path / "garbage.csv"
    p.write_bytes(np.random.default_rng(3).integers(0, 256, 4000, dtype=np.uint8).tobytes())
    with pytest.raises(MotionFormatError):
        read_sensor_csv(p)


def test_missing_file_and_name(tmp_path: Path) -> None:
    with pytest.raises(MotionFormatError, match="cannot read file"):
        read_sensor_csv(tmp_path / "nope.csv")
    with pytest.raises(MotionFormatError) as exc:
        read_sensor_csv(write(tmp_path, ""), name="upload.csv")
    assert exc.value.file == "upload.csv"


def test_bad_up_axis_override(tmp_path: Path) -> None:
    with pytest.raises(MotionFormatError, match="up axis must be Y or Z"):
        read_sensor_csv(write(tmp_path, SIMPLE), up_axis="W")


@settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(
        st.tuples(st.integers(0, len(SIMPLE) - 1), st.sampled_from(list(",.#\n\r :-e0x9 "))),
        max_size=6,
    ),
    cut=st.integers(0, len(SIMPLE)),
)
def test_mangled_files_raise_only_format_errors(
    tmp_path: Path, edits: list[tuple[int, str]], cut: int
) -> None:
    chars = list(SIMPLE[:cut])
    for i, c in edits:
        if i < len(chars):
            chars[i] = c
    p = write(tmp_path, "".join(chars), "m.csv")
    try:
        m = read_sensor_csv(p)
    except MotionFormatError as exc:
        assert exc.file == "m.csv" and "\n" not in str(exc)
    else:
        assert m.n_frames >= 1 and m.positions.shape[2] == 3
