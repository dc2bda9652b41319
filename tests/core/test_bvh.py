"""The BVH reader: against bvhio on real files, and every kind of bad input."""

from __future__ import annotations

import numpy as np
import pytest

from buyofu.errors import MotionFormatError
from buyofu.readers.bvh import parse_bvh, read_bvh
from tests.core.conftest import needs_shared

SIMPLE = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    JOINT RightHand
    {
      OFFSET -20 0 0
      CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET -5 0 0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 90 0 0 0 0 0 0 0 -20 0 0 0 0 0
1 90 0 10 0 0 0 0 30 -20 0 0 0 0 0
2 90 0 20 0 0 0 0 60 -20 0 0 0 0 0
"""


def test_it_matches_bvhio_on_the_cmu_take():
    bvhio = pytest.importorskip("bvhio")
    path = needs_shared("cmu", "86_01.bvh")
    motion = read_bvh(path)
    root = bvhio.readAsHierarchy(str(path))
    for frame in (0, 1234, motion.n_frames - 1):
        root.loadPose(frame)
        for joint, _, _ in root.layout():
            theirs = np.array(joint.PositionWorld, dtype=np.float64)
            ours = motion.point(joint.Name)[frame].astype(np.float64) / 0.01  # back to cm
            np.testing.assert_allclose(
                ours, theirs, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(theirs).max())
            )


def test_it_reads_fps_units_and_orders():
    motion = read_bvh(needs_shared("cmu", "86_01.bvh"))
    assert motion.fps == 120.0
    assert motion.n_frames == 4579
    rep = motion.report
    assert rep.source_units == "cm" and rep.scale_to_metres == 0.01
    assert rep.rotation_orders["root"] == "ZYX"
    assert not rep.mixed_rotation_orders
    # metres: a person's hips are about a metre above the floor
    assert 0.5 < float(np.nanmedian(motion.point("root")[:, 1])) < 1.5


def test_it_handles_mixed_orders_six_channel_joints_and_end_sites():
    motion = parse_bvh(SIMPLE.encode(), "simple.bvh", units="cm")
    rep = motion.report
    assert rep.mixed_rotation_orders
    assert rep.rotation_orders == {"Hips": "ZXY", "Spine": "XYZ", "RightHand": "ZYX"}
    assert motion.is_end_site.tolist() == [False, False, False, True]
    # the 6-channel RightHand: its position channel (-20 cm in x) replaces the offset
    np.testing.assert_allclose(motion.point("RightHand")[0], [-0.2, 1.0, 0.0], atol=1e-6)
    # frame 1: Hips turned 10 degrees about Z, Spine 30 more; computed by hand
    c40, s40, c10, s10 = (
        np.cos(np.radians(40)),
        np.sin(np.radians(40)),
        np.cos(np.radians(10)),
        np.sin(np.radians(10)),
    )
    hand = np.array([1 - 10 * s10 - 20 * c40, 90 + 10 * c10 - 20 * s40, 0.0])
    end = hand + np.array([-5 * c40, -5 * s40, 0.0])
    np.testing.assert_allclose(motion.positions[1, 2] / 0.01, hand, atol=1e-4)
    np.testing.assert_allclose(motion.positions[1, 3] / 0.01, end, atol=1e-4)


def test_crlf_tabs_and_scientific_notation_read_the_same():
    plain = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    odd = SIMPLE.replace("\n", "\r\n").replace(" ", "\t").replace("90", "9.0e1")
    other = parse_bvh(odd.encode(), "b.bvh", units="cm")
    np.testing.assert_array_equal(plain.positions, other.positions)


@pytest.mark.parametrize("layout", ["plain", "tabs"])
def test_rows_beyond_the_declared_frames_are_said_in_the_report(layout):
    # 'Frames: 2' over three rows: the third was dropped without a word before (fewer
    # rows than declared is an error, more is now a warning naming what was left out)
    text = SIMPLE.replace("Frames: 3", "Frames: 2")
    assert text != SIMPLE
    if layout == "tabs":
        text = text.replace(" ", "\t")  # not the plain layout: the loadtxt path
    motion = parse_bvh(text.encode(), "more.bvh", units="cm")
    assert motion.n_frames == 2
    assert motion.report is not None and motion.report.extra["motion_parser"] == (
        "pyarrow" if layout == "plain" else "loadtxt"
    )
    said = [w for w in motion.report.warnings if "'Frames:' declares" in w]
    assert len(said) == 1 and "1 more" in said[0], motion.report.warnings
    # trailing blank lines are not more frames
    clean = parse_bvh((SIMPLE + "\n\n  \n").encode(), "blank.bvh", units="cm")
    assert clean.report is not None
    assert not [w for w in clean.report.warnings if "'Frames:' declares" in w]


def test_a_byte_order_mark_is_read_past():
    # Windows tools may start a UTF-8 file with a byte order mark (EF BB BF); before, the
    # first token was '\ufeffHIERARCHY' and the file was refused
    plain = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    marked = parse_bvh(b"\xef\xbb\xbf" + SIMPLE.encode(), "b.bvh", units="cm")
    np.testing.assert_array_equal(plain.positions, marked.positions)
    assert marked.report is not None and marked.report.n_frames == plain.report.n_frames


def test_a_joint_name_used_twice_is_refused_with_both_lines():
    # the part map finds joints by name: with two 'Spine' joints one of them would be
    # analysed as the other without a word (a renamed left hand gave the right arm's
    # boundaries)
    text = SIMPLE.replace("JOINT RightHand", "JOINT Spine")
    with pytest.raises(MotionFormatError, match="'Spine' is used twice") as err:
        parse_bvh(text.encode(), "twice.bvh", units="cm")
    assert err.value.where.startswith("line ")
    assert "line " in str(err.value).split(": ", 2)[2]


def test_both_motion_parsers_give_the_same_numbers(shared_data):
    from buyofu.readers.bvh import _parse_fast, _parse_loadtxt, parse_hierarchy

    data = (shared_data / "cmu" / "86_01.bvh").read_bytes()
    h = parse_hierarchy(data, "86_01.bvh")
    body = data[h.motion_offset :]
    n_channels = sum(len(j.channels) for j in h.joints)
    got = _parse_fast(data, h, n_channels)
    assert got is not None and got[1] == h.n_frames
    fast = got[0]
    slow = _parse_loadtxt(body, h, n_channels, "86_01.bvh")
    assert fast is not None and fast.shape == (n_channels, h.n_frames)
    np.testing.assert_array_equal(fast, slow)  # CMU writes 6 decimals: no double-rounding case


@pytest.mark.parametrize(
    ("change", "parser"),
    [
        (lambda t: t, "pyarrow"),
        (lambda t: t.replace("\n", "\r\n"), "pyarrow"),
        (lambda t: t + "\n\n\n", "pyarrow"),  # blank lines after the last frame
        (lambda t: t.replace(" 0 0\n", " 0 0 \n"), "loadtxt"),  # trailing spaces
        (lambda t: t.replace("90 0", "90  0"), "loadtxt"),  # two spaces
        (lambda t: t.replace("2 90 0 20", "2\t90 0 20"), "loadtxt"),  # a tab on a later line
    ],
)
def test_any_whitespace_reads_the_same(change, parser):
    plain = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    other = parse_bvh(change(SIMPLE).encode(), "b.bvh", units="cm")
    np.testing.assert_array_equal(plain.positions, other.positions)
    assert other.report.extra["motion_parser"] == parser


def test_a_bad_number_deep_in_a_real_file_is_located(shared_data):
    data = (shared_data / "cmu" / "86_01.bvh").read_bytes()
    lines = data.split(b"\n")
    motion_at = next(i for i, line in enumerate(lines) if line.startswith(b"Frame Time"))
    k = motion_at + 3001  # frame 3000, file line k + 1
    values = lines[k].split(b" ")
    values[7] = b"1.2.3"
    lines[k] = b" ".join(values)
    err = _bad(b"\n".join(lines))
    assert err.where == f"line {k + 1}"
    assert "value 8 of frame 3000" in err.message


def test_it_supports_several_roots():
    two = SIMPLE.replace(
        "MOTION",
        SIMPLE.split("MOTION")[0]
        .replace("HIERARCHY\n", "")
        .replace("Hips", "Prop")
        .replace("Spine", "PropSpine")
        .replace("RightHand", "PropTip")
        + "MOTION",
    )
    lines = two.split("\n")
    motion_at = lines.index("MOTION")
    for k in range(motion_at + 3, motion_at + 6):
        lines[k] = lines[k] + " " + lines[k]
    motion = parse_bvh("\n".join(lines).encode(), "two.bvh", units="cm")
    assert motion.parents.count(-1) == 2
    assert "2 ROOTs" in " ".join(motion.report.assumptions)


def _bad(text: str | bytes, **kwargs) -> MotionFormatError:
    data = text.encode() if isinstance(text, str) else text
    with pytest.raises(MotionFormatError) as info:
        parse_bvh(data, "bad.bvh", **kwargs)
    return info.value


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("", "", "empty"),
        ("\x00\x01\x02garbage\xff\xfe" * 10, "", "not a text file"),
        ("hello world\n", "line 1", "expected HIERARCHY"),
        (SIMPLE.split("MOTION")[0], "line", "no MOTION"),
        (SIMPLE.replace("Frames: 3", "Frames: 0"), "line", "0 frames"),
        (SIMPLE.replace("Frames: 3", "Frames: 30000000"), "line 27", "holds 3 frames"),
        (SIMPLE.replace("2 90 0 20", "2 90 0 nan"), "line 26", "finite"),
        (SIMPLE.replace("1 90 0 10", "1 90 zz 10"), "line 25", "expected a number, got 'zz'"),
        (SIMPLE.replace("1 90 0 10 0 0", "1 90 0 10 0"), "line 25", "expected 15 channels"),
        (SIMPLE.replace("CHANNELS 3 X", "CHANNELS 4 X"), "line 9", "declares 4"),
        (
            SIMPLE.replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Wrotation"),
            "line 5",
            "unknown channel",
        ),
        (SIMPLE.replace("Frame Time: 0.0333333", "Frame Time: 0"), "line", "positive"),
        (
            SIMPLE.replace("Frame Time: 0.0333333", "Frame Time: 1e-320"),
            "line",
            "10000 frames per second",
        ),
        # a rate the analysis cannot take: 200 frames of an hour each would be resampled
        # to 21.6 million frames at 30 fps (the reader took 4.3 GB before refusing)
        (SIMPLE.replace("Frame Time: 0.0333333", "Frame Time: 3600"), "line 23", "1 to 10000"),
        (SIMPLE.replace("Frame Time: 0.0333333", "Frame Time: 2"), "line 23", "got 2"),
        (SIMPLE.replace("Frame Time: 0.0333333", "Frame Time: nan"), "line", "finite"),
        (SIMPLE.replace("2 90 0 20", "2 90 0 1e39"), "line 26", "finite"),  # beyond float32
        (SIMPLE.replace("2 90 0 20", "2\t90 0 1e39"), "line 26", "finite"),  # the same, loadtxt
        # which joint is open, and where it opened (it said "an unclosed joint")
        (
            SIMPLE.rsplit("}", 1)[0].replace("MOTION", ""),
            "line",
            "1 '}' missing: the innermost block still open is joint 'Hips' (opened at line 2)",
        ),
        (
            SIMPLE.replace(
                "        OFFSET -5 0 0\n      }\n    }\n  }\n}", "        OFFSET -5 0 0\n"
            ),
            "line",
            "4 '}' missing: the innermost block still open is the End Site of 'RightHand'"
            " (opened at line 14)",
        ),
        # found by fuzzing: numbers finite as read, beyond float32 as a position
        (
            SIMPLE.replace("OFFSET 0 10 0", "OFFSET 0 1e308 0"),
            "line 6",
            "'Spine' is beyond the float32",
        ),
        (
            SIMPLE.replace("OFFSET 0 0 0", "OFFSET 0 1e308 0").replace(
                "OFFSET 0 10 0", "OFFSET 0 1e308 0"
            ),
            "line 2",
            "'Hips' is beyond the float32",
        ),
        (
            SIMPLE.replace("2 90 0 20 0 0 0 0 60 -20 0", "2 3e38 0 20 0 0 0 0 60 -20 3e38"),
            "line 26",
            "'RightHand' is beyond the float32",
        ),
    ],
)
def test_bad_input_gets_a_message_naming_the_place(text, where, words):
    err = _bad(text)
    assert err.file == "bad.bvh"
    assert err.where.startswith(where)
    assert words in err.message


@pytest.mark.parametrize(
    "text",
    [
        # found by fuzzing: a mutated token of 30,000 characters was echoed whole
        SIMPLE.replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Y" + "y" * 2000),
        SIMPLE.replace("OFFSET 0 10 0", "OFFSET 0 " + "9" * 30_000 + " 0"),
        SIMPLE.replace("OFFSET 0 10 0", "OFFSET 0 1" + "x" * 3000 + " 0"),
        SIMPLE.replace("Frames: 3", "Frames: 3" + "0" * 5000 + "x"),
    ],
)
def test_a_long_bad_token_is_quoted_in_part(text):
    assert len(str(_bad(text))) < 200


def test_a_truncated_real_file_names_the_missing_frames(tmp_path, shared_data):
    data = (shared_data / "cmu" / "86_01.bvh").read_bytes()
    cut = data[: len(data) // 2]
    cut = cut[: cut.rfind(b"\n")]  # whole lines only: frames are missing, not cut
    err = _bad(cut)
    assert "'Frames: 4579' declared" in err.message


def test_a_joint_subset_is_the_named_joints_and_their_ancestors_with_the_same_numbers():
    path = needs_shared("cmu", "86_01.bvh")
    full = read_bvh(path)
    seen = []

    def points(skeleton):
        seen.append(skeleton)
        return {"rhand", "lfoot"}

    part = read_bvh(path, points=points)
    (sk,) = seen
    assert sk.n_frames == 0 and sk.names == full.names and sk.parents == full.parents
    chain = []
    for name in ("rhand", "lfoot"):
        k = full.index(name)
        while k >= 0:
            chain.append(k)
            k = full.parents[k]
    kept = sorted(set(chain))
    assert part.names == tuple(full.names[k] for k in kept)
    assert "rthumb" not in part.names and "rhand_end" not in part.names
    for i, k in enumerate(kept):  # parents remapped into the subset
        p = full.parents[k]
        assert part.parents[i] == (-1 if p < 0 else kept.index(p))
    np.testing.assert_array_equal(part.positions, full.positions[:, kept])
    np.testing.assert_array_equal(part.orientations, full.orientations[:, kept])
    assert part.report.n_points == full.n_points  # the report describes the whole file


def test_a_joint_subset_reads_only_its_channels_as_numbers():
    # Only the kept joints' channels are converted (Arrow still splits every row into
    # its fields): a bad number in a channel of a joint not kept goes unseen, one in a
    # kept joint's channel is named by its place in the whole row, and a row of the
    # wrong length is refused as in a full read.
    spine_only = {"Spine"}  # Hips and Spine: channels 1-9 of 15
    bad_hand = SIMPLE.replace("1 90 0 10 0 0 0 0 30 -20", "1 90 0 10 0 0 0 0 30 oops")
    with pytest.raises(MotionFormatError):
        parse_bvh(bad_hand.encode(), "a.bvh", units="cm")
    part = parse_bvh(bad_hand.encode(), "a.bvh", units="cm", points=lambda sk: spine_only)
    full = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    assert part.names == ("Hips", "Spine") and part.report.extra["motion_parser"] == "pyarrow"
    assert part.report.extra["n_channels"] == 15
    np.testing.assert_array_equal(part.positions, full.positions[:, :2])
    np.testing.assert_array_equal(part.orientations, full.orientations[:, :2])
    bad_spine = SIMPLE.replace("1 90 0 10 0 0 0 0 30", "1 90 0 10 0 0 0 nan 30")
    err = _bad(bad_spine.encode(), points=lambda sk: spine_only)
    assert err.where == "line 25" and "value 8 of frame 1 is nan" in err.message
    short = SIMPLE.replace("1 90 0 10 0 0 0 0 30 -20 0 0 0 0 0", "1 90 0 10 0 0 0 0 30 -20 0 0")
    err = _bad(short.encode(), points=lambda sk: spine_only)
    assert err.where == "line 25" and "12 values" in err.message


@pytest.mark.parametrize("seconds", [12, 2048 / 120])  # 2048 frames: rows 8 KiB long, padded
def test_a_full_read_is_frame_major_and_a_subset_the_same_numbers(seconds):
    # The kinematics write joint-major buffers: a full read (stored by the service)
    # is copied frame-major, C-contiguous; a subset read (the CLI's) keeps views
    from buyofu.synthetic import bvh_text, generate

    text = bvh_text(generate(seconds=seconds, fps=120, seed=1))
    full = parse_bvh(text, "a.bvh", units="cm")
    assert full.positions.flags.c_contiguous and full.orientations.flags.c_contiguous
    part = parse_bvh(text, "a.bvh", units="cm", points=lambda sk: {"rhand", "lfoot"})
    kept = [full.names.index(n) for n in part.names]
    assert len(kept) < full.n_points and part.n_frames == full.n_frames == round(seconds * 120)
    np.testing.assert_array_equal(part.positions, full.positions[:, kept])
    np.testing.assert_array_equal(part.orientations, full.orientations[:, kept])


def test_a_subset_naming_no_joint_reads_every_joint():
    full = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    part = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm", points=lambda sk: {"nothing"})
    assert part.names == full.names
    np.testing.assert_array_equal(part.positions, full.positions)


def _same_motion(a, b):
    assert a.names == b.names and a.parents == b.parents
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.orientations, b.orientations)
    assert a.report.to_dict() == b.report.to_dict()


@pytest.mark.parametrize("name", ["take.bvh", "take [1] *?.bvh"])  # a path with glob characters
def test_a_mapped_file_reads_as_its_bytes(tmp_path, name):
    # read_bvh maps the file and lets Arrow read the motion block from the mapping (no
    # copy of the file in Python's memory); parse_bvh parses bytes. The same motion.
    from buyofu.synthetic import bvh_text, generate

    path = tmp_path / name
    path.write_bytes(bvh_text(generate(seconds=20, fps=120, seed=2)))
    mapped = read_bvh(path, units="cm")
    assert mapped.report.extra["motion_parser"] == "pyarrow"
    _same_motion(mapped, parse_bvh(path.read_bytes(), name, units="cm"))


def test_a_mapped_real_file_reads_as_its_bytes(shared_data):
    path = shared_data / "cmu" / "86_01.bvh"
    _same_motion(read_bvh(path), parse_bvh(path.read_bytes(), "86_01.bvh"))


def test_a_mapped_file_in_another_layout_and_an_empty_one(tmp_path):
    odd = tmp_path / "odd.bvh"
    odd.write_text(SIMPLE.replace("90 0", "90  0"))  # two spaces: loadtxt, from the map
    got = read_bvh(odd, units="cm")
    assert got.report.extra["motion_parser"] == "loadtxt"
    _same_motion(got, parse_bvh(odd.read_bytes(), "odd.bvh", units="cm"))
    empty = tmp_path / "empty.bvh"
    empty.write_bytes(b"")  # cannot be mapped: read
    with pytest.raises(MotionFormatError, match="empty file"):
        read_bvh(empty)


@pytest.mark.parametrize("chunk", [2, 7, 1000, 1439])
def test_the_chunk_size_does_not_change_the_numbers(monkeypatch, chunk):
    # Frames go through the kinematics in chunks and are written into the frame-major
    # motion one component at a time: any chunk size gives the same numbers (1439: a
    # last chunk of one frame, which numpy would compute by another path, is joined to
    # the chunk before it).
    from buyofu.readers import bvh
    from buyofu.synthetic import bvh_text, generate

    text = bvh_text(generate(seconds=12, fps=120, seed=0))  # 1440 frames
    whole = parse_bvh(text, "a.bvh", units="cm")
    assert whole.n_frames == 1440 and bvh._chunks(1440) == [(0, 1440)]
    monkeypatch.setattr(bvh, "CHUNK_FRAMES", chunk)
    _same_motion(parse_bvh(text, "a.bvh", units="cm"), whole)
    part = parse_bvh(text, "a.bvh", units="cm", points=lambda sk: {sk.names[-1]})
    kept = [whole.names.index(n) for n in part.names]
    np.testing.assert_array_equal(part.positions, whole.positions[:, kept])
    np.testing.assert_array_equal(part.orientations, whole.orientations[:, kept])


def test_large_finite_numbers_whose_sum_overflows_are_read():
    # The block is checked for NaN and inf by its sum first; a sum that overflows on
    # finite numbers is looked at value by value, and nothing is refused.
    text = SIMPLE.replace("1 90 0 10 0 0 0 0 30", "1 3e38 3e38 10 0 0 3e38 0 30")
    m = parse_bvh(text.encode(), "big.bvh", units="cm")
    assert np.isfinite(m.orientations).all()
    err = _bad(text.replace("2 90 0 20", "2 90 inf 20").encode())
    assert "expected a finite number" in err.message and err.where.startswith("line")


def test_in_chunks_the_first_overflowing_frame_is_named(monkeypatch):
    from buyofu.readers import bvh

    head, _ = SIMPLE.split("Frame Time: 0.0333333\n")
    row = "0 90 0 0 0 0 0 0 0 -20 0 0 0 0 0"
    rows = [row.replace("0 90 0 0", f"0 90 0 {i % 50}", 1) for i in range(2000)]
    text = head.replace("Frames: 3", "Frames: 2000") + "Frame Time: 0.0333333\n"
    good = (text + "\n".join(rows) + "\n").encode()
    whole = parse_bvh(good, "a.bvh", units="m")
    monkeypatch.setattr(bvh, "CHUNK_FRAMES", 100)
    _same_motion(parse_bvh(good, "a.bvh", units="m"), whole)
    # two frames whose positions overflow float32, in different chunks: the first named
    for i in (1500, 300):
        rows[i] = "3e38 90 0 0 0 0 0 0 0 3e38 0 0 0 0 0"
    err = _bad((text + "\n".join(rows) + "\n").encode())
    assert err.where == "line 324" and "frame 300: the position of 'RightHand'" in err.message


@pytest.mark.parametrize(
    ("change", "parser"),
    [
        # more frames than 'Frames:' declares: the declared ones are read, by either parser
        (lambda t: t + "3 90 0 30 0 0 0 0 90 -20 0 0 0 0 0\n", "pyarrow"),
        (lambda t: t + "trailing words after the frames\n", "loadtxt"),
        (lambda t: t.replace("2 90 0 20", "2e0 9e1 0 2.0e+1"), "pyarrow"),  # exponents
        (lambda t: t.replace("2 90 0 20", "+2 90 -0 20"), None),  # a sign: either parser
    ],
)
def test_the_fast_parser_reads_what_loadtxt_reads(tmp_path, change, parser):
    # Arrow reads the plain layout; whatever it does not take goes to loadtxt, and the
    # numbers are the same either way, from bytes and from a mapped file.
    plain = parse_bvh(SIMPLE.encode(), "a.bvh", units="cm")
    path = tmp_path / "b.bvh"
    path.write_text(change(SIMPLE))
    for other in (parse_bvh(path.read_bytes(), "b.bvh", units="cm"), read_bvh(path, units="cm")):
        assert other.n_frames == 3
        np.testing.assert_array_equal(plain.positions, other.positions)
        if parser is not None:
            assert other.report.extra["motion_parser"] == parser


def test_a_bad_number_in_a_mapped_file_is_located_and_the_map_closed(tmp_path):
    # Arrow fails on the block and lets go of the mapping; loadtxt's error names the line
    # (a view of the mapping still held would make closing it raise BufferError).
    path = tmp_path / "bad.bvh"
    path.write_text(SIMPLE.replace("2 90 0 20", "2 90 x 20"))
    with pytest.raises(MotionFormatError, match="line 26") as info:
        read_bvh(path)
    assert "'x'" in str(info.value)


def test_the_skeleton_given_to_points_has_the_motions_snapped_rate():
    # 'Frame Time: 0.0333333' is 30 fps: the skeleton a caller chooses its joints from
    # said 30.00003
    seen = []
    motion = parse_bvh(
        SIMPLE.encode(), "a.bvh", units="cm", points=lambda sk: seen.append(sk.fps) or set(sk.names)
    )
    assert motion.fps == 30.0 and seen == [30.0]


def test_a_view_of_the_map_still_held_after_the_parse_does_not_fail_the_read(tmp_path, monkeypatch):
    # Arrow's read-ahead may drop its view of the mapped file a moment after read_csv
    # returned; closing the map then raised BufferError (a 500 on an upload)
    import gc

    from buyofu.readers import bvh

    held = []
    real = bvh._parse_fast

    def keep_a_view(data, *args, **kwargs):
        held.append(memoryview(data))
        return real(data, *args, **kwargs)

    monkeypatch.setattr(bvh, "_parse_fast", keep_a_view)
    path = tmp_path / "a.bvh"
    path.write_text(SIMPLE)
    motion = read_bvh(path, units="cm")
    assert motion.n_frames == 3 and len(held) == 1
    held.clear()  # the view released: the map goes with it
    gc.collect()
