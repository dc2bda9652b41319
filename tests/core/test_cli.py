"""The buyofu command, run as a user runs it (a real subprocess)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from buyofu.segment import METHODS
from buyofu.synthetic import bvh_text, generate
from tests.core.conftest import needs_shared
from tests.core.test_c3d import write_c3d

BUYOFU = [sys.executable, "-m", "buyofu.cli"]


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*BUYOFU, *args],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **(env or {})},
    )


def imported_by(*args: str) -> set[str]:
    """Top-level and dotted module names the command imports (``python -X importtime``)."""
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "buyofu.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    names = set()
    for line in out.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            names.add(line.rsplit("|", 1)[1].strip())
    return names


@pytest.fixture(scope="module")
def demo_bvh(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("demo") / "demo.bvh"
    path.write_bytes(bvh_text(generate(seconds=12, fps=60, seed=5)))
    return path


def test_segment_json_has_the_documented_shape(demo_bvh):
    out = run("segment", str(demo_bvh), "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert set(doc) >= {"fps", "n_frames", "parts", "params", "ingest"}
    assert doc["fps"] == 60.0 and doc["n_frames"] == 720
    assert list(doc["parts"]) == ["HD", "BD", "RAM", "LAM", "LG"]
    ram = doc["parts"]["RAM"]
    assert ram["available"] is True
    assert ram["boundaries"] == sorted(ram["boundaries"])
    assert len(ram["cases"]) == len(ram["boundaries"])
    assert ram["primitives"][0][0] == 0 and ram["primitives"][-1][1] == 720
    assert doc["params"]["thr_d_s"] == pytest.approx(1 / 3)


@pytest.mark.parametrize("thr", ["-5", "nan", "301", "1e9"])
def test_a_thr_d_out_of_range_is_named_in_frames(demo_bvh, thr):
    # before: 1e9 was refused in the method's own unit, "thr_d_s must be between 0 and 10
    # seconds, got 33333333.3"
    out = run("segment", str(demo_bvh), f"--thr-d={thr}", "--part", "RAM")
    assert out.returncode == 2
    assert "--thr-d" in out.stderr and "from 0 to 300" in out.stderr
    assert "thr_d_s" not in out.stderr


def test_thr_d_is_given_in_frames_at_30_fps(demo_bvh):
    doc = json.loads(
        run("segment", str(demo_bvh), "--json", "--thr-d", "15", "--part", "RAM").stdout
    )
    assert doc["params"]["thr_d_s"] == pytest.approx(0.5)
    assert list(doc["parts"]) == ["RAM"]


def test_the_table_is_readable(demo_bvh):
    out = run("segment", str(demo_bvh))
    assert out.returncode == 0
    assert "RAM" in out.stdout and "720 frames at 60 fps" in out.stdout


def test_methods_are_listed():
    out = run("methods")
    assert out.returncode == 0 and out.stdout.startswith("yukawa2004")


def test_methods_prints_one_method_a_line_name_first_with_its_own_summary():
    lines = run("methods").stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(METHODS)
    for line in lines:
        name = line.split()[0]
        assert METHODS[name].summary in line  # the registry's summary is the method's


@pytest.mark.parametrize(
    "args", [["--help"], ["methods"], ["segment", "--help"], ["suggest", "--help"]]
)
def test_commands_without_a_capture_import_no_numerics(args):
    heavy = {
        m
        for m in imported_by(*args)
        if m.split(".")[0]
        in {"numpy", "scipy", "pywt", "pyarrow", "polars", "sklearn", "dtaidistance"}
    }
    assert heavy == set()


def test_a_yukawa2004_run_imports_no_scipy(demo_bvh):
    # SciPy's signal module alone costs ~0.7 s at start; the paper's method needs none of it
    scipy = {m for m in imported_by("segment", str(demo_bvh), "--json") if m.startswith("scipy")}
    assert scipy == set()


def test_a_yukawa2004_run_imports_no_masked_arrays_or_marker_maps(demo_bvh):
    # np.median imports numpy.ma (~10 ms); marker maps are for C3D files given --markers
    names = imported_by("segment", str(demo_bvh), "--json")
    assert {m for m in names if m == "numpy.ma" or m.startswith("numpy.ma.")} == set()
    assert "buyofu.readers.marker_maps" not in names


def test_the_text_shows_every_boundary_with_its_time_and_named_cases(demo_bvh):
    doc = json.loads(run("segment", str(demo_bvh), "--json").stdout)
    out = run("segment", str(demo_bvh), env={"COLUMNS": "72"})
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert max(len(line) for line in text.splitlines()) <= 72
    flat = " ".join(line.strip() for line in text.splitlines())  # undo the wrapping
    names = {1: "decel-to-constant", 2: "constant-to-accel", 3: "decel-to-accel"}
    names |= {4: "rotation-extremum"}
    for part, pr in doc["parts"].items():
        assert f"{part} (" in text
        assert len(pr["boundaries"]) > 8  # more than the old table's first eight
        for b, cases in zip(pr["boundaries"], pr["cases"], strict=True):
            entry = f"{b / doc['fps']:.3f} s ({b}) " + "+".join(names[c] for c in cases)
            assert entry in flat
    assert not re.search(r"\b\d+:\d+\b", text)  # no "frame:cases" digits run together


def test_the_text_shows_each_parts_notes_as_the_json_does(demo_bvh):
    # before: the notes (the body frame used, a gap not bridged) were in the JSON only
    args = ("segment", str(demo_bvh), "--method", "speedvalley2026")
    doc = json.loads(run(*args, "--json").stdout)
    notes = [n for pr in doc["parts"].values() for n in pr.get("notes") or []]
    assert any(n.startswith("body frame auto") for n in notes)
    out = run(*args, env={"COLUMNS": "72"})
    assert out.returncode == 0, out.stderr
    flat = " ".join(line.strip() for line in out.stdout.splitlines())
    for n in notes:
        assert f"note: {n}" in flat


def test_method_help_lists_the_choices():
    out = run("segment", "--help")
    assert out.returncode == 0
    assert "{yukawa2004,speedvalley2026}" in out.stdout.replace("\n", "").replace(" ", "")


def test_curves_without_json_is_an_error_not_ignored(demo_bvh):
    out = run("segment", str(demo_bvh), "--curves")  # it printed the table, no curves
    assert out.returncode == 2 and out.stdout == ""
    assert "--curves adds the curves to the JSON document: give --json too" in out.stderr
    assert run("segment", str(demo_bvh), "--curves", "--json").returncode == 0


@pytest.mark.parametrize("given", [["--up", "-Z"], ["--up=-Z"]])
def test_a_downward_up_axis_is_refused_with_its_reason(demo_bvh, given):
    out = run("segment", str(demo_bvh), *given)  # "--up -Z": "expected one argument"
    assert out.returncode == 2 and out.stdout == ""
    assert "-Z" in out.stderr and "a downward axis is not supported" in out.stderr, out.stderr
    assert "expected one argument" not in out.stderr


def test_the_units_help_lists_every_unit_the_readers_take():
    from buyofu.readers.units import scale_for

    out = " ".join(run("segment", "--help").stdout.split())  # as one line, however wrapped
    listed = out.split("override the detected length unit (", 1)[1].split(")", 1)[0]
    units = [u.strip() for u in listed.replace(" ", "").split(",")]
    assert units == ["m", "cm", "mm", "in", "ft"], units  # ft was taken but not listed
    assert all(scale_for(u, "x") > 0 for u in units)


def test_an_option_the_method_does_not_take_is_named_as_typed(demo_bvh):
    out = run("segment", str(demo_bvh), "--method", "speedvalley2026", "--thr-d", "10")
    assert out.returncode == 2
    assert "--thr-d" in out.stderr and "speedvalley2026" in out.stderr
    assert "thr_d_s" not in out.stderr  # the internal name
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_c3d_no_map_covers_says_which_parts_why_and_to_give_markers(tmp_path):
    rng = np.random.default_rng(3)
    labels = ["M01", "M02", "M03", "M04"]
    path = write_c3d(tmp_path / "odd.c3d", labels, 1000 + 50 * rng.normal(size=(60, 4, 3)))
    for args in ([], ["--json"]):
        out = run("segment", str(path), *args, env={"COLUMNS": "80"})
        assert out.returncode == 0, out.stderr
        # wrapped to the terminal (it was one line of some 900 characters)
        assert max(len(line) for line in out.stderr.splitlines()) <= 80
        note = " ".join(out.stderr.split())
        assert "odd.c3d" in note and "--markers" in note
        assert "parts HD, BD, RAM, LAM, LG are unavailable" in note
        assert "no shipped marker map covers its 4 marker labels (M01" in note
    doc = json.loads(out.stdout)  # the note is on stderr: stdout stays one JSON document
    assert all(not p["available"] for p in doc["parts"].values())


def test_a_c3d_whose_labels_give_some_parts_says_the_map_was_inferred(shared_data):
    # The DFKI labels name no side: the map read from them covers the torso only. The
    # note says so (not "the shipped marker map 'inferred'") and gives the hint once.
    out = run("segment", str(shared_data / "dfki" / "subject1_run1.c3d"))
    assert out.returncode == 0, out.stderr
    note = " ".join(out.stderr.split())
    assert "parts HD, RAM, LAM, LG are unavailable" in note
    assert "the map read from the labels covers only BD" in note
    assert "shipped marker map 'inferred'" not in note
    assert note.count("--markers") == 1 and "a side is never guessed" in note


def test_a_missing_part_is_an_error_only_when_asked_for(tmp_path, shared_data):
    c3d = shared_data / "dfki" / "subject1_run1.c3d"
    markers = shared_data / "dfki" / "markers.json"
    doc = json.loads(run("segment", str(c3d), "--markers", str(markers), "--json").stdout)
    assert doc["parts"]["RAM"]["available"] is True
    assert doc["parts"]["LAM"] == {"available": False, "reason": doc["parts"]["LAM"]["reason"]}
    out = run("segment", str(c3d), "--markers", str(markers), "--part", "LAM")
    assert out.returncode == 2 and "LAM" in out.stderr


@pytest.mark.parametrize("name", ["takes", "takes.bvh"])
def test_a_folder_is_named_as_a_folder(tmp_path, name):
    folder = tmp_path / name  # it said "unsupported file type '(no extension)'"
    folder.mkdir()
    for command in ("segment", "inspect"):
        out = run(command, str(folder))
        assert out.returncode == 2, out.stderr
        assert out.stderr.strip() == (
            f"buyofu: error: {name}: is a folder; expected a capture file (.amc, .bvh, .c3d, .csv)"
        )


@pytest.mark.parametrize(
    ("name", "content", "words"),
    [
        ("empty.bvh", b"", "empty"),
        ("garbage.bvh", bytes(range(256)) * 4, "binary"),
        ("zero.bvh", None, "0 frames"),
        ("nan.bvh", None, "finite"),
        ("declared.bvh", None, "declared"),
        ("take.xyz", b"hello", "unsupported file type"),
        ("garbage.c3d", b"\x00" * 700, "c3d"),
    ],
)
def test_malformed_files_exit_2_with_one_line(tmp_path, demo_bvh, name, content, words):
    text = demo_bvh.read_text()
    if name == "zero.bvh":
        content = text.replace("Frames: 720", "Frames: 0").encode()
    elif name == "nan.bvh":
        content = (
            text.replace("\n", "\nnan ", 1)[:0]
            or text.replace(
                text.split("\n")[-2], "nan " + " ".join(text.split("\n")[-2].split()[1:])
            ).encode()
        )
    elif name == "declared.bvh":
        content = text.replace("Frames: 720", "Frames: 999999999").encode()
    path = tmp_path / name
    path.write_bytes(content)
    out = run("segment", str(path))
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().split("\n")
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert name in lines[0] and words.lower() in lines[0].lower()


def test_evaluate_prints_the_paper_table(tmp_path, shared_data):
    truth = needs_shared("dfki", "subject1_run2.truth.json")
    c3d = shared_data / "dfki" / "subject1_run2.c3d"
    res = run(
        "segment",
        str(c3d),
        "--markers",
        str(shared_data / "dfki" / "markers.json"),
        "--part",
        "RAM",
        "--json",
    )
    result = tmp_path / "subject1_run2.json"
    result.write_text(res.stdout)
    out = run("evaluate", "--truth", str(truth), str(result), "--part", "RAM")
    assert out.returncode == 0, out.stderr
    assert "N_c" in out.stdout and "F1" in out.stdout
    # folders: the truth folder against a folder holding one result scores that one and
    # names the truth files without a result (it was an error naming the first of them)
    out = run("evaluate", "--truth", str(truth.parent), str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert [line.split()[0] for line in out.stdout.splitlines()[1:4]] == ["subject1_run2"] * 3
    n = len(list(truth.parent.glob("*.truth.json")))
    assert out.stderr.startswith(
        f"buyofu: note: {n - 1} of {n} truth files have no result and were not scored:"
        " subject1_run1.truth.json, subject1_run3.truth.json"
    ), out.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    out = run("evaluate", "--truth", str(truth.parent), str(empty))
    assert out.returncode == 2
    assert f"no result for any of the {n} truth files" in out.stderr
    assert "such as subject1_run1.json" in out.stderr


def test_evaluate_refuses_the_truth_of_another_take_and_says_what_it_scored(tmp_path, shared_data):
    # before: run 2's result scored against run 1's truth printed believable figures,
    # exit 0 (722 frames against 738); so did a result made with --fps 30 of a 60 fps
    # take, its frames mapped to the wrong times
    truth1 = needs_shared("dfki", "subject1_run1.truth.json")
    markers = str(shared_data / "dfki" / "markers.json")

    def result_of(take: str, name: str, *extra: str) -> Path:
        c3d = str(shared_data / "dfki" / f"{take}.c3d")
        path = tmp_path / name
        path.write_text(run("segment", c3d, "--markers", markers, *extra, "--json").stdout)
        return path

    other = result_of("subject1_run2", "subject1_run2.json")
    out = run("evaluate", "--truth", str(truth1), str(other))
    assert out.returncode == 2, out.stdout
    assert "subject1_run1.truth.json: n_frames" in out.stderr and "not the same take" in out.stderr
    at30 = result_of("subject1_run1", "at30.json", "--fps", "30")
    out = run("evaluate", "--truth", str(truth1), str(at30))
    assert out.returncode == 2 and "at 30 fps" in out.stderr
    # the same take: scored, and the table names the part: the result's only available
    # one (it said "union" for the right-arm map's result, RAM and four unavailable parts)
    good = result_of("subject1_run1", "subject1_run1.json")
    out = run("evaluate", "--truth", str(truth1), str(good))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[0].split()[:2] == ["recording", "part"]
    assert out.stdout.split("\n")[1].split()[:2] == ["subject1_run1", "RAM"]
    assert "(union:" not in out.stdout
    ram = run("evaluate", "--truth", str(truth1), str(good), "--part", "ram", "--json")
    assert json.loads(ram.stdout)[0]["part"] == "RAM"  # as segment --part, any case
    # a part the result does not have: the file, the part and what there is
    out = run("evaluate", "--truth", str(truth1), str(good), "--part", "LG")
    assert out.returncode == 2
    assert "subject1_run1.json: parts.LG: part LG is unavailable" in out.stderr
    assert "available: RAM" in out.stderr
    out = run("evaluate", "--truth", str(truth1), str(tmp_path / "none.json"))
    assert out.returncode == 2 and "none.json: result file not found" in out.stderr


@pytest.mark.parametrize("tol", ["-5", "nan", "inf", "1e9", "301"])
def test_evaluate_refuses_a_tolerance_that_means_nothing(tmp_path, tol):
    # before: -5 printed zeros, nan printed nan, 1e9 dropped every detection; exit 0
    truth = tmp_path / "t.truth.json"
    truth.write_text(json.dumps({"fps": 30, "n_frames": 100, "boundaries": [50]}))
    result = tmp_path / "t.json"
    result.write_text(
        json.dumps(
            {"fps": 30, "n_frames": 100, "parts": {"RAM": {"available": True, "boundaries": [50]}}}
        )
    )
    out = run("evaluate", "--truth", str(truth), str(result), f"--tolerance={tol}")
    assert out.returncode == 2, out.stdout
    assert "--tolerance" in out.stderr and "from 0 to 300" in out.stderr
    assert run("evaluate", "--truth", str(truth), str(result), "--tolerance=0").returncode == 0


def test_output_to_a_full_disk_is_an_error_naming_the_cause(demo_bvh):
    # before: "internal error (OSError): [Errno 28] ..."
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full on this system")
    with open("/dev/full", "w") as full:
        out = subprocess.run(
            [sys.executable, "-m", "buyofu.cli", "segment", str(demo_bvh), "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ),
            timeout=120,
        )
    assert out.returncode == 1
    assert "internal error" not in out.stderr and "No space left on device" in out.stderr
    assert "Traceback" not in out.stderr


def test_fps_overrides_the_frame_rate_of_an_amc(tmp_path):
    from tests.core.test_asf_amc import TINY_AMC, TINY_ASF

    (tmp_path / "tiny.asf").write_text(TINY_ASF)
    (tmp_path / "tiny.amc").write_text(TINY_AMC)
    amc, asf = str(tmp_path / "tiny.amc"), str(tmp_path / "tiny.asf")
    inspect = run("inspect", amc, "--asf", asf, "--fps", "60", "--json")
    assert inspect.returncode == 0, inspect.stderr
    report = json.loads(inspect.stdout)
    assert report["fps"] == 60.0 and report["extra"]["fps_source"] == "given"
    plain = run("inspect", amc, "--asf", asf)
    assert "120 fps assumed" in plain.stdout
    segment = run("segment", amc, "--asf", asf, "--fps", "60", "--json")
    assert segment.returncode == 0, segment.stderr
    assert json.loads(segment.stdout)["fps"] == 60.0
    bad = run("inspect", amc, "--asf", asf, "--fps", "-1")
    assert bad.returncode == 2 and "fps must be a positive number" in bad.stderr


def test_segment_json_equals_the_library_on_a_full_read(demo_bvh):
    # The CLI computes the kinematics of the part map's points and their ancestors only
    # (read_motion(points=...)); the result must be that of a read of every joint.
    from buyofu.cli import write_json
    from buyofu.readers import read_motion
    from buyofu.segment import segment

    out = run("segment", str(demo_bvh), "--json")
    assert out.returncode == 0, out.stderr
    full = read_motion(demo_bvh)
    assert full.n_points > len(json.loads(out.stdout)["part_map"]["roles"]) + 1
    buf = __import__("io").StringIO()
    write_json(segment(full).to_dict(), buf)
    assert out.stdout == buf.getvalue()


def test_write_json_is_compact_utf8_with_null_for_nan(tmp_path):
    # orjson writes the document: one line, UTF-8 (not \u escapes), NaN and inf as
    # null (json.dumps wrote the invalid NaN), to a text stream or to its byte buffer
    # after what was written to it as text
    import io

    from buyofu.cli import write_json

    doc = {"名前": "舞踊符", "v": [1.5, float("nan"), float("inf"), np.int64(2)], "n": None}
    text = io.StringIO()
    write_json(doc, text)
    assert text.getvalue() == '{"名前":"舞踊符","v":[1.5,null,null,2],"n":null}\n'
    raw = io.BytesIO()
    stream = io.TextIOWrapper(raw, encoding="utf-8")
    stream.write("first ")
    write_json(doc, stream)
    assert raw.getvalue() == ("first " + text.getvalue()).encode("utf-8")
    numbers = io.StringIO()
    write_json({"f": np.float64(0.25), "a": np.arange(2)}, numbers)
    assert numbers.getvalue() == '{"f":0.25,"a":[0,1]}\n'


def test_segment_in_process_leaves_the_cycle_collector_as_it_was(demo_bvh, capsys):
    # `segment` pauses Python's cycle collector for its one take (cheaper, the same
    # output) and puts it back; the command itself ends with os._exit (run()), so the
    # output above is checked through a real process in the other tests.
    import gc

    from buyofu.cli import main

    assert gc.isenabled()
    assert main(["segment", str(demo_bvh), "--json", "--part", "RAM"]) == 0
    assert gc.isenabled()
    assert json.loads(capsys.readouterr().out)["parts"]["RAM"]["available"]
    gc.disable()
    try:
        assert main(["segment", str(demo_bvh), "--json", "--part", "RAM"]) == 0
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_the_exit_status_holds_with_a_closed_stream_or_a_full_disk(demo_bvh):
    """``buyofu`` ends by ``os._exit`` after flushing its output: a stream the caller
    closed is no error, and an output that could not be written is (exit 1, said)."""
    cmd = " ".join([sys.executable, "-m", "buyofu.cli"])
    closed = subprocess.run(
        ["bash", "-c", f"{cmd} segment --json {demo_bvh} 2>&- >/dev/null; echo $?"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert closed.stdout.strip() == "0", closed.stderr
    shut = subprocess.run(
        ["bash", "-c", f"{cmd} methods >&-; echo $?"], capture_output=True, text=True, timeout=300
    )
    assert shut.stdout.strip() == "0", shut.stderr
    if Path("/dev/full").exists():
        full = subprocess.run(
            ["bash", "-c", f"{cmd} segment --json {demo_bvh} >/dev/full"],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert full.returncode != 0
        assert "Traceback" not in full.stderr and full.stderr.startswith("buyofu:")


def test_suggest_takes_the_part_in_any_case_as_segment_does(shared_data):
    # before: segment --part ram was taken and suggest --part ram refused
    needs_shared("dfki", "subject1_run1.truth.json")
    files = [str(shared_data / "dfki" / f"subject1_run{k}.c3d") for k in (1, 2)]
    markers = str(shared_data / "dfki" / "markers.json")
    args = ("suggest", *files, "--markers", markers, "--boundaries-from", "truth", "--json")
    out = run(*args, "--part", "ram")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["part"] == "RAM"
