"""Suggested symbols on the shared DFKI takes: the figures of ``docs/symbols.md``.

    .venv/bin/python bench/symbols.py --data ../shared/data --out docs/symbols.md

(``make symbols``) rewrites the block between ``<!-- symbols:begin -->`` and
``<!-- symbols:end -->`` of ``docs/symbols.md``; the prose around it is written by hand.

Scoring (issue 11): a primitive is scored when it overlaps a segment carrying one of the
six task labels with IoU >= 0.5 (the DFKI truth files' ``segments``, which list each whole
movement as well as its ``*_part`` pieces); it then carries that label. Segments labelled
``*_part``, ``idle`` or ``unlabeled_gap`` are clustered but not scored. The adjusted Rand
index (scikit-learn) compares the suggested symbols of the scored primitives with their
labels; every primitive that joins no symbol counts in one group of its own ("null").
"First similar": for each scored primitive, whether its nearest primitive from another
run (by the exact distance) has the same label.

Parameters are chosen by leave-one-run-out: for each of the nine runs, each clustering
method's parameter is picked on the other eight runs alone (the best ARI there), and the
nine runs are clustered together with that pick; the figure reported is the ARI over all
scored primitives, the mean (and the lowest) over the nine folds, with the number of
symbols the method chose. The library's defaults are the pick most folds made.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from accuracy import read_recording, shared_recordings  # noqa: E402

from buyofu.segment import segment  # noqa: E402
from buyofu.segment.result import primitives_from  # noqa: E402
from buyofu.symbols import describe, distance_matrix  # noqa: E402
from buyofu.symbols.cluster import (  # noqa: E402
    MAX_K,
    MIN_CLUSTER_SIZE,
    THRESHOLD,
    cluster_agglomerative,
    cluster_hdbscan,
    cluster_threshold,
)
from buyofu.symbols.shape import WINDOWS  # noqa: E402
from buyofu.symbols.similar import PENALTY, TEMPO_WEIGHT, with_tempo  # noqa: E402

TASKS = (
    "approach_forward",
    "move_obj_table",
    "move_to_rest_right",
    "approach_right",
    "move_obj_shelf",
    "move_to_rest_down",
)
PART = "RAM"
PENALTIES = (1.3, 1.4, 1.5, 1.6)
# Each method's one parameter and its grid (the pick is made on eight runs).
GRIDS: dict[str, tuple[str, list[Any]]] = {
    "hdbscan": ("min_cluster_size", [2, 3, 4, 5, 6]),
    "threshold": ("threshold", [0.2, 0.25, 0.3, 0.325, 0.35, 0.375, 0.4, 0.425, 0.45, 0.5]),
    "agglomerative": ("max_k", [40]),
}
FNS = {
    "hdbscan": cluster_hdbscan,
    "threshold": cluster_threshold,
    "agglomerative": cluster_agglomerative,
}


LIBRARY_DEFAULTS = {"hdbscan": MIN_CLUSTER_SIZE, "threshold": THRESHOLD, "agglomerative": MAX_K}


def task_label(span: tuple[int, int], segments: list[dict[str, Any]]) -> str | None:
    """The task label of a primitive: a segment with one of the six labels it overlaps
    with IoU >= 0.5 (at most one can), else None (clustered, not scored)."""
    s, e = span
    for g in segments:
        if g["label"] not in TASKS:
            continue
        inter = max(0, min(e, g["end"]) - max(s, g["start"]))
        union = max(e, g["end"]) - min(s, g["start"])
        if union > 0 and inter / union >= 0.5:
            return str(g["label"])
    return None


def piece_label(span: tuple[int, int], segments: list[dict[str, Any]]) -> str | None:
    """The task of the labelled segment that holds at least half of a primitive's frames
    (the primitive is a piece of that movement), else None."""
    s, e = span
    for g in segments:
        if g["label"] in TASKS and min(e, g["end"]) - max(s, g["start"]) >= (e - s) / 2:
            return str(g["label"])
    return None


def ari(labels: np.ndarray, pred: np.ndarray, mask: np.ndarray) -> float:
    from sklearn.metrics import adjusted_rand_score

    return float(adjusted_rand_score(labels[mask], pred[mask]))


class Set:
    """The primitives of one source (truth, a method) on the nine runs."""

    def __init__(self, name: str, spans: dict[str, list[tuple[int, int]]], recs: list[Any]):
        self.name = name
        self.spans = spans
        self.recs = recs
        labels, runs, pieces = [], [], []
        for r in recs:
            for sp in spans[r.name]:
                labels.append(task_label(sp, r.truth.extra["segments"]) or "")
                pieces.append(piece_label(sp, r.truth.extra["segments"]) or "")
                runs.append(r.name)
        self.labels = np.array(labels)
        self.pieces = np.array(pieces)
        self.runs = np.array(runs)
        self.scored = self.labels != ""

    def shapes(self, motions: dict[str, Any], **kw: Any) -> list[Any]:
        out: list[Any] = []
        for r in self.recs:
            out += describe(motions[r.name], PART, self.spans[r.name], **kw)
        return out


def first_similar(
    d: np.ndarray, s: Set, groups: np.ndarray | None = None, pieces: bool = False
) -> float:
    """The share of scored primitives whose nearest primitive from another run (another
    of ``groups``, e.g. performers, when given) has the same label; with ``pieces``, a
    nearest primitive that is a piece of a movement with that label counts too."""
    g = s.runs if groups is None else groups
    ok = []
    for i in np.flatnonzero(s.scored):
        row = np.where(g != g[i], d[i], np.inf)
        j = int(np.argmin(row))
        ok.append(s.labels[j] == s.labels[i] or (pieces and s.pieces[j] == s.labels[i]))
    return float(np.mean(ok))


TEMPO_GRID = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)


def _first_ok(d: np.ndarray, s: Set, rows: np.ndarray, query: np.ndarray) -> list[bool]:
    """For each scored primitive of ``query`` (indices), whether its nearest primitive of
    another run among ``rows`` (indices) has the same label."""
    ok = []
    for i in query:
        if not s.scored[i]:
            continue
        cand = rows[s.runs[rows] != s.runs[i]]
        j = int(cand[np.argmin(d[i, cand])])
        ok.append(bool(s.labels[j] == s.labels[i]))
    return ok


def first_similar_loo(d: np.ndarray, shapes: list[Any], s: Set) -> dict[str, Any]:
    """First similar of the similar lists (the shape distance and the relative duration,
    ``with_tempo``), the weight picked in each leave-one-run-out fold: the weight of
    :data:`TEMPO_GRID` with the best first similar among the other eight runs alone
    (ties: the smaller weight), then the held-out run's primitives against all others."""
    mats = {w: with_tempo(d, shapes, w) for w in TEMPO_GRID}
    everyone = np.arange(len(s.runs))
    ok: list[bool] = []
    picks: list[float] = []
    for held in sorted(set(s.runs)):
        train = np.flatnonzero(s.runs != held)
        best = max(
            TEMPO_GRID,
            key=lambda w: (np.mean(_first_ok(mats[w], s, train, train)), -w),
        )
        picks.append(best)
        ok += _first_ok(mats[best], s, everyone, np.flatnonzero(s.runs == held))
    return {
        "first": float(np.mean(ok)),
        "picks": Counter(picks),
        "grid": {w: first_similar(m, s) for w, m in mats.items()},
    }


def first_similar_joint(sources: list[tuple[np.ndarray, list[Any], Set]]) -> dict[str, Any]:
    """:func:`first_similar_loo` with the weight picked on several sources together (the
    mean first similar over truth and speedvalley2026 on the other eight runs), as the
    clustering's defaults are picked."""
    mats = [{w: with_tempo(d, sh, w) for w in TEMPO_GRID} for d, sh, _ in sources]
    sets = [s for _, _, s in sources]
    ok: list[list[bool]] = [[] for _ in sources]
    picks: list[float] = []
    for held in sorted(set(sets[0].runs)):

        def score(w: float, held: str = held) -> float:
            figs = []
            for m, s in zip(mats, sets, strict=True):
                train = np.flatnonzero(s.runs != held)
                figs.append(np.mean(_first_ok(m[w], s, train, train)))
            return float(np.mean(figs))

        best = max(TEMPO_GRID, key=lambda w: (score(w), -w))
        picks.append(best)
        for k, (m, s) in enumerate(zip(mats, sets, strict=True)):
            ok[k] += _first_ok(m[best], s, np.arange(len(s.runs)), np.flatnonzero(s.runs == held))
    return {"first": [float(np.mean(x)) for x in ok], "picks": Counter(picks)}


def cluster(method: str, d: np.ndarray, value: Any) -> np.ndarray:
    name, _ = GRIDS[method]
    labels, _ = FNS[method](d, **{name: value})
    return np.asarray(labels)


def loo(method: str, d: np.ndarray, s: Set) -> dict[str, Any]:
    """Leave-one-run-out for one method on one distance matrix."""
    name, grid = GRIDS[method]
    runs = sorted(set(s.runs), key=lambda r: int(re.sub(r"\D", "", r) or 0))
    full = {v: cluster(method, d, v) for v in grid}
    figures, picks, ks = [], [], []
    for held in runs:
        train = np.flatnonzero(s.runs != held)
        sub = d[np.ix_(train, train)]
        best = max(
            grid,
            key=lambda v: (
                ari(s.labels[train], cluster(method, sub, v), s.scored[train]),
                -grid.index(v),
            ),
        )
        pred = full[best]
        figures.append(ari(s.labels, pred, s.scored))
        picks.append(best)
        ks.append(len(set(pred[pred >= 0].tolist())))
    default = Counter(picks).most_common(1)[0][0]
    pred = full[default]
    return {
        "method": method,
        "param": name,
        "mean": float(np.mean(figures)),
        "min": float(np.min(figures)),
        "picks": Counter(picks),
        "k": (min(ks), max(ks)),
        "default": default,
        "default_ari": ari(s.labels, pred, s.scored),
        "default_k": len(set(pred[pred >= 0].tolist())),
        "default_null": int((pred[s.scored] < 0).sum()),
    }


def nested(
    matrices: dict[tuple[str, str], np.ndarray], s: Set, methods: tuple[str, ...] = tuple(GRIDS)
) -> dict[str, Any]:
    """Leave-one-run-out over everything: for each run, the features, the distance, the
    clustering method and its parameter are all picked on the other eight runs; the
    nine runs are then clustered with that pick."""
    runs = sorted(set(s.runs), key=lambda r: int(re.sub(r"\D", "", r) or 0))
    combos = [(key, method, v) for key in matrices for method in GRIDS for v in GRIDS[method][1]]
    full = {c: cluster(c[1], matrices[c[0]], c[2]) for c in combos}
    figures, picks = [], []
    for held in runs:
        train = np.flatnonzero(s.runs != held)

        def score(c: tuple[Any, ...], train: np.ndarray = train) -> float:
            sub = matrices[c[0]][np.ix_(train, train)]
            return ari(s.labels[train], cluster(c[1], sub, c[2]), s.scored[train])

        best = max(combos, key=lambda c: (score(c), -combos.index(c)))
        figures.append(ari(s.labels, full[best], s.scored))
        picks.append(f"{best[0][0]}/{best[0][1]}/{best[1]} {best[2]}")
    return {"mean": float(np.mean(figures)), "min": float(np.min(figures)), "picks": Counter(picks)}


def joint(sets: list[Set], motions: dict[str, Any]) -> dict[str, Any]:
    """The library's one default for every source of primitives: for each run, the
    penalty and the threshold that give the best mean ARI over the sources on the other
    eight runs; each source's nine runs clustered with that pick."""
    thresholds = GRIDS["threshold"][1]
    mats = {
        (k, p): distance_matrix(s.shapes(motions), penalty=p)
        for k, s in enumerate(sets)
        for p in PENALTIES
    }
    grid = [(p, t) for p in PENALTIES for t in thresholds]
    full = {
        (k, p, t): cluster("threshold", mats[(k, p)], t) for k in range(len(sets)) for p, t in grid
    }
    runs = sorted(set(sets[0].runs), key=lambda r: int(re.sub(r"\D", "", r) or 0))
    figures: list[list[float]] = [[] for _ in sets]
    picks = []
    for held in runs:

        def score(c: tuple[float, float], held: str = held) -> float:
            tot = 0.0
            for k, s in enumerate(sets):
                tr = np.flatnonzero(s.runs != held)
                sub = mats[(k, c[0])][np.ix_(tr, tr)]
                tot += ari(s.labels[tr], cluster("threshold", sub, c[1]), s.scored[tr])
            return tot / len(sets)

        best = max(grid, key=lambda c: (score(c), -grid.index(c)))
        picks.append(best)
        for k, s in enumerate(sets):
            figures[k].append(ari(s.labels, full[(k, *best)], s.scored))
    return {"figures": figures, "picks": Counter(picks)}


def other_performer(motion: Any, heading_deg: float, scale: float, speed: float) -> Any:
    """The same take as if by another performer: turned about the vertical (the whole
    scene, so facing another wall), every length times ``scale``, played ``speed`` times
    as fast (the frame rate changes, the frames do not)."""
    import dataclasses

    from scipy.spatial.transform import Rotation

    turn = Rotation.from_euler("y", heading_deg, degrees=True)
    pos = motion.positions.astype(np.float64)
    flat = pos.reshape(-1, 3)
    ok = np.isfinite(flat).all(axis=1)
    out = np.full_like(flat, np.nan)
    out[ok] = turn.apply(flat[ok]) * scale
    ori = motion.orientations
    if ori is not None:
        q = ori.astype(np.float64).reshape(-1, 4)
        good = np.isfinite(q).all(axis=1)
        qo = np.full_like(q, np.nan)
        qo[good] = (turn * Rotation.from_quat(q[good])).as_quat()
        ori = qo.reshape(ori.shape)
    return dataclasses.replace(
        motion, positions=out.reshape(pos.shape), orientations=ori, fps=motion.fps * speed
    )


# runs 2, 4, 6, 8 and 3, 5, 7, 9 as two other performers: (heading, size, speed)
PERFORMERS = {0: (0.0, 1.0, 1.0), 1: (90.0, 1.2, 0.75), 2: (-135.0, 0.85, 1.3)}


def anchor(motions: dict[str, Any], s: Set) -> dict[str, float]:
    """The issue's anchors: the hand path relative to the back, 16 samples in time,
    Euclidean, no size, heading or rotation: Ward k=6, Ward with silhouette-k, HDBSCAN."""
    from sklearn.cluster import HDBSCAN, AgglomerativeClustering
    from sklearn.metrics import silhouette_score

    from buyofu.body import auto_part_map

    xs = []
    for r in s.recs:
        m = motions[r.name]
        pm = auto_part_map(m)
        hand = m.positions[:, m.index(pm.roles["right_hand"]), :].astype(float)
        back = m.positions[:, m.index(pm.roles["root"]), :].astype(float)
        rel = hand - back
        for a, b in s.spans[r.name]:
            t = np.linspace(a, b - 1, 16)
            xs.append(
                np.concatenate([np.interp(t, np.arange(a, b), rel[a:b, k]) for k in range(3)])
            )
    x = np.nan_to_num(np.array(xs))
    ward6 = AgglomerativeClustering(n_clusters=6, linkage="ward").fit_predict(x)
    best = max(
        range(2, 20),
        key=lambda k: silhouette_score(
            x, AgglomerativeClustering(n_clusters=k, linkage="ward").fit_predict(x)
        ),
    )
    wardk = AgglomerativeClustering(n_clusters=best, linkage="ward").fit_predict(x)
    hdb = HDBSCAN(min_cluster_size=5, copy=True).fit_predict(x)
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    return {
        "ward6": ari(s.labels, ward6, s.scored),
        "wardk": ari(s.labels, wardk, s.scored),
        "wardk_k": best,
        "hdbscan": ari(s.labels, hdb, s.scored),
        "first": first_similar(d, s),
    }


def method_spans(
    recs: list[Any], motions: dict[str, Any], method: str
) -> dict[str, list[tuple[int, int]]]:
    out = {}
    for r in recs:
        res = segment(motions[r.name], method=method, parts=[PART])
        out[r.name] = [(int(a), int(b)) for a, b in res.parts[PART].primitives]
    return out


def run(data: Path) -> tuple[list[str], dict[str, Any]]:
    t0 = time.perf_counter()
    recs = [r for r in shared_recordings(data) if r.dataset == "dfki"]
    motions = {r.name: read_recording(r) for r in recs}
    truth = Set(
        "truth",
        {
            r.name: [
                tuple(p) for p in primitives_from(r.truth.boundaries, motions[r.name].n_frames)
            ]
            for r in recs
        },  # type: ignore[misc]
        recs,
    )
    lines: list[str] = []
    summary: dict[str, Any] = {}
    anc = anchor(motions, truth)
    lines += [
        "### Anchors, reproduced",
        "",
        "The issue's baseline (hand path relative to the back, 16 samples in time, Euclidean)"
        " scored here the same way:",
        f"Ward k=6 ARI {anc['ward6']:.2f}, Ward with the silhouette's k ({anc['wardk_k']})"
        f" {anc['wardk']:.2f}, HDBSCAN (min_cluster_size 5) {anc['hdbscan']:.2f};"
        f" first similar from another run {anc['first']:.1%}"
        " (the issue: 0.57, 0.66, 0.83, 90 %).",
        "",
        "### Truth segments (`--boundaries-from truth`): features, distances, clusterings",
        "",
        f"{len(truth.labels)} primitives on the nine runs, {int(truth.scored.sum())} scored."
        " Held-out ARI: mean (lowest) over the nine leave-one-run-out folds; k: the number of"
        " symbols chosen over the folds; default: the pick most folds made, and its ARI on"
        " all nine runs.",
        "",
        "| features | distance | first similar | clustering | held-out ARI | k | picks | default | ARI | null |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    best_row: tuple[float, str, str, str] | None = None
    matrices: dict[tuple[str, str], np.ndarray] = {}
    for param in ("arc", "time"):
        shapes = truth.shapes(motions, parametrisation=param)
        for metric in ("euclidean", "partial", "dtw"):
            d = distance_matrix(shapes, metric=metric)
            matrices[(param, metric)] = d
            fs = first_similar(d, truth)
            for method in GRIDS:
                res = loo(method, d, truth)
                picks = ", ".join(f"{v}×{c}" for v, c in sorted(res["picks"].items()))
                lines.append(
                    f"| {param} | {metric} | {fs:.1%} | {method} | {res['mean']:.3f} ({res['min']:.3f})"
                    f" | {res['k'][0]}–{res['k'][1]} | {res['param']} {picks} | {res['default']}"
                    f" | {res['default_ari']:.3f} | {res['default_null']} |"
                )
                key = (res["mean"], param, metric, method)
                if best_row is None or key[0] > best_row[0]:
                    best_row = key
                summary[f"truth/{param}/{metric}/{method}"] = res | {"first": fs}
    lines += [
        "",
        "`partial` is the Euclidean distance that also compares each primitive with the"
        f" pieces of the other ({', '.join(f'{a:.2g}–{b:.2g}' for a, b in WINDOWS)} of its"
        f" frames), a piece's distance counted {PENALTY} times. Its penalty, picked inside"
        " the folds as well (time features, threshold clustering):",
        "",
        "| penalty | first similar | held-out ARI | picks |",
        "|---|---|---|---|",
    ]
    time_shapes = truth.shapes(motions, parametrisation="time")
    pen_mats = {}
    for pen in PENALTIES:
        d = distance_matrix(time_shapes, metric="partial", penalty=pen)
        pen_mats[("time", f"partial {pen}")] = d
        res = loo("threshold", d, truth)
        picks = ", ".join(f"{v}×{c}" for v, c in sorted(res["picks"].items()))
        lines.append(
            f"| {pen} | {first_similar(d, truth):.1%} | {res['mean']:.3f} ({res['min']:.3f})"
            f" | threshold {picks} |"
        )
    lines.append("")
    nest_p = nested({k: v for k, v in pen_mats.items()}, truth, methods=("threshold",))
    lines += [
        f"Penalty and threshold picked together in each fold: held-out ARI"
        f" **{nest_p['mean']:.3f}** (lowest {nest_p['min']:.3f}); picks:"
        f" {', '.join(f'{k}×{c}' for k, c in nest_p['picks'].most_common())}.",
        "",
    ]
    summary["nested_penalty"] = nest_p
    nest = nested(matrices | pen_mats, truth)
    picks = ", ".join(f"{k}×{c}" for k, c in nest["picks"].most_common())
    lines += [
        "Choosing the features, the distance and the clustering among these rows on"
        " the nine runs is itself a choice made on them; picking all of it inside each"
        f" fold (nested leave-one-run-out) gives held-out ARI **{nest['mean']:.3f}**"
        f" (lowest {nest['min']:.3f}); picks: {picks}.",
        "",
    ]
    summary["nested"] = nest
    assert best_row is not None
    lines.append(
        f"Best held-out: features {best_row[1]}, distance {best_row[2]}, clustering"
        f" {best_row[3]} (ARI {best_row[0]:.3f})."
    )
    lines.append("")
    # the library's default configuration on every source
    from buyofu.symbols.cluster import DEFAULT_CLUSTER_METHOD
    from buyofu.symbols.shape import PARAMETRISATION
    from buyofu.symbols.similar import DEFAULT_METRIC

    lines += [
        f"### The default ({PARAMETRISATION} features, {DEFAULT_METRIC}, {DEFAULT_CLUSTER_METHOD})"
        " on each source of primitives",
        "",
        "| primitives | n | scored | first similar | (a piece counts) | held-out ARI | k"
        " | most folds' pick | its ARI | k | ARI with the library's defaults | k |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    tempo_lines = [
        "",
        "### Similar lists: the shape distance and the relative duration",
        "",
        "The similar-primitive lists (`buyofu suggest`'s `neighbours`, the API's similar"
        " primitives) rank by the shape distance and the primitive's duration relative to"
        " its take's (`tempo`: log of the duration over the upper quartile of the take's"
        " primitive durations), weighted and added in quadrature; the clustering above"
        " uses the shape distance alone. First similar from another run by weight (all"
        " nine runs), and held out: the weight picked in each leave-one-run-out fold by"
        " the first similar among the other eight runs alone.",
        "",
        "| primitives | "
        + " | ".join(f"weight {w}" for w in TEMPO_GRID)
        + " | held out (weight in the folds) | picks | (a piece counts), the library's"
        f" weight {TEMPO_WEIGHT} |",
        "|---|" + "---|" * (len(TEMPO_GRID) + 3),
    ]
    sources = [truth] + [
        Set(m, method_spans(recs, motions, m), recs) for m in ("speedvalley2026", "yukawa2004")
    ]
    for_joint: list[tuple[np.ndarray, list[Any], Set]] = []
    for s in sources:
        src_shapes = s.shapes(motions)
        d = (
            matrices[(PARAMETRISATION, DEFAULT_METRIC)]
            if s is truth
            else distance_matrix(src_shapes, metric=DEFAULT_METRIC)
        )
        res = loo(DEFAULT_CLUSTER_METHOD, d, s)
        fs = first_similar(d, s)
        fsp = first_similar(d, s, pieces=True)
        tl = first_similar_loo(d, src_shapes, s)
        lib_sim = with_tempo(d, src_shapes)
        tempo_lines.append(
            f"| {s.name} | "
            + " | ".join(f"{tl['grid'][w]:.1%}" for w in TEMPO_GRID)
            + f" | **{tl['first']:.1%}** | "
            + ", ".join(f"{w}×{c}" for w, c in sorted(tl["picks"].items()))
            + f" | {first_similar(lib_sim, s, pieces=True):.1%} |"
        )
        summary[f"similar/{s.name}"] = tl
        for_joint.append((d, src_shapes, s))
        lib_pred = cluster(DEFAULT_CLUSTER_METHOD, d, LIBRARY_DEFAULTS[DEFAULT_CLUSTER_METHOD])
        lib_ari = ari(s.labels, lib_pred, s.scored)
        lib_k = len(set(lib_pred[lib_pred >= 0].tolist()))
        lines.append(
            f"| {s.name} | {len(s.labels)} | {int(s.scored.sum())} | {fs:.1%} | {fsp:.1%} | {res['mean']:.3f}"
            f" ({res['min']:.3f}) | {res['k'][0]}–{res['k'][1]} | {res['param']} {res['default']}"
            f" | {res['default_ari']:.3f} | {res['default_k']} | {lib_ari:.3f} | {lib_k} |"
        )
        summary[f"default/{s.name}"] = res | {"first": fs, "first_pieces": fsp}
    fj = first_similar_joint(for_joint[:2])
    tempo_lines += [
        "",
        "The weight picked in each fold on truth and speedvalley2026 together (the mean"
        " first similar over both on the other eight runs, as the clustering's penalty and"
        " threshold are picked), held out: truth"
        f" **{fj['first'][0]:.1%}**, speedvalley2026 **{fj['first'][1]:.1%}**; picks:"
        f" {', '.join(f'{w}×{c}' for w, c in sorted(fj['picks'].items()))}. The library's"
        f" weight ({TEMPO_WEIGHT}) is the pick most folds made.",
    ]
    summary["similar/joint"] = fj
    lines += tempo_lines
    jt = joint(sources[:2], motions)
    lines += [
        "",
        "### One default for both: penalty and threshold picked on truth and speedvalley2026 together",
        "",
        "For each run, the penalty and the threshold with the best mean ARI over the two"
        " sources on the other eight runs; picks: "
        + ", ".join(f"{p}/{t}×{c}" for (p, t), c in jt["picks"].most_common())
        + f". The library's defaults are the pick most folds made: penalty {PENALTY},"
        f" threshold {THRESHOLD}.",
        "",
        "| primitives | held-out ARI (lowest) |",
        "|---|---|",
    ]
    for s, figs in zip(sources[:2], jt["figures"], strict=True):
        lines.append(f"| {s.name} | {np.mean(figs):.3f} ({np.min(figs):.3f}) |")
    summary["joint"] = jt
    lines += attempts(sources[:2], motions)
    # the same nine runs as three performers
    from buyofu.symbols.cluster import suggest

    others = {
        r.name: other_performer(motions[r.name], *PERFORMERS[k % 3]) for k, r in enumerate(recs)
    }
    base = truth.shapes(motions)
    moved = truth.shapes(others)
    d0, d1 = distance_matrix(base), distance_matrix(moved)
    t0_, t1_ = with_tempo(d0, base), with_tempo(d1, moved)
    p0 = suggest(base, matrix=d0).labels
    p1 = suggest(moved, matrix=d1).labels
    index = {r.name: k % 3 for k, r in enumerate(recs)}
    performer = np.array([index[r] for r in truth.runs])
    lines += [
        "",
        "### The same runs as three performers",
        "",
        "Runs 2, 5, 8 turned by 90° about the vertical, 1.2 times larger and 0.75 times as"
        " fast; runs 3, 6, 9 turned by −135°, 0.85 times the size, 1.3 times as fast (the"
        " whole scene is transformed, as if each performer faced another wall):"
        f" truth-segment ARI with the default ({DEFAULT_CLUSTER_METHOD} {THRESHOLD})"
        f" {ari(truth.labels, p0, truth.scored):.3f} as recorded,"
        f" {ari(truth.labels, p1, truth.scored):.3f} transformed; first similar"
        f" {first_similar(d0, truth):.1%} and {first_similar(d1, truth):.1%} (from another"
        f" performer: {first_similar(d1, truth, performer):.1%}); the largest"
        f" change of any distance {np.abs(d1 - d0).max():.2g} body sizes"
        f" (median distance {np.median(d0):.2f}). The similar lists' distance (relative"
        f" duration weighted {TEMPO_WEIGHT}): first similar {first_similar(t0_, truth):.1%}"
        f" as recorded and {first_similar(t1_, truth):.1%} transformed (from another"
        f" performer: {first_similar(t1_, truth, performer):.1%}); the largest change of"
        f" any such distance {np.abs(t1_ - t0_).max():.2g} body sizes.",
    ]
    lines += ["", f"Computed in {time.perf_counter() - t0:.0f} s by `make symbols`.", ""]
    return lines, summary


# --- Attempts to raise the held-out figures (branch sym-bars) -------------------------
# Every attempt is scored the way the library's defaults are chosen: for each run, its
# parameters (penalty and cut included) are picked on the other eight runs by the mean
# ARI over truth and speedvalley2026, then the nine runs are clustered with that pick.


def joint_grid(
    sets: list[Set],
    mats: dict[Any, list[np.ndarray]],
    grid: list[tuple[Any, Any]],
    clus: Any,
) -> dict[str, Any]:
    """Leave-one-run-out of ``grid`` (``(matrix key, clustering value)``) over ``sets``
    together; ``clus(d, value)`` clusters one matrix."""
    runs = sorted(set(sets[0].runs), key=lambda r: int(re.sub(r"\D", "", r) or 0))
    full = {(k, g): clus(mats[g[0]][k], g[1]) for k in range(len(sets)) for g in grid}
    figures: list[list[float]] = [[] for _ in sets]
    ks: list[list[int]] = [[] for _ in sets]
    picks = []
    for held in runs:
        trains = [np.flatnonzero(s.runs != held) for s in sets]
        subs = {
            (k, key): mats[key][k][np.ix_(tr, tr)]
            for key in {g[0] for g in grid}
            for k, tr in enumerate(trains)
        }

        def score(
            g: tuple[Any, Any], subs: dict[Any, np.ndarray] = subs, trains: list[Any] = trains
        ) -> float:
            return float(
                np.mean(
                    [
                        ari(s.labels[tr], clus(subs[(k, g[0])], g[1]), s.scored[tr])
                        for k, (s, tr) in enumerate(zip(sets, trains, strict=True))
                    ]
                )
            )

        best = max(grid, key=lambda g: (score(g), -grid.index(g)))
        picks.append(best)
        for k, s in enumerate(sets):
            pred = full[(k, best)]
            figures[k].append(ari(s.labels, pred, s.scored))
            ks[k].append(len(set(pred[pred >= 0].tolist())))
    return {"figures": figures, "ks": ks, "picks": Counter(picks)}


def extra_channels(
    sets: list[Set], motions: dict[str, Any], elbow: float, speed: float
) -> list[list[Any]]:
    """The library's shapes with more of the arm: the elbow's channels (its position
    relative to the waist and its rotation, the same normalisation, weighted ``elbow``)
    and the hand's speed profile (its speed between samples over its mean speed, a
    dimensionless channel weighted ``speed``), pieces included."""
    import dataclasses

    from buyofu.body import auto_part_map

    out = []
    for s in sets:
        shapes: list[Any] = []
        for r in s.recs:
            m = motions[r.name]
            pm = auto_part_map(m)
            hands = describe(m, PART, s.spans[r.name])
            elbow_pm = dataclasses.replace(
                pm, roles={**pm.roles, "right_hand": pm.roles["right_elbow"]}
            )
            elbows = describe(m, PART, s.spans[r.name], part_map=elbow_pm)
            for h, e in zip(hands, elbows, strict=True):

                def cat(hs: np.ndarray, es: np.ndarray, f: float = e.scale / h.scale) -> Any:
                    parts = [hs]
                    if elbow > 0:
                        es = es.copy()
                        es[..., :3] *= f * elbow  # back to the hand's body size
                        es[..., 3] *= elbow
                        parts.append(es)
                    if speed > 0:
                        st = np.linalg.norm(np.diff(hs[..., :3], axis=-2), axis=-1)
                        st = np.concatenate([st[..., :1], st], axis=-1)
                        st = st / np.maximum(st.mean(axis=-1, keepdims=True), 1e-6) * speed
                        zero = np.zeros_like(st)
                        parts.append(np.stack([st, zero, zero, zero], axis=-1))
                    return np.concatenate(parts, axis=-1).astype(np.float32)

                rot = h.has_rotation
                if elbow > 0:
                    rot = rot + e.has_rotation
                if speed > 0:
                    rot = rot + (False,)
                shapes.append(
                    dataclasses.replace(
                        h,
                        series=cat(h.series, e.series),
                        windows=cat(h.windows, e.windows),
                        has_rotation=rot,
                    )
                )
        out.append(shapes)
    return out


def local_scaled(d: np.ndarray, k: int) -> np.ndarray:
    """Zelnik-Manor and Perona's self-tuning scale: ``d(i, j) / sqrt(s_i s_j)``, ``s_i``
    the distance from ``i`` to its ``k``-th nearest other primitive."""
    e = d + np.diag(np.full(len(d), np.inf))
    sig = np.maximum(
        np.partition(e, min(k, len(d) - 1) - 1, axis=1)[:, min(k, len(d) - 1) - 1], 1e-6
    )
    out = d / np.sqrt(np.outer(sig, sig))
    np.fill_diagonal(out, 0.0)
    return out


def first_by_rule(d: np.ndarray, s: Set, rule: str) -> float:
    """First similar from another run with the neighbour chosen by another rule than the
    plain distance: ``"scale5"`` the locally scaled distance (k = 5); ``"snn10"`` the
    most shared among the ten nearest (ties by distance); ``"mutual"`` the smaller of the
    larger of the two ranks (ties by distance)."""
    n = len(d)
    e = d + np.diag(np.full(n, np.inf))
    if rule == "scale5":
        score = local_scaled(d, 5)
    elif rule == "snn10":
        nn = np.argsort(e, axis=1)[:, :10]
        a = np.zeros((n, n))
        a[np.arange(n)[:, None], nn] = 1.0
        score = -(a @ a.T) + d / d.max()
    elif rule == "mutual":
        rank = np.argsort(np.argsort(e, axis=1), axis=1)
        score = np.maximum(rank, rank.T) + d / d.max()
    else:
        raise ValueError(rule)
    ok = []
    for i in np.flatnonzero(s.scored):
        row = np.where(s.runs != s.runs[i], score[i], np.inf)
        ok.append(s.labels[int(np.argmin(row))] == s.labels[i])
    return float(np.mean(ok))


def attempts(sets: list[Set], motions: dict[str, Any]) -> list[str]:
    thresholds = [round(float(x), 3) for x in np.arange(0.25, 0.651, 0.025)]

    def thr(d: np.ndarray, t: float) -> np.ndarray:
        return np.asarray(cluster_threshold(d, t)[0])

    def alone(d: np.ndarray, t: float) -> np.ndarray:
        return np.asarray(cluster_threshold(d, t, attach=False)[0])

    def scaled(d: np.ndarray, v: tuple[int, float]) -> np.ndarray:
        return thr(local_scaled(d, v[0]), v[1])

    base = [s.shapes(motions) for s in sets]
    base_mats = {p: [distance_matrix(x, penalty=p) for x in base] for p in PENALTIES}
    rows: list[tuple[str, dict[str, Any], float, float]] = []

    def add(name: str, mats: dict[Any, list[np.ndarray]], grid: list[Any], clus: Any) -> None:
        res = joint_grid(sets, mats, grid, clus)
        key = grid[0][0] if 1.5 not in mats else 1.5
        rows.append(
            (name, res, first_similar(mats[key][0], sets[0]), first_similar(mats[key][1], sets[1]))
        )

    add(
        "hand; threshold, a primitive the cut leaves alone joins no symbol (before)",
        base_mats,
        [(p, t) for p in PENALTIES for t in thresholds],
        alone,
    )
    add(
        "the library's default (hand; threshold; a lone primitive joins the nearest symbol)",
        base_mats,
        [(p, t) for p in PENALTIES for t in thresholds],
        thr,
    )

    def nn_join(d: np.ndarray, t: float) -> np.ndarray:
        pred = alone(d, t)
        e = d + np.diag(np.full(len(d), np.inf))
        out = pred.copy()
        for i in np.flatnonzero(pred < 0):
            j = next((j for j in np.argsort(e[i]) if pred[j] >= 0), None)
            if j is not None:
                out[i] = pred[j]
        return out

    add(
        "hand; threshold, a lone primitive joins its nearest neighbour's symbol",
        base_mats,
        [(p, t) for p in PENALTIES for t in thresholds],
        nn_join,
    )

    def gap_cut(d: np.ndarray, band: tuple[float, float]) -> np.ndarray:
        from scipy.cluster.hierarchy import linkage
        from scipy.spatial.distance import squareform

        lo, hi = band
        heights = linkage(squareform(d, checks=False), "average")[:, 2]
        h = np.concatenate([[0.0], heights, [np.inf]])
        widest, cut = -1.0, (lo + hi) / 2
        for a, b in zip(h[:-1], h[1:], strict=True):
            a2, b2 = max(a, lo), min(b, hi)
            if b2 > a2 and b2 - a2 > widest:
                widest, cut = b2 - a2, (a2 + b2) / 2
        return thr(d, cut)

    bands = [(a, round(a + w, 3)) for w in (0.05, 0.1, 0.15) for a in (0.25, 0.3, 0.325, 0.35)]
    add(
        "hand; cut in the widest gap of the tree's heights inside a band (band picked in the folds)",
        base_mats,
        [(p, b) for p in PENALTIES for b in bands],
        gap_cut,
    )
    for elbow, speed in ((0.5, 0.0), (1.0, 0.0), (0.0, 0.1), (0.0, 0.2), (0.5, 0.1)):
        shapes = extra_channels(sets, motions, elbow, speed)
        mats = {p: [distance_matrix(x, penalty=p) for x in shapes] for p in PENALTIES}
        what = []
        if elbow:
            what.append(f"elbow ×{elbow}")
        if speed:
            what.append(f"speed profile ×{speed}")
        add(
            f"hand + {', '.join(what)}; threshold",
            mats,
            [(p, t) for p in PENALTIES for t in thresholds],
            thr,
        )
    cuts = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 3.0]
    for ks in ((2, 3), (6, 8, 10)):
        add(
            f"hand; locally scaled, k ∈ {{{', '.join(map(str, ks))}}} picked in the folds",
            base_mats,
            [(p, (k, t)) for p in PENALTIES for k in ks for t in cuts],
            scaled,
        )
    lines = [
        "",
        "### Attempts to raise the held-out figures",
        "",
        "Each row's parameters (the piece penalty 1.3–1.6, the cut, and the row's own"
        " constant where it has a choice) are picked inside each leave-one-run-out fold by"
        " the mean ARI over truth and speedvalley2026 on the other eight runs, as the"
        " library's defaults are; held-out ARI: mean (lowest) over the nine folds; k: the"
        " number of symbols chosen over the folds.",
        "",
        "| features; clustering | first similar (truth) | (speedvalley2026) | truth: held-out ARI | k"
        " | speedvalley2026: held-out ARI | k | picks (most common) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, res, f0, f1 in rows:
        (a, b), (ka, kb) = res["figures"], res["ks"]
        picks = ", ".join(f"{k}×{c}" for k, c in res["picks"].most_common(3))
        lines.append(
            f"| {name} | {f0:.1%} | {f1:.1%} | {np.mean(a):.3f} ({np.min(a):.3f}) | {min(ka)}–{max(ka)}"
            f" | {np.mean(b):.3f} ({np.min(b):.3f}) | {min(kb)}–{max(kb)} | {picks} |"
        )
    lines += [
        "",
        "How sharp the cut is (penalty 1.5, all nine runs, ARI and the number of symbols),"
        " before and with lone primitives joining the nearest symbol:",
        "",
        "| threshold | " + " | ".join(f"{t}" for t in thresholds[:12]) + " |",
        "|---|" + "---|" * len(thresholds[:12]),
    ]
    for k, s in enumerate(sets):
        for name, fn in (("before", alone), ("joins", thr)):
            cells = []
            for t in thresholds[:12]:
                pred = fn(base_mats[1.5][k], t)
                n_sym = len(set(pred[pred >= 0].tolist()))
                cells.append(f"{ari(s.labels, pred, s.scored):.2f} ({n_sym})")
            lines.append(f"| {s.name}, {name} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "The nearest primitive from another run chosen by another rule (the default"
        " distance, penalty 1.5):",
        "",
        "| rule | first similar (truth) | (speedvalley2026) |",
        "|---|---|---|",
        f"| the distance (the library) | {first_similar(base_mats[1.5][0], sets[0]):.1%}"
        f" | {first_similar(base_mats[1.5][1], sets[1]):.1%} |",
    ]
    for rule, what in (
        ("scale5", "locally scaled distance, k = 5"),
        ("snn10", "most shared of the ten nearest"),
        ("mutual", "mutual rank"),
    ):
        lines.append(
            f"| {what} | {first_by_rule(base_mats[1.5][0], sets[0], rule):.1%}"
            f" | {first_by_rule(base_mats[1.5][1], sets[1], rule):.1%} |"
        )
    return lines


def write(out: Path, lines: list[str]) -> None:
    begin, end = "<!-- symbols:begin -->", "<!-- symbols:end -->"
    text = out.read_text(encoding="utf-8") if out.exists() else f"# Symbols\n\n{begin}\n{end}\n"
    if begin not in text or end not in text:
        text += f"\n{begin}\n{end}\n"
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    block = "\n".join(["", "_Generated by `make symbols`; do not edit by hand._", "", *lines])
    out.write_text(head + begin + block + end + tail, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--out", default="docs/symbols.md")
    args = ap.parse_args(argv)
    data = Path(args.data)
    if not (data / "dfki").is_dir():
        print(f"bench/symbols.py: {data / 'dfki'}: no DFKI takes there", file=sys.stderr)
        return 2
    lines, _ = run(data)
    write(Path(args.out), lines)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
