"""Marker maps inferred from labels, and the shipped commercial marker sets.

The inference is checked on the label list of every shipped map (it must find the same
body points the map names), on the shared DFKI takes (whose arm markers carry no side,
so the arm parts stay unavailable with a reason naming the marker map and
``--markers``), and on synthetic marker takes with renamed markers, segmented on all
five parts.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from buyofu.body import PART_ROLES, PARTS
from buyofu.readers.c3d import read_c3d, read_c3d_markers
from buyofu.readers.marker_inference import infer_marker_map, read_label, tokens
from buyofu.readers.marker_maps import default_marker_maps, match_default_map
from buyofu.segment import segment
from buyofu.synthetic import demo_motion
from tests.core.conftest import needs_shared
from tests.core.test_c3d import write_c3d

SHIPPED = {m.name: m for m in default_marker_maps()}


# --- reading one label ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("label", "body", "side"),
    [
        ("Shoulder-L", "shoulder", "left"),
        ("Subject:Knee_R", "knee", "right"),
        ("LShoulderBack", "shoulder", "left"),
        ("WaistLFront", "waist", "left"),
        ("RKNE", "kne", "right"),
        ("left_ankle", "ankle", "left"),
        ("Right Wrist", "wrist", "right"),
        ("HeadFL", "head", None),
        ("Head-B", "head", None),
        ("Back top", "back", None),
        ("Q_LForefoot5", "forefoot5", "left"),
        ("Toe.Rt", "toe", "right"),
    ],
)
def test_it_reads_body_word_and_side(label: str, body: str, side: str | None) -> None:
    r = read_label(label)
    assert r.body == body
    assert r.side == side


def test_tokens_split_separators_case_and_prefix() -> None:
    assert tokens("Subject:LShoulderBack") == ["l", "shoulder", "back"]
    assert tokens("Hip-FR") == ["hip", "fr"]
    assert tokens("hand_top.2") == ["hand", "top", "2"]


def test_position_words_are_not_sides() -> None:
    # FL/FR/BL/BR on one segment: all head markers, all pelvis markers.
    inf = infer_marker_map(["Head-FL", "Head-FR", "Head-BL", "Head-BR", "Hip-FL", "Hip-BR"])
    assert inf.map.points["head"] == ("Head-FL", "Head-FR", "Head-BL", "Head-BR")
    assert inf.map.points["root"] == ("Hip-FL", "Hip-BR")


def test_left_right_beside_a_position_word_on_one_body_word_are_positions() -> None:
    labels = ["Hand top", "Hand right", "Hand left", "Elbow", "Shoulder"]
    inf = infer_marker_map(labels)
    assert not inf.map.points
    assert set(inf.unused) == set(labels)
    assert "names a position" in inf.unused["Hand right"]
    for part in ("RAM", "LAM"):
        why = inf.unavailable_parts[part]
        assert "'Hand top'" in why and "never guessed" in why
        assert "marker map" in why and "--markers" in why and "upload" in why


def test_a_side_given_beside_position_words_is_kept() -> None:
    inf = infer_marker_map(["LHandOut", "LHandIn", "RHandOut", "RHandIn", "RWristTop"])
    assert inf.map.points["left_hand"] == ("LHandOut", "LHandIn")
    assert inf.map.points["right_hand"] == ("RWristTop", "RHandOut", "RHandIn")


def test_a_right_arm_only_set_without_side_is_never_guessed() -> None:
    inf = infer_marker_map(["Shoulder", "Elbow", "Wrist", "Hand", "Sternum", "Pelvis"])
    assert set(inf.map.points) == {"chest", "root"}
    assert "RAM" in inf.unavailable_parts and "LAM" in inf.unavailable_parts
    assert "'Wrist'" in inf.unavailable_parts["RAM"]
    assert "--markers" in inf.unavailable_parts["RAM"]


def test_hand_falls_back_to_wrist_and_props_are_unused() -> None:
    inf = infer_marker_map(["Radius-R", "Ulna-R", "Stick1", "Fan tip", "Box back"])
    assert inf.map.points == {"right_hand": ("Radius-R", "Ulna-R")}
    rules = {a.marker: a.rule for a in inf.assignments}
    assert "the hand is the wrist" in rules["Radius-R"]
    assert set(inf.unused) == {"Stick1", "Fan tip", "Box back"}
    assert all("no body part" in why for why in inf.unused.values())


# --- the shipped marker sets --------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_every_shipped_set_matches_its_own_labels_with_any_prefix(name: str) -> None:
    m = SHIPPED[name]
    for prefix in ("", "Subject:", "Q_"):
        labels = [prefix + lab for lab in m.labels]
        r = match_default_map(labels, file="x.c3d")
        assert r is not None and r.map.name == name, prefix
        assert not r.dropped and not r.absent


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_inference_finds_each_shipped_sets_points(name: str) -> None:
    m = SHIPPED[name]
    inf = infer_marker_map(list(m.labels))
    for role, labels in m.points.items():
        if role == "neck":  # a shipped map's choice; the inference does not make one
            continue
        assert set(inf.map.points.get(role, ())) == set(labels), role
    parts = {p for p, roles in PART_ROLES.items() if any(r in m.points for r in roles)}
    assert parts == set(PARTS) - set(inf.unavailable_parts)


def test_shipped_commercial_sets_name_their_source() -> None:
    for name in ("qualisys_sports", "qualisys_animation", "optitrack_baseline"):
        assert SHIPPED[name].reference, name
        assert set(SHIPPED[name].points) >= {"root", "chest", "head", "right_hand", "left_foot"}


def test_optitrack_baseline_37_fits_the_baseline_map() -> None:
    m = SHIPPED["optitrack_baseline"]
    labels = [x for x in m.labels if x not in ("LHeel", "RHeel", "LToeTip", "RToeTip")]
    r = match_default_map(labels, file="x.c3d")
    assert r is not None and r.map.name == "optitrack_baseline"


# --- the shared DFKI takes --------------------------------------------------------------


def test_dfki_labels_keep_the_arms_unavailable_without_a_map() -> None:
    path = needs_shared("dfki", "subject1_run1.c3d")
    labels = read_c3d_markers(path).labels
    inf = infer_marker_map(labels)
    assert set(inf.map.points) == {"chest"}  # Back top/right/left: trunk markers
    assert {"Box back", "Box left", "Hand top", "Hand right", "Hand left"} <= set(inf.unused)
    res = segment(read_c3d(path))
    for part in ("RAM", "LAM"):
        pr = res.parts[part]
        assert not pr.available
        assert "Hand top" in pr.reason and "--markers" in pr.reason
        assert "marker map" in pr.reason
    assert res.ingest["extra"]["marker_map"]["source"] == "inferred"
    # With the take's own map the right arm is there.
    mapped = segment(read_c3d(path, markers=needs_shared("dfki", "markers.json")), parts=["RAM"])
    assert mapped.parts["RAM"].available


# --- synthetic takes with renamed markers ---------------------------------------------------

# The 27-marker dance set of issue 14 (Qualisys, lab's own names) and the joint of the
# synthetic skeleton each marker rides on, with an offset in metres (X left, Y up, Z fwd).
DANCE_27: list[tuple[str, str, tuple[float, float, float]]] = [
    ("Head-FL", "head", (0.05, 0.08, 0.08)),
    ("Head-FR", "head", (-0.05, 0.08, 0.08)),
    ("Head-B", "head", (0.0, 0.06, -0.09)),
    ("Breastbone", "thorax", (0.0, 0.0, 0.10)),
    ("Back-Top", "lowerneck", (0.0, -0.03, -0.08)),
    ("Shoulder-L", "lhumerus", (0.0, 0.04, 0.0)),
    ("Shoulder-R", "rhumerus", (0.0, 0.04, 0.0)),
    ("Elbow-L", "lradius", (0.02, 0.0, -0.02)),
    ("Elbow-R", "rradius", (-0.02, 0.0, -0.02)),
    ("Radius-L", "lwrist", (0.0, 0.02, 0.02)),
    ("Ulna-L", "lwrist", (0.0, -0.02, -0.02)),
    ("Radius-R", "rwrist", (0.0, 0.02, 0.02)),
    ("Ulna-R", "rwrist", (0.0, -0.02, -0.02)),
    ("Hip-FL", "root", (0.12, 0.05, 0.08)),
    ("Hip-FR", "root", (-0.12, 0.05, 0.08)),
    ("Hip-BL", "root", (0.07, 0.07, -0.09)),
    ("Hip-BR", "root", (-0.07, 0.07, -0.09)),
    ("Knee-L", "ltibia", (0.05, 0.0, 0.0)),
    ("Knee-R", "rtibia", (-0.05, 0.0, 0.0)),
    ("Ankle-L", "lfoot", (0.04, 0.0, 0.0)),
    ("Ankle-R", "rfoot", (-0.04, 0.0, 0.0)),
    ("Heel-L", "lfoot", (0.0, -0.04, -0.06)),
    ("Heel-R", "rfoot", (0.0, -0.04, -0.06)),
    ("Toe-L", "ltoes", (0.0, 0.0, 0.03)),
    ("Toe-R", "rtoes", (0.0, 0.0, 0.03)),
    ("Fan-Tip", "rhand", (-0.20, 0.10, 0.0)),  # a prop
    ("Fan-Base", "rhand", (-0.05, 0.0, 0.0)),  # a prop
]


def marker_take(
    tmp_path: Path, markers: list[tuple[str, str, tuple[float, float, float]]], seed: int = 3
) -> tuple[Path, dict[str, list[int]]]:
    """A C3D (mm, Y up) of markers riding on the synthetic skeleton's joints."""
    motion, truth = demo_motion(seconds=30, fps=60, seed=seed)
    cols = [motion.point(joint) + np.array(off) for _, joint, off in markers]
    pos = np.stack(cols, axis=1) * 1000.0
    path = write_c3d(
        tmp_path / "take.c3d", [m for m, _, _ in markers], pos, rate=60.0, y_screen="+Y"
    )
    return path, truth


def test_a_renamed_27_marker_dance_take_is_segmented_on_all_five_parts(tmp_path: Path) -> None:
    path, _ = marker_take(tmp_path, DANCE_27)
    motion = read_c3d(path)
    assert motion.report is not None
    info = motion.report.extra["marker_map"]
    assert info["source"] == "inferred"
    inference = info["inference"]
    assigned = {a["marker"]: a["role"] for a in inference["assignments"]}
    assert assigned["Head-B"] == "head" and assigned["Hip-FR"] == "root"
    assert assigned["Ulna-R"] == "right_hand" and assigned["Toe-L"] == "left_foot"
    assert {u["marker"] for u in inference["unused"]} == {"Fan-Tip", "Fan-Base"}
    assert inference["unavailable_parts"] == {}
    res = segment(motion)
    for part in PARTS:
        pr = res.parts[part]
        assert pr.available, (part, pr.reason)
        assert pr.boundaries, part
    # The right hand is the centroid of the two wrist markers (no hand markers).
    raw = read_c3d_markers(path)
    cols = [raw.labels.index("Radius-R"), raw.labels.index("Ulna-R")]
    expect = raw.positions[:, cols].mean(axis=1) / 1000.0
    np.testing.assert_allclose(motion.point("right_hand"), expect, atol=1e-5)
    json.dumps(res.to_dict())


@pytest.mark.parametrize("name", ["qualisys_sports", "qualisys_animation", "optitrack_baseline"])
def test_a_take_with_a_shipped_commercial_set_uses_that_map(tmp_path: Path, name: str) -> None:
    m = SHIPPED[name]
    joint_of = {
        "root": "root",
        "chest": "thorax",
        "neck": "lowerneck",
        "head": "head",
        "right_shoulder": "rhumerus",
        "left_shoulder": "lhumerus",
        "right_elbow": "rradius",
        "left_elbow": "lradius",
        "right_hand": "rwrist",
        "left_hand": "lwrist",
        "right_knee": "rtibia",
        "left_knee": "ltibia",
        "right_foot": "rfoot",
        "left_foot": "lfoot",
    }
    rng = np.random.default_rng(0)
    markers = []
    seen: set[str] = set()
    for role, labels in m.points.items():
        for lab in labels:
            if lab not in seen:
                seen.add(lab)
                markers.append((lab, joint_of[role], tuple(rng.uniform(-0.05, 0.05, 3))))
    path, _ = marker_take(tmp_path, markers)  # type: ignore[arg-type]
    motion = read_c3d(path)
    assert motion.report is not None
    assert motion.report.extra["marker_map"]["name"] == name
    assert motion.report.extra["marker_map"]["reference"] == m.reference
    res = segment(motion)
    assert all(res.parts[p].available for p in PARTS)


# Label lists of other full-body sets seen in public code (CMU/Vicon-style 53 markers with
# front/back waist and shoulder, inner/outer wrist and hand): no shipped map, inferred.
CMU_53 = (
    "LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAC LFSH LBSH LUPA LELB LIEL LFRM LIWR LOWR"
    " LIHAND LOHAND RFSH RBSH RUPA RELB RIEL RFRM RIWR ROWR RIHAND ROHAND LFWT RFWT LBWT"
    " RBWT LTHI LKNE LKNI LSHN LANK LHEL LMT1 LMT5 LTOE RTHI RKNE RKNI RSHN RANK RHEL RMT1"
    " RMT5 RTOE"
).split()


def test_a_vicon_style_53_marker_set_is_inferred_on_all_parts() -> None:
    assert match_default_map(CMU_53, file="x.c3d") is None
    inf = infer_marker_map(CMU_53)
    assert inf.unavailable_parts == {}
    assert inf.map.points["root"] == ("LFWT", "RFWT", "LBWT", "RBWT")
    # each marker is assigned or unused, once: C7 feeds the chest and the neck (the report
    # said "44 of 53 markers assigned, 10 unused" from the assignments)
    assert inf.map.points["chest"].count("C7") == inf.map.points["neck"].count("C7") == 1
    assert len(inf.assigned_markers) + len(inf.unused) == len(CMU_53)
    assert sorted([*inf.assigned_markers, *inf.unused]) == sorted(CMU_53)
    assert inf.map.points["right_hand"] == ("RIWR", "ROWR", "RIHAND", "ROHAND")
    assert inf.map.points["left_foot"] == ("LANK", "LHEL", "LMT1", "LMT5", "LTOE")
    assert set(inf.unused) == {"LUPA", "LIEL", "LFRM", "RUPA", "RIEL", "RFRM"} | {
        "LTHI",
        "LSHN",
        "RTHI",
        "RSHN",
    }
