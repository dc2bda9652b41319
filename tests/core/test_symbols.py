"""Buyo-fu symbols, the core: shapes, distance, nearest lists, suggested symbols, ``buyofu suggest``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from buyofu.readers import read_motion
from buyofu.symbols import (
    CLUSTER_METHODS,
    DEFAULT_CLUSTER_METHOD,
    VERSION,
    PrimitiveShape,
    describe,
    distance,
    distance_matrix,
    nearest,
    similar_distance,
    similar_distances,
    suggest,
)
from buyofu.symbols.similar import with_tempo
from buyofu.synthetic import bvh_text, generate, repeated_bvh, repeated_take
from tests.core.test_cli import run

SEQUENCE = ["raise_side", "raise_front", "sweep_up"] * 3
PLANTED = [0, 1, 2] * 3
# The same figures by another performer: facing another wall, elsewhere, larger, slower.
OTHER = ["sweep_up", "raise_side", "raise_front"]
OTHER_PLANTED = [2, 0, 1]
OTHER_KW = {"heading_deg": 90.0, "offset_cm": (200.0, 0.0, -150.0), "scale": 1.25, "stretch": 1.5}


@pytest.fixture(scope="module")
def shapes() -> list[PrimitiveShape]:
    m1, s1 = repeated_take(SEQUENCE, seed=1)
    m2, s2 = repeated_take(OTHER, seed=2, **OTHER_KW)
    return describe(m1, "RAM", s1) + describe(m2, "RAM", s2)


def test_clustering_recovers_the_planted_figures_across_performers(shapes):
    planted = np.array(PLANTED + OTHER_PLANTED)
    for method in CLUSTER_METHODS:
        got = suggest(shapes, method=method)
        assert adjusted_rand_score(planted, got.labels) == 1.0, method
        assert (got.labels >= 0).all(), method
        assert got.n_symbols == 3 == len(got.exemplars)
        for k, ex in enumerate(got.exemplars):
            assert got.labels[ex] == k
    default = suggest(shapes)
    assert default.method == DEFAULT_CLUSTER_METHOD and default.version == VERSION
    assert default.params["metric"] == "partial" and default.params["penalty"] > 1


def test_a_turned_moved_larger_slower_copy_is_nearer_than_any_other_figure(shapes):
    d = distance_matrix(shapes)
    planted = np.array(PLANTED + OTHER_PLANTED)
    for i in range(len(SEQUENCE), len(shapes)):  # the other performer's figures
        same = [d[i, j] for j in range(len(SEQUENCE)) if planted[j] == planted[i]]
        other = [d[i, j] for j in range(len(SEQUENCE)) if planted[j] != planted[i]]
        assert max(same) < 0.2 * min(other)


def test_heading_size_and_duration_are_normalised_and_said(shapes):
    turned = shapes[len(SEQUENCE)]
    assert turned.duration_s > 1.2  # stretched 1.5 times
    assert turned.series.shape == shapes[0].series.shape
    assert any("size: right arm" in n for n in turned.notes)
    assert turned.scale == pytest.approx(1.25 * shapes[0].scale, rel=1e-3)


def test_distance_is_a_symmetric_nonnegative_matrix_equal_to_the_pairwise_one(shapes):
    d = distance_matrix(shapes)
    assert d.shape == (len(shapes), len(shapes))
    assert np.allclose(d, d.T) and (d >= 0).all() and np.allclose(np.diag(d), 0)
    assert d[0, 1] == pytest.approx(distance(shapes[0], shapes[1]), rel=1e-6)
    dtw = distance_matrix(shapes[:4], metric="dtw")
    assert dtw[0, 1] == pytest.approx(distance(shapes[0], shapes[1], metric="dtw"), rel=1e-6)
    assert dtw[0, 1] <= d[0, 1] + 1e-9  # the diagonal path is one of DTW's paths


def test_nearest_excludes_itself_orders_and_respects_allowed(shapes):
    d = with_tempo(distance_matrix(shapes), shapes)
    lists = nearest(shapes, k=50)
    assert all(len(row) == len(shapes) - 1 and i not in row for i, row in enumerate(lists))
    for i, row in enumerate(lists):
        assert list(d[i, row]) == sorted(d[i, row])
        assert d[i, row[0]] == pytest.approx(similar_distance(shapes[i], shapes[row[0]]))
    allowed = [0, 3, 5]
    lists = nearest(shapes, k=2, allowed=allowed)
    assert all(set(row) <= set(allowed) and len(row) == 2 for row in lists)
    assert lists[0] == [3, 5] or lists[0] == [5, 3]
    assert len(lists[0]) == 2 and 0 not in lists[0]


def test_a_piece_of_a_figure_is_near_the_whole_figure():
    motion, spans = repeated_take(SEQUENCE[:3], seed=3)
    # the second half of each figure, as a segmenter that cut it in two would give it
    halves = [(a + (b - a) // 2, b) for a, b in spans]
    whole = describe(motion, "RAM", spans)
    half = describe(motion, "RAM", halves)
    for k in range(3):
        to_own = distance(half[k], whole[k])
        to_others = min(distance(half[k], whole[j]) for j in range(3) if j != k)
        assert to_own < 0.5 * to_others
        assert to_own < distance(half[k], whole[k], metric="euclidean")  # the piece matched


def test_the_distances_to_many_are_the_distances_one_by_one(shapes):
    """The vectorised re-ranking equals one call per pair, also where a shape lacks its
    rotation channel, its pieces or its relative duration."""
    import dataclasses

    odd = [
        dataclasses.replace(shapes[1], has_rotation=(False,) * shapes[1].n_roles),
        dataclasses.replace(shapes[2], windows=None),
        dataclasses.replace(shapes[3], tempo=None),
    ]
    cands = shapes[1:] + odd
    for query in (shapes[0], odd[0], odd[1], odd[2]):
        got = similar_distances(query, cands)
        want = [similar_distance(query, c) for c in cands]
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12)
        assert np.allclose(
            similar_distances(query, cands, tempo_weight=0.0), [distance(query, c) for c in cands]
        )
    assert similar_distances(shapes[0], []).shape == (0,)


def test_the_relative_duration_does_not_follow_the_performers_speed():
    m1, s1 = repeated_take(SEQUENCE, seed=1)
    m2, s2 = repeated_take(SEQUENCE, seed=1, stretch=1.6)
    fast, slow = describe(m1, "RAM", s1), describe(m2, "RAM", s2)
    assert slow[0].duration_s > 1.4 * fast[0].duration_s
    for a, b in zip(fast, slow, strict=True):
        assert a.tempo is not None and b.tempo is not None
        assert abs(a.tempo - b.tempo) < 0.05
    half = describe(m1, "RAM", [(a, a + (b - a) // 2) for a, b in s1] + list(s1))
    for h, w in zip(half[: len(s1)], half[len(s1) :], strict=True):
        assert h.tempo is not None and w.tempo is not None
        assert h.tempo < w.tempo - 0.5  # half the frames: log 2 shorter than the whole


def test_the_tempo_of_some_primitives_is_the_takes_when_the_take_is_given():
    """A run's shapes described a few at a time (the others exist already) keep the
    take's tempo: ``tempo_spans`` names the take's primitives."""
    m1, s1 = repeated_take(SEQUENCE, seed=1)
    every = describe(m1, "RAM", s1)
    i = int(np.argmin([x.tempo for x in every]))  # the shortest: not the take's own tempo
    some = describe(m1, "RAM", [s1[i], s1[i - 1]], tempo_spans=s1)
    alone = describe(m1, "RAM", [s1[i]])
    assert [x.tempo for x in some] == pytest.approx([every[i].tempo, every[i - 1].tempo])
    assert every[i].tempo is not None and every[i].tempo < -0.1
    assert alone[0].tempo == 0.0


def test_a_whole_figure_is_more_similar_than_a_piece_of_one_from_another_take():
    """Another performer (turned, larger, slower) whose first ``raise_side`` a segmenter cut
    in two: every whole figure's nearest primitive of the other take is a whole figure
    of its kind, not the piece whose path matches the end of its own (the shape distance
    alone picks the piece for one of them)."""
    m1, s1 = repeated_take(SEQUENCE, seed=1)
    m2, s2 = repeated_take(SEQUENCE, seed=2, **OTHER_KW)
    spans2: list[tuple[int, int]] = []
    kinds2: list[str] = []
    for (a, b), name in zip(s2, SEQUENCE, strict=True):
        if name == "raise_side" and not spans2:
            spans2 += [(a, a + (b - a) // 2), (a + (b - a) // 2, b)]
            kinds2 += ["piece", "piece"]
        else:
            spans2.append((a, b))
            kinds2.append(name)
    shapes = describe(m1, "RAM", s1) + describe(m2, "RAM", spans2)
    kinds = SEQUENCE + kinds2
    d = distance_matrix(shapes)
    other = range(len(s1), len(shapes))

    def first(lists: list[list[int]]) -> list[str]:
        return [kinds[next(j for j in lists[i] if j in other)] for i in range(len(s1))]

    assert first(nearest(shapes, k=50, matrix=d)) == SEQUENCE
    assert "piece" in first(nearest(shapes, k=50, matrix=d, tempo_weight=0.0))


def test_a_shape_survives_its_bytes(shapes):
    s = shapes[4]
    back = PrimitiveShape.from_bytes(s.to_bytes())
    assert back.vector.dtype == np.float32 and back.vector.shape == s.vector.shape
    assert np.array_equal(back.vector, s.vector)
    assert (back.part, back.start, back.end, back.has_rotation) == (
        s.part,
        s.start,
        s.end,
        s.has_rotation,
    )
    assert distance(back, s) == 0.0
    assert back.tempo == pytest.approx(s.tempo) and similar_distance(back, s) == 0.0
    assert back.windows is not None and np.array_equal(back.windows, s.windows)
    assert back.window_vectors.shape == (4, s.vector.size)
    with pytest.raises(ValueError):
        PrimitiveShape.from_bytes(b"not a shape")


def test_the_number_of_symbols_can_be_given(shapes):
    got = suggest(shapes, n_symbols=5)
    assert got.n_symbols == 5 and got.params["override"] is True
    assert set(got.labels.tolist()) == set(range(5))


def test_none_or_one_shape_makes_no_symbol(shapes):
    assert suggest([]).n_symbols == 0
    one = suggest(shapes[:1])
    assert one.labels.tolist() == [-1] and one.n_symbols == 0
    assert suggest(shapes[:1], n_symbols=1).labels.tolist() == [0]
    assert nearest(shapes[:1]) == [[]]
    with pytest.raises(ValueError, match="matrix"):
        suggest(shapes[:3], matrix=np.zeros((2, 2)))


def test_a_primitive_the_cut_leaves_alone_joins_the_symbol_of_least_mean_distance():
    from buyofu.symbols.cluster import cluster_threshold

    # two tight groups (0-2, 3-5) and one lone shape 6, whose single nearest shape is in
    # the first group but whose mean distance is lower to the second: average linkage's
    # criterion, not the nearest neighbour's
    pts = {0: 0.0, 1: 0.02, 2: 0.04, 3: 1.0, 4: 1.02, 5: 1.04}
    d = np.array([[abs(pts[i] - pts[j]) for j in range(6)] for i in range(6)])
    lone = np.array([0.6, 0.95, 0.95, 0.62, 0.62, 0.62])
    d = np.block([[d, lone[:, None]], [lone[None, :], np.zeros((1, 1))]])
    got, params = cluster_threshold(d, threshold=0.3)
    assert params["attach"] is True
    assert got[:3].tolist() == [got[0]] * 3 and got[3:6].tolist() == [got[3]] * 3
    assert got[0] != got[3] and got[6] == got[3]
    before, _ = cluster_threshold(d, threshold=0.3, attach=False)
    assert before[6] == -1 and (before[:6] >= 0).all()
    # condensed distances give the same
    from scipy.spatial.distance import squareform

    assert cluster_threshold(squareform(d), threshold=0.3)[0].tolist() == got.tolist()


def test_progress_is_reported_from_0_to_1(shapes):
    seen: list[float] = []
    suggest(shapes, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)


# --- buyofu suggest -------------------------------------------------------------------


@pytest.fixture(scope="module")
def takes(tmp_path_factory) -> tuple[Path, list[Path], list[list[tuple[int, int]]]]:
    """Two BVH takes of repeated figures with their truth files (labels that must not be read)."""
    folder = tmp_path_factory.mktemp("suggest")
    paths, spans = [], []
    for k, (seq, kw) in enumerate([(SEQUENCE, {}), (OTHER * 2, OTHER_KW)]):
        text, sp = repeated_bvh(seq, seed=10 + k, fps=60.0, **kw)  # type: ignore[arg-type]
        take_path = folder / f"take{k}.bvh"
        take_path.write_bytes(text)
        m = read_motion(take_path)
        bounds = sorted({b for s in sp for b in s if 0 < b < m.n_frames})
        truth = {
            "fps": 60.0,
            "n_frames": m.n_frames,
            "boundaries": bounds,
            "labels": "never read",  # not a list: a reader of labels would refuse it
        }
        (folder / f"take{k}.truth.json").write_text(json.dumps(truth))
        paths.append(take_path)
        edges = [0, *bounds, m.n_frames]
        spans.append(list(zip(edges, edges[1:], strict=False)))
    return folder, paths, spans


def test_suggest_json_follows_the_contract(takes):
    folder, paths, spans = takes
    out = run("suggest", *map(str, paths), "--part", "RAM", "--boundaries-from", "truth", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert set(doc) == {"part", "method", "n_symbols", "symbols", "primitives"}
    assert doc["part"] == "RAM" and doc["method"] == "truth"
    prims = doc["primitives"]
    assert [(p["file"], p["start"], p["end"]) for p in prims] == [
        (str(path), a, b) for path, sp in zip(paths, spans, strict=True) for a, b in sp
    ]
    n = len(prims)
    assert doc["n_symbols"] == len(doc["symbols"]) >= 3
    for s in doc["symbols"]:
        assert s["exemplar"] in s["members"]
        assert all(prims[i]["symbol"] == s["symbol"] for i in s["members"])
    members = sorted(i for s in doc["symbols"] for i in s["members"])
    assert members == [i for i, p in enumerate(prims) if p["symbol"] is not None]
    for i, p in enumerate(prims):
        assert len(p["neighbours"]) == min(50, n - 1) and i not in p["neighbours"]
        assert len(set(p["neighbours"])) == len(p["neighbours"])
    # the figures (every other span is a rest) of the two performers share symbols
    fig = {(0, s): PLANTED[k] for k, s in enumerate(spans[0][1::2])}
    fig |= {(1, s): (OTHER_PLANTED * 2)[k] for k, s in enumerate(spans[1][1::2])}
    got, want = [], []
    for p in prims:
        key = (paths.index(Path(p["file"])), (p["start"], p["end"]))
        if key in fig:
            got.append(-1 if p["symbol"] is None else p["symbol"])
            want.append(fig[key])
    assert len(got) == 15 and adjusted_rand_score(want, got) == 1.0


def test_suggest_symbols_override_and_table(takes):
    _, paths, _ = takes
    out = run(
        "suggest",
        *map(str, paths),
        "--part",
        "RAM",
        "--boundaries-from",
        "truth",
        "--symbols",
        "4",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["n_symbols"] == 4
    text = run("suggest", str(paths[0]), "--part", "RAM", "--boundaries-from", "truth")
    assert text.returncode == 0 and "suggested symbols" in text.stdout
    assert "exemplar" in text.stdout and str(paths[0]) in text.stdout


def test_suggest_segments_with_the_method_by_default(tmp_path):
    path = tmp_path / "demo.bvh"
    path.write_bytes(bvh_text(generate(seconds=12, fps=60, seed=5)))
    out = run("suggest", str(path), "--part", "LAM", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["method"] == "yukawa2004" and doc["part"] == "LAM"
    ends = [(p["start"], p["end"]) for p in doc["primitives"]]
    assert ends[0][0] == 0 and all(a[1] == b[0] for a, b in zip(ends, ends[1:], strict=False))


def _one_line_error(out, *words: str) -> None:
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_suggest_bad_input_exits_2_naming_the_file(tmp_path, takes):
    _, paths, _ = takes
    lonely = tmp_path / "lonely.bvh"
    lonely.write_bytes(paths[0].read_bytes())
    _one_line_error(
        run("suggest", str(lonely), "--part", "RAM", "--boundaries-from", "truth"),
        "lonely.truth.json",
        "not found",
    )
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT x {\n")
    _one_line_error(run("suggest", str(bad), "--part", "RAM"), "bad.bvh")
    _one_line_error(run("suggest", str(tmp_path / "none.bvh"), "--part", "RAM"), "none.bvh")
    wrong = tmp_path / "wrong.bvh"
    wrong.write_bytes(paths[0].read_bytes())
    (tmp_path / "wrong.truth.json").write_text(
        json.dumps({"fps": 60, "n_frames": 10**6, "boundaries": [5]})
    )
    _one_line_error(
        run("suggest", str(wrong), "--part", "RAM", "--boundaries-from", "truth"),
        "wrong.truth.json",
        "n_frames",
    )
    (tmp_path / "wrong.truth.json").write_text(
        json.dumps({"fps": 60, "n_frames": 100, "boundaries": [9, 3]})
    )
    _one_line_error(
        run("suggest", str(wrong), "--part", "RAM", "--boundaries-from", "truth"),
        "wrong.truth.json",
        "boundaries",
    )
    _one_line_error(run("suggest", str(paths[0]), "--part", "XX"), "--part XX")


def test_suggest_a_part_no_file_has_exits_2(tmp_path):
    bvh = (
        "HIERARCHY\nROOT root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition"
        " Zrotation Yrotation Xrotation\n  JOINT rhand\n  {\n    OFFSET 10 0 0\n"
        "    CHANNELS 3 Zrotation Yrotation Xrotation\n    End Site\n    {\n      OFFSET 1 0 0\n"
        "    }\n  }\n}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n" + "0 0 0 0 0 0 0 0 0\n" * 3
    )
    path = tmp_path / "armonly.bvh"
    path.write_text(bvh)
    _one_line_error(run("suggest", str(path), "--part", "HD"), "armonly.bvh", "part HD")


def test_a_rotation_channel_one_shape_lacks_is_left_out(shapes):
    import dataclasses

    from buyofu.symbols.similar import condensed_distances

    bare = []
    for s in shapes[:5]:
        series = s.series.copy()
        series[:, 3] = 0.0
        bare.append(dataclasses.replace(s, series=series, has_rotation=(False,)))
    mixed = shapes[:6] + bare
    for metric in ("partial", "euclidean"):
        d = distance_matrix(mixed, metric=metric)
        for i in range(len(mixed)):
            for j in range(len(mixed)):
                want = distance(mixed[i], mixed[j], metric=metric)
                assert d[i, j] == pytest.approx(want, abs=1e-6)
    # without its rotation a shape is at the distance of its positions alone
    pos = np.sqrt(((shapes[0].series[:, :3] - shapes[1].series[:, :3]) ** 2).sum() / 16)
    assert d[6, 1] == pytest.approx(pos, abs=1e-6)  # d: the Euclidean matrix
    assert d[0, 1] > pos  # the rotation adds to it when both have it
    assert len(condensed_distances(mixed)) == len(mixed) * (len(mixed) - 1) // 2
