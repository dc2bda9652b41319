"""Choose, cross-validate and stress ``speedvalley2026`` on the shared DFKI recordings.

The nine DFKI runs are one subject doing one task (seated pick and place): every figure
here is "within one subject, one task".

Protocol (nested leave-one-run-out, three levels): for each of the 9 runs, the inner
steps choose the pick rule and then every parameter (``body_frame`` and ``noise_k``
included) on the other 8 runs, and the outer step scores the held-out run with that pick
through the real pipeline (``segment()``); the 9 held-out scores are pooled. The pick
maximises ``F1(±5) + F1(±10)`` pooled over the 8 runs, after averaging each grid point's
criterion over its one-step neighbours along each numeric parameter ``radius`` times
(0: the plain maximum; 1: a flat optimum; 2: a flatter one); ties go to the first in
grid order (``noise_k`` is listed from large to small, ``body_frame`` from ``auto``, so
the more robust setting wins a tie). The radius (:data:`RADII`) is chosen on the same 8
runs by a leave-one-run-out among them (:func:`choose_radius`). The pick scores its runs
twice, as recorded and with 2 mm of added jitter, and averages: the runs are clean, so
without that no run could choose the noise term. The shipped defaults are what the same
steps pick on all 9.

Also printed (and written with ``--markdown``): the same protocol with the first
version's rule (fixed shares only: ``noise_k = 0``, ``body_frame = world``, plain
maximum), the sensitivity of the defaults (each parameter one grid step either side),
held-out figures on perturbed takes (added jitter, the take played faster and slower,
a performer with a shorter and a longer reach), and part counts on the CMU takes.

    .venv/bin/python bench/tune_speedvalley2026.py [--data ../shared/data] [--quick]
        [--markdown docs/accuracy.md]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import time
from pathlib import Path
from typing import Any

import numpy as np

from buyofu.body import auto_part_map
from buyofu.features import prepare_part
from buyofu.metrics import Score, pooled, score
from buyofu.motion import Motion
from buyofu.segment import segment
from buyofu.segment.base import finish
from buyofu.segment.speedvalley2026 import (
    FRAMES,
    PeakTable,
    SpeedValley2026Params,
    frame_for,
    movements,
    part_speeds,
    peak_table,
    smoothing_gain,
    valley_boundaries,
)

# The dataset helpers (where the shared data's files are and how they are read):
# bench/accuracy.py, a neighbour of this script, or bench.accuracy from the tests.
try:
    from accuracy import read_recording, shared_recordings
except ImportError:
    from bench.accuracy import read_recording, shared_recordings

NAME = "speedvalley2026"
AFPS = 30.0
TOLS = (5.0, 10.0, 15.0)
AUGMENT_JITTER_M = 0.002
# the pick rules each fold chooses between (radius of the neighbourhood averaging)
RADII = (0, 1, 2)
# parameters the valley step sees only through the movements they select
PEAK_ONLY = ("move_prom", "noise_k")
# numeric parameters first (the neighbourhood is taken along these), body_frame last
GRID: dict[str, list[Any]] = {
    "smooth_s": [1 / 30, 0.05, 2 / 30, 0.1],
    "move_prom": [0.05, 0.10, 0.15, 0.20],
    "rest_level": [0.06, 0.09, 0.12, 0.15],
    "edge_share": [0.04, 0.06, 0.08, 0.10, 0.12],
    "min_rest_s": [0.2, 0.3, 0.4, 0.5, 0.6],
    "noise_k": [16.0, 12.0, 8.0, 6.0],
    "body_frame": list(FRAMES),
}
QUICK_GRID: dict[str, list[Any]] = {
    "smooth_s": [0.05],
    "move_prom": [0.05, 0.10, 0.15],
    "rest_level": [0.09, 0.12],
    "edge_share": [0.04, 0.06, 0.08],
    "min_rest_s": [0.3, 0.4, 0.5],
    "noise_k": [12.0, 8.0, 6.0],
    "body_frame": ["auto", "world", "waist_origin"],
}
# noise_k starts at 6: a bump within a few deviations of the jitter is noise. On the
# synthetic jittery take of tests/core/test_speedvalley2026.py (12 mm at 120 fps), the
# 10 s inside the jittery stretch get 26 boundaries at noise_k = 0, 15 at 4, 8 at 6, 1 at
# 8, none at 12 (smooth_s 0.05); the DFKI runs are too clean to tell these apart.
# The first version's rule: fixed shares only (noise_k = 0), the world frame.
V1_GRID: dict[str, list[Any]] = {**GRID, "noise_k": [0.0], "body_frame": ["world"]}
V1_QUICK_GRID: dict[str, list[Any]] = {**QUICK_GRID, "noise_k": [0.0], "body_frame": ["world"]}
# the first version's shipped defaults, for comparison
V1 = {
    "smooth_s": 0.05,
    "move_prom": 0.10,
    "rest_level": 0.12,
    "edge_share": 0.06,
    "min_rest_s": 0.4,
    "noise_k": 0.0,
    "body_frame": "world",
}


# ---------------------------------------------------------------------------
# Scoring a grid fast: the curve-only work once per (run, frame, smooth_s)


@dataclasses.dataclass
class Run:
    name: str
    motion: Motion
    truth: list[int]
    truth_fps: float


def to_native(bounds: list[int], fps: float, n_frames: int) -> list[int]:
    out: list[int] = []
    for b in bounds:
        f = min(max(int(round(b * fps / AFPS)), 1), n_frames - 1)
        if not out or f > out[-1]:
            out.append(f)
    return out


def fast_detect(run: Run, params: dict[str, Any]) -> list[int]:
    """The grid's shortcut for one setting (part RAM); must equal :func:`detect`."""
    m = run.motion
    pm = auto_part_map(m)
    p = SpeedValley2026Params.from_dict(params)
    frame, _ = frame_for(m, pm, "RAM", p.body_frame)
    feeds = prepare_part(m, pm, "RAM", frame, analysis_fps=AFPS)
    v, raw, _ = part_speeds(feeds, AFPS, p.smooth_s)
    table = peak_table(v, raw, AFPS, smoothing_gain(AFPS, p.smooth_s))
    found, _ = valley_boundaries(table.speed, AFPS, p, table=table)
    return to_native(finish(found, v.shape[0])[0], m.fps, m.n_frames)


def run_score(run: Run, det: list[int], tol: float, truth: list[int] | None = None) -> Score:
    m = run.motion
    return score(
        det,
        run.truth if truth is None else truth,
        fps=m.fps,
        n_frames=m.n_frames,
        tolerance=tol,
        truth_fps=run.truth_fps,
    )


def grid_counts(
    runs: list[Run], grid: dict[str, list[Any]]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(matched, n_d, n_c)``, each of shape grid shape + (runs, tolerances)."""
    keys = list(grid)
    shape = tuple(len(grid[k]) for k in keys)
    matched = np.zeros((*shape, len(runs), len(TOLS)))
    n_d = np.zeros_like(matched)
    n_c = np.zeros_like(matched)
    for ri, run in enumerate(runs):
        m = run.motion
        pm = auto_part_map(m)
        tables: dict[tuple[str, float], tuple[PeakTable, int]] = {}
        for fi, bf in enumerate(grid["body_frame"]):
            frame, _ = frame_for(m, pm, "RAM", bf)
            for si, smooth in enumerate(grid["smooth_s"]):
                if (frame, smooth) not in tables:
                    feeds = prepare_part(m, pm, "RAM", frame, analysis_fps=AFPS)
                    v, raw, _ = part_speeds(feeds, AFPS, smooth)
                    gain = smoothing_gain(AFPS, smooth)
                    tables[frame, smooth] = (peak_table(v, raw, AFPS, gain), v.shape[0])
                table, n = tables[frame, smooth]
                twin = next(
                    (
                        j
                        for j, b in enumerate(grid["body_frame"][:fi])
                        if frame_for(m, pm, "RAM", b)[0] == frame
                    ),
                    None,
                )
                if twin is not None:  # same frame as an earlier setting (auto = world at rest)
                    src: list[Any] = [slice(None)] * len(keys)
                    dst: list[Any] = [slice(None)] * len(keys)
                    src[keys.index("smooth_s")] = dst[keys.index("smooth_s")] = si
                    src[keys.index("body_frame")], dst[keys.index("body_frame")] = twin, fi
                    for arr in (matched, n_d, n_c):
                        arr[(*dst, ri)] = arr[(*src, ri)]
                    continue
                rest = [k for k in keys if k not in ("smooth_s", "body_frame")]
                # the valleys depend on the shares only through the movements found, so
                # settings that find the same movements share one run of the valley step
                # (on a clean take every noise_k does); the same boundaries, one score
                found_for: dict[tuple[Any, ...], tuple[int, ...]] = {}
                scored: dict[tuple[int, ...], list[Score]] = {}
                for idx in itertools.product(*[range(len(grid[k])) for k in rest]):
                    values = {k: grid[k][i] for k, i in zip(rest, idx, strict=True)}
                    p = SpeedValley2026Params(smooth_s=smooth, body_frame=bf, **values)
                    key = (
                        movements(table, p).tobytes(),
                        *(v for k, v in values.items() if k not in PEAK_ONLY),
                    )
                    if key not in found_for:
                        found, _ = valley_boundaries(table.speed, AFPS, p, table=table)
                        bounds, _, _ = finish(found, n)
                        found_for[key] = tuple(to_native(bounds, m.fps, m.n_frames))
                    det = found_for[key]
                    if det not in scored:
                        scored[det] = [run_score(run, list(det), tol) for tol in TOLS]
                    full = dict(zip(rest, idx, strict=True))
                    full["smooth_s"], full["body_frame"] = si, fi
                    at = tuple(full[k] for k in keys)
                    for ti, s in enumerate(scored[det]):
                        matched[(*at, ri, ti)] = s.matched
                        n_d[(*at, ri, ti)] = s.n_d
                        n_c[(*at, ri, ti)] = s.n_c
    return matched, n_d, n_c


Counts = tuple[np.ndarray, np.ndarray, np.ndarray]


def criterion(counts: list[Counts], train: list[int]) -> np.ndarray:
    """Pooled F1(±5) + F1(±10) over the runs ``train``, per grid point, averaged over the
    versions of the runs in ``counts`` (as recorded, and with added jitter)."""
    total = np.zeros(counts[0][0].shape[:-2])
    for version in counts:
        m, d, c = (x[..., train, :].sum(axis=-2) for x in version)
        f1 = np.where(d + c > 0, 2 * m / np.maximum(d + c, 1), 1.0)
        total += f1[..., 0] + f1[..., 1]
    return np.asarray(total / len(counts))


def numeric_axes(grid: dict[str, list[Any]]) -> int:
    """How many leading axes of ``grid`` are numeric (the choices of a rule come last)."""
    n = 0
    for vals in grid.values():
        if not all(isinstance(v, (int, float)) for v in vals):
            break
        n += 1
    return n


def neighbourhood_mean(crit: np.ndarray, numeric_axes: int) -> np.ndarray:
    """Mean of each point and its existing one-step neighbours along the numeric axes."""
    total = crit.copy()
    count = np.ones_like(crit)
    for ax in range(numeric_axes):
        n = crit.shape[ax]
        for shift in (-1, 1):
            lo, hi = max(0, -shift), n - max(0, shift)
            src = [slice(None)] * crit.ndim
            dst = [slice(None)] * crit.ndim
            dst[ax] = slice(lo, hi)
            src[ax] = slice(lo + shift, hi + shift)
            total[tuple(dst)] += crit[tuple(src)]
            count[tuple(dst)] += 1
    return np.asarray(total / count)


def pick(
    counts: list[Counts],
    grid: dict[str, list[Any]],
    train: list[int],
    *,
    flat: bool = True,
    radius: int | None = None,
) -> dict[str, Any]:
    """The inner step: the grid point the rule picks on the runs ``train``.

    ``radius``: how many times the criterion is averaged over each point's one-step
    neighbours before its maximum is taken (0: the plain maximum; 1: the point and its
    neighbours; 2: that again, which reaches two steps). Default: 1 if ``flat``, else 0.
    """
    at = _pick_at(counts, grid, train, (1 if flat else 0) if radius is None else radius)
    return {k: grid[k][i] for k, i in zip(grid, at, strict=True)}


def _pick_at(
    counts: list[Counts], grid: dict[str, list[Any]], train: list[int], radius: int
) -> tuple[int, ...]:
    crit = criterion(counts, train)
    for _ in range(radius):
        crit = neighbourhood_mean(crit, numeric_axes(grid))
    crit = np.round(crit, 9)
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(crit)), crit.shape))


def inner_held_out(
    counts: list[Counts], grid: dict[str, list[Any]], train: list[int], radius: int
) -> float:
    """Pooled F1(±5) + F1(±10) of a leave-one-run-out inside ``train``: each of its runs
    scored (as recorded, ``counts[0]``) at the point ``radius`` picks on the others."""
    m = np.zeros(len(TOLS))
    d = np.zeros(len(TOLS))
    c = np.zeros(len(TOLS))
    for j in train:
        at = _pick_at(counts, grid, [i for i in train if i != j], radius)
        m += counts[0][0][at][j]
        d += counts[0][1][at][j]
        c += counts[0][2][at][j]
    f1 = 2 * m / np.maximum(d + c, 1)
    return float(np.round(f1[0] + f1[1], 9))


def choose_radius(counts: list[Counts], grid: dict[str, list[Any]], train: list[int]) -> int:
    """The pick rule chosen on the runs ``train`` alone: the radius of :data:`RADII` whose
    leave-one-run-out inside ``train`` scores best (ties: the first)."""
    scores = [inner_held_out(counts, grid, train, r) for r in RADII]
    return RADII[int(np.argmax(scores))]


def nested_cv(
    runs: list[Run],
    counts: list[Counts],
    grid: dict[str, list[Any]],
    **kw: Any,
) -> list[dict[str, Any]]:
    """The pick of each outer fold (fold ``k`` holds out run ``k``)."""
    idx = list(range(len(runs)))
    return [pick(counts, grid, [i for i in idx if i != k], **kw) for k in idx]


def nested_cv_rule(
    runs: list[Run], counts: list[Counts], grid: dict[str, list[Any]]
) -> tuple[list[dict[str, Any]], list[int]]:
    """Three levels: each outer fold chooses the pick rule (:func:`choose_radius`) on its
    own runs, then picks the grid point with that rule on the same runs. Returns the
    picks and the radius of each fold; the held-out run takes part in neither."""
    idx = list(range(len(runs)))
    picks: list[dict[str, Any]] = []
    radii: list[int] = []
    for k in idx:
        train = [i for i in idx if i != k]
        r = choose_radius(counts, grid, train)
        radii.append(r)
        picks.append(pick(counts, grid, train, radius=r))
    return picks, radii


def detect(motion: Motion, params: dict[str, Any]) -> list[int]:
    """The real pipeline, part RAM."""
    return segment(motion, method=NAME, params=params, parts=["RAM"]).parts["RAM"].boundaries


def held_out(
    runs: list[Run],
    choices: list[dict[str, Any]],
    perturb: Any = None,
) -> dict[float, Score]:
    """Pooled held-out scores: run ``k`` (perturbed) segmented with fold ``k``'s pick."""
    per: dict[float, list[Score]] = {t: [] for t in TOLS}
    for run, params in zip(runs, choices, strict=True):
        motion, truth = (run.motion, run.truth) if perturb is None else perturb(run)
        r = dataclasses.replace(run, motion=motion)
        det = detect(motion, params)
        for t in TOLS:
            per[t].append(run_score(r, det, t, truth))
    return {t: pooled(per[t]) for t in TOLS}


# ---------------------------------------------------------------------------
# Perturbations of a take (the truth moves with the take where time changes)


def with_jitter(sd_m: float, seed: int = 0) -> Any:
    def f(run: Run) -> tuple[Motion, list[int]]:
        m = run.motion
        rng = np.random.default_rng(seed)
        pos = m.positions + rng.normal(0.0, sd_m, m.positions.shape).astype(m.positions.dtype)
        return dataclasses.replace(m, positions=pos), run.truth

    return f


def played_at(rate: float) -> Any:
    """The take performed ``rate`` times as fast (same capture rate, fewer frames)."""

    def f(run: Run) -> tuple[Motion, list[int]]:
        m = run.motion
        n_new = int(np.floor((m.n_frames - 1) / rate)) + 1
        t = np.arange(n_new) * rate
        src = np.arange(m.n_frames)

        def interp(a: np.ndarray) -> np.ndarray:
            flat = a.reshape(m.n_frames, -1)
            out = np.stack([np.interp(t, src, flat[:, j]) for j in range(flat.shape[1])], axis=1)
            return out.reshape((n_new, *a.shape[1:])).astype(a.dtype)

        ori = None
        if m.orientations is not None:
            ori = interp(m.orientations)
            norm = np.linalg.norm(ori, axis=-1, keepdims=True)
            ori = np.where(norm > 0, ori / np.where(norm > 0, norm, 1), ori)
        moved = dataclasses.replace(m, positions=interp(m.positions), orientations=ori)
        n_truth = int(np.floor((m.n_frames - 1) * run.truth_fps / m.fps / rate)) + 1
        truth = sorted({int(round(b / rate)) for b in run.truth} & set(range(1, n_truth - 1)))
        return moved, truth

    return f


def reach(factor: float) -> Any:
    """A performer whose points are ``factor`` times as far from the waist."""

    def f(run: Run) -> tuple[Motion, list[int]]:
        m = run.motion
        pm = auto_part_map(m)
        w = m.positions[:, m.index(pm.roles["root"]), :][:, None, :]
        pos = w + factor * (m.positions - w)
        return dataclasses.replace(m, positions=pos.astype(m.positions.dtype)), run.truth

    return f


PERTURBATIONS: list[tuple[str, Any]] = [
    ("jitter 1 mm (sd, every point, every frame)", with_jitter(0.001)),
    ("jitter 3 mm", with_jitter(0.003)),
    ("played 0.8x as fast", played_at(0.8)),
    ("played 1.25x as fast", played_at(1.25)),
    ("reach 0.8x (points scaled about the waist)", reach(0.8)),
    ("reach 1.25x", reach(1.25)),
]


# ---------------------------------------------------------------------------
# Report


def fmt_choice(c: dict[str, Any]) -> str:
    out = []
    for k, v in c.items():
        out.append(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}")
    return ", ".join(out)


def row(label: str, S: dict[float, Score]) -> str:
    s5, s10 = S[5.0], S[10.0]
    return (
        f"| {label} | {s10.f1:.3f} | {s5.f1:.3f} | {s10.c_n:.1f} | {s10.ratio:.3f}"
        f" | {s5.precision:.3f} / {s5.recall:.3f} |"
    )


def sensitivity(
    runs: list[Run],
    counts: Counts,
    grid: dict[str, list[Any]],
    best: dict[str, Any],
) -> list[str]:
    """Pooled F1 on all 9 runs with the defaults, each parameter one grid step off."""
    keys = list(grid)
    at = [grid[k].index(best[k]) for k in keys]
    allr = list(range(len(runs)))

    def f1s(point: list[int]) -> tuple[float, float]:
        m, d, c = (x[tuple(point)][allr].sum(axis=0) for x in counts)
        f = 2 * m / np.maximum(d + c, 1)
        return float(f[0]), float(f[1])

    base = f1s(at)
    lines = [
        "| parameter | default | one step down: value, F1 ±5 / ±10 | one step up: value,"
        " F1 ±5 / ±10 |",
        "|---|---|---|---|",
        f"| (the defaults) | | {base[0]:.3f} / {base[1]:.3f} | |",
    ]
    numeric = numeric_axes(grid)
    for ki, k in enumerate(keys[:numeric]):
        cells = []
        # grid order may run large to small (noise_k); "down" is the smaller value
        steps = sorted([-1, 1], key=lambda s: grid[k][min(max(at[ki] + s, 0), len(grid[k]) - 1)])
        for s in steps:
            j = at[ki] + s
            if not 0 <= j < len(grid[k]):
                cells.append("(edge of the grid)")
                continue
            point = list(at)
            point[ki] = j
            a, b = f1s(point)
            mark = " **below a bar**" if a < 0.88 or b < 0.94 else ""
            cells.append(f"{grid[k][j]:.3g}: {a:.3f} / {b:.3f}{mark}")
        lines.append(f"| {k} | {best[k]:.3g} | {cells[0]} | {cells[1]} |")
    for fi, k in enumerate(keys[numeric:], start=numeric):
        others = []
        for j, choice in enumerate(grid[k]):
            if choice == best[k]:
                continue
            point = list(at)
            point[fi] = j
            a, b = f1s(point)
            others.append(f"{choice}: {a:.3f} / {b:.3f}")
        lines.append(f"| {k} | {best[k]} | {'; '.join(others)} | |")
    return lines


def cmu_counts(data_recs: list[Any], v2: dict[str, Any]) -> list[str]:
    lines = [
        "| take | method | HD | BD | RAM | LAM | LG | most RAM boundaries in 13 s | union N_d / N_c"
        " | union C_10 | frame used (arms) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data_recs:
        m = read_recording(r)
        for label, method, params in (
            ("yukawa2004", "yukawa2004", None),
            ("speedvalley2026 v1 (world, fixed shares)", NAME, V1),
            ("speedvalley2026 (defaults)", NAME, v2),
        ):
            res = segment(m, method=method, params=params)
            counts = [len(res.parts[p].boundaries) + 1 for p in ("HD", "BD", "RAM", "LAM", "LG")]
            ram = np.asarray(res.parts["RAM"].boundaries) / m.fps
            densest = int(np.max(np.searchsorted(ram, ram + 13.0) - np.arange(ram.size), initial=0))
            s = score(
                res.union_boundaries(),
                r.truth.boundaries,
                fps=m.fps,
                n_frames=m.n_frames,
                tolerance=10.0,
                truth_fps=r.truth.fps,
            )
            frame = "-"
            if method == NAME:
                notes = [n for n in res.parts["RAM"].notes if n.startswith("body frame")]
                frame = (
                    notes[0].removeprefix("body frame auto: ")
                    if notes
                    else str(params.get("body_frame") if params else "")
                )
            lines.append(
                f"| {r.name} | {label} | {' | '.join(map(str, counts))} | {densest} | {s.ratio:.1f}"
                f" | {s.c_n:.0f} % | {frame} |"
            )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--data", type=Path, default=Path(__file__).resolve().parents[1].parent / "shared" / "data"
    )
    ap.add_argument("--quick", action="store_true", help="a small grid (for a fast check)")
    ap.add_argument("--markdown", type=Path, help="append the held-out section to this file")
    args = ap.parse_args()
    t0 = time.time()
    recs = shared_recordings(args.data)
    dfki = [r for r in recs if r.dataset == "dfki"]
    cmu = [r for r in recs if r.dataset == "cmu"]
    runs = [Run(r.name, read_recording(r), list(r.truth.boundaries), r.truth.fps) for r in dfki]
    grid = QUICK_GRID if args.quick else GRID
    keys = list(grid)
    n_points = int(np.prod([len(v) for v in grid.values()]))
    clean = grid_counts(runs, grid)
    # the inner step also sees its 8 runs with added jitter (2 mm, a level the
    # perturbation table below does not use), so the noise term can be chosen at all
    aug = with_jitter(AUGMENT_JITTER_M, seed=1)
    jittered = grid_counts([dataclasses.replace(r, motion=aug(r)[0]) for r in runs], grid)
    counts = [clean, jittered]
    print(f"grid: {n_points} points over {', '.join(keys)} ({time.time() - t0:.0f} s)")

    choices, radii = nested_cv_rule(runs, counts, grid)
    held = held_out(runs, choices)
    # each pick rule on its own (the rule fixed for every fold); radius 1 is version
    # 2.0's protocol, the "before" figures
    fixed = {r: held_out(runs, nested_cv(runs, counts, grid, radius=r)) for r in RADII}
    differ = [
        r.name
        for r, c in zip(runs, choices, strict=True)
        if fast_detect(r, c) != detect(r.motion, c)
    ]
    print(
        f"  the grid's shortcut equals segment() on {len(runs) - len(differ)} of {len(runs)} folds {differ}"
    )
    every = list(range(len(runs)))
    radius_all = choose_radius(counts, grid, every)
    defaults = pick(counts, grid, every, radius=radius_all)
    # the first version's rule: fixed shares only, world frame, the plain maximum
    v1_grid = V1_QUICK_GRID if args.quick else V1_GRID
    v1_choices = nested_cv(runs, [grid_counts(runs, v1_grid)], v1_grid, flat=False)
    v1_held = held_out(runs, v1_choices)
    for r, S in fixed.items():
        print(f"  (pick rule fixed at radius {r}: F1@10={S[10.0].f1:.3f} F1@5={S[5.0].f1:.3f})")
    print("held-out (nested leave-one-run-out, the pick rule chosen inside each fold):")
    for run, c, r in zip(runs, choices, radii, strict=True):
        print(f"  {run.name:14} radius {r}: {fmt_choice(c)}")
    for label, S in (("this version", held), ("v1 rule", v1_held)):
        s5, s10 = S[5.0], S[10.0]
        print(
            f"  {label:12} F1@10={s10.f1:.3f} F1@5={s5.f1:.3f} C10={s10.c_n:.1f}"
            f" Nd/Nc={s10.ratio:.3f} P/R@5={s5.precision:.3f}/{s5.recall:.3f}"
        )
    print(f"  defaults (the rule on all 9, radius {radius_all}): {fmt_choice(defaults)}")
    shipped = SpeedValley2026Params().to_dict()
    same = all(
        (abs(shipped[k] - v) < 1e-9) if isinstance(v, float) else shipped[k] == v
        for k, v in defaults.items()
    )
    print(f"  shipped defaults {'match' if same else 'DIFFER: ' + fmt_choice(shipped)}")

    sens = sensitivity(runs, clean, grid, defaults)
    print("\n".join(sens))
    pert_rows = []
    for label, fn in PERTURBATIONS:
        a = held_out(runs, choices, fn)
        b = held_out(runs, v1_choices, fn)
        pert_rows.append((label, a, b))
        print(
            f"  {label:44} this F1@10={a[10.0].f1:.3f} F1@5={a[5.0].f1:.3f}"
            f" Nd/Nc={a[10.0].ratio:.2f} | v1 F1@10={b[10.0].f1:.3f} F1@5={b[5.0].f1:.3f}"
            f" Nd/Nc={b[10.0].ratio:.2f}"
        )
    per_y: dict[float, list[Score]] = {t: [] for t in TOLS}
    for run in runs:
        det = segment(run.motion, parts=["RAM"]).parts["RAM"].boundaries  # yukawa2004
        for t in TOLS:
            per_y[t].append(run_score(run, det, t))
    yukawa = {t: pooled(per_y[t]) for t in TOLS}
    print(
        f"  yukawa2004 defaults on DFKI: F1@10={yukawa[10.0].f1:.3f} F1@5={yukawa[5.0].f1:.3f}"
        f" Nd/Nc={yukawa[10.0].ratio:.2f} P@10={yukawa[10.0].precision:.3f}"
    )
    cmu_lines = cmu_counts(cmu, {k: defaults[k] for k in keys})
    print("\n".join(cmu_lines))
    print(f"done in {time.time() - t0:.1f} s")
    if args.markdown:
        write_markdown(
            args.markdown,
            grid,
            n_points,
            runs,
            choices,
            held,
            v1_held,
            defaults,
            sens,
            pert_rows,
            cmu_lines,
            yukawa,
            fixed,
            radii,
            radius_all,
        )


def write_markdown(
    path: Path,
    grid: dict[str, list[Any]],
    n_points: int,
    runs: list[Run],
    choices: list[dict[str, Any]],
    held: dict[float, Score],
    v1_held: dict[float, Score],
    defaults: dict[str, Any],
    sens: list[str],
    pert_rows: list[tuple[str, dict[float, Score], dict[float, Score]]],
    cmu_lines: list[str],
    yukawa: dict[float, Score],
    fixed: dict[int, dict[float, Score]],
    radii: list[int],
    radius_all: int,
) -> None:
    s5, s10 = held[5.0], held[10.0]
    before = fixed[1]

    def mark(ok: bool) -> str:
        return "met" if ok else "**missed**"

    grid_text = "; ".join(
        f"{k} {', '.join(f'{v:.3g}' if isinstance(v, float) else str(v) for v in vals)}"
        for k, vals in grid.items()
    )
    lines = [
        "## speedvalley2026: held-out figures within one subject, one task",
        "",
        "All nine DFKI runs are one subject (subject 1) doing one task (seated pick and"
        " place, right hand). Every figure in this section is **within one subject, one"
        " task**; on other subjects of the same task the first version fell just short of"
        " its bars (F1 ±10 0.938, F1 ±5 0.871), so read these as an upper bound.",
        "",
        "Nested leave-one-run-out, three levels: for each run, every parameter"
        " (body_frame and noise_k included) and the rule that picks them were chosen on the"
        " other 8 runs, and the held-out run was segmented with that pick through the real"
        " pipeline; the 9 held-out scores are pooled. The pick maximises pooled F1 ±5 +"
        " F1 ±10 over the 8 runs, over the 8 runs as recorded and with"
        f" {AUGMENT_JITTER_M * 1000:g} mm of added jitter (the recorded runs are clean, so"
        " without that no run could choose the noise term; the perturbation table below uses"
        " other levels), after averaging each grid point's criterion over its one-step"
        " neighbours `radius` times (0: the plain maximum; 1: the point and its neighbours,"
        " version 2.0's rule; 2: that twice, a flat optimum two steps wide). The radius is"
        " itself chosen inside the fold: each of the 8 runs is scored at the point picked on"
        " the other 7 with each radius, and the radius with the best pooled score over the 8"
        " is used (ties: the smaller). The shipped defaults are the same three steps on all 9"
        f" (radius {radius_all}): {fmt_choice(defaults)}. Grid ({n_points} points):"
        f" {grid_text}. noise_k starts at 6 by design: on the synthetic jittery take of the"
        " tests (10 s of 12 mm jitter), 0 gives 26 boundaries inside the jitter, 4 gives 15,"
        " 6 gives 8, 8 gives 1, 12 none. Reproduce: `make accuracy`"
        " (`bench/tune_speedvalley2026.py`).",
        "",
        "| figure | held-out | bar | | before: version 2.0's protocol (radius 1) |"
        " first version's rule |",
        "|---|---|---|---|---|---|",
        f"| F1 at ±10 | {s10.f1:.3f} | >= 0.94 | {mark(s10.f1 >= 0.94)} |"
        f" {before[10.0].f1:.3f} | {v1_held[10.0].f1:.3f} |",
        f"| F1 at ±5 | {s5.f1:.3f} | >= 0.88 | {mark(s5.f1 >= 0.88)} |"
        f" {before[5.0].f1:.3f} | {v1_held[5.0].f1:.3f} |",
        f"| C_10 | {s10.c_n:.1f} % | >= 96 % | {mark(s10.c_n >= 96)} |"
        f" {before[10.0].c_n:.1f} % | {v1_held[10.0].c_n:.1f} % |",
        f"| N_d / N_c | {s10.ratio:.3f} | 0.9 - 1.1 | {mark(0.9 <= s10.ratio <= 1.1)}"
        f" | {before[10.0].ratio:.3f} | {v1_held[10.0].ratio:.3f} |",
        f"| P / R at ±5 | {s5.precision:.3f} / {s5.recall:.3f} | | |"
        f" {before[5.0].precision:.3f} / {before[5.0].recall:.3f} |"
        f" {v1_held[5.0].precision:.3f} / {v1_held[5.0].recall:.3f} |",
        f"| E_10 | {s10.e_n:.2f} frames | | | {before[10.0].e_n:.2f} frames |"
        f" {v1_held[10.0].e_n:.2f} frames |",
        "",
        "With the radius fixed for every fold instead of chosen inside it, held-out F1 ±10 /"
        " ±5: "
        + "; ".join(f"radius {r} {S[10.0].f1:.3f} / {S[5.0].f1:.3f}" for r, S in fixed.items())
        + ". These single-rule figures were looked at before the radius was put inside the"
        " folds, so the choice of the three candidates is not blind; the figure in the table"
        " is the one where no held-out run takes part in choosing the radius.",
        "",
        "The first version's rule is the same protocol with noise_k = 0 and body_frame ="
        " world fixed, the plain maximum and no jitter in the inner step (its defaults had"
        " been chosen that way, with the frame picked outside the folds).",
        "",
        "What changed against version 2.0 is the protocol only: the method's output for a"
        " given setting is the same (version 2.0), and so are the shipped defaults. Changes"
        " to the method that were offered to the folds as a choice beside version 2.0's"
        " rule, on the grid with body_frame = auto, and not kept because the folds did not"
        " pick them (held-out figures unchanged at 0.933 / 0.876, radius 1; measured once on"
        " 2026-12-22, not regenerated here): a rest edge at the mean of the crossings at"
        " half, once and twice edge_share (1 fold of 9 took it); a valley's boundary at the"
        " middle of its low region instead of its minimum (0 of 9); a rest floor at the"
        " valley's minimum or at the median of its frames within 3 jitter deviations of the"
        " minimum, so the edges would not move with rest_level (0 of 9; on all 9 runs at the"
        " defaults they cost F1 ±5 0.09); a rest length with the two smoothing sigmas the"
        " Gaussian takes off added back, so min_rest_s would not move with smooth_s (1 of 9,"
        " the same boundaries). Rest edges at the knee of the acceleration instead of a"
        " speed threshold were worse on all 9 runs (F1 ±5 below 0.76) and not offered.",
        "",
        "Where the errors are (all 9 runs, the defaults, measured on version 2.0): 6 manual boundaries missed, 4 of"
        " them within 1.5 to 3 frames at 30 fps of another manual boundary (run 3: 39 / 40.5,"
        " 56 / 58, 145 / 147.5; run 5: 394 / 400, a 0.2 s stop inside one reach), 3 false"
        " boundaries (two of them the onset of a 0.43 - 0.47 s rest the annotator gave one"
        " boundary only, beside rests of 0.4 - 0.5 s that got two), and 7 matches 5 to 10"
        " frames off, all rest edges, 5 of them with the manual boundary deep inside the rest"
        " (speed within 1.3 % of the movement's height). Under version 2.0's protocol the"
        " three fold picks that differ from the defaults each cost one boundary on their"
        " held-out run (run 5: rest_level 0.15 makes a 0.37 s rest two edges; run 8: smooth_s"
        " 0.0667 shortens a 0.4 s rest below min_rest_s; run 9: move_prom 0.05 splits a"
        " two-humped movement). Rest length against min_rest_s is a ridge in the data itself:"
        " rests of 0.4 - 0.47 s got one manual boundary or two.",
        "",
        "In short: the method is version 2.0 unchanged; choosing the pick rule inside the"
        f" folds moves held-out F1 ±10 / ±5 from {before[10.0].f1:.3f} / {before[5.0].f1:.3f}"
        f" to {s10.f1:.3f} / {s5.f1:.3f}"
        f" (F1 ±10 bar {mark(s10.f1 >= 0.94)}, F1 ±5 bar {mark(s5.f1 >= 0.88)}), within one"
        " subject, one task. The gain is in which point the folds pick, not in the method, so"
        " it says nothing new about other subjects; the sensitivity table below is the same"
        " ridge as before.",
        "",
        "Fold picks:",
        "",
        *[
            f"- {r.name}: radius {rad}; {fmt_choice(c)}"
            for r, c, rad in zip(runs, choices, radii, strict=True)
        ],
        "",
        "### Sensitivity of the defaults",
        "",
        "Pooled over the 9 runs with fixed settings (no picking, so no held-out run): the"
        " defaults, then each parameter one grid step either side, the others at their"
        " defaults. Bars: F1 ±5 >= 0.88, F1 ±10 >= 0.94. The clean runs cannot tell noise_k"
        " values apart (it only acts where the speed jitters); edge_share, min_rest_s and"
        " move_prom still cost F1 one step away, so the defaults sit on a ridge, not a plateau.",
        "",
        *sens,
        "",
        "### Perturbed takes (held-out)",
        "",
        "Each held-out run is changed before it is segmented with its fold's pick (the"
        " picks themselves come from the unchanged runs). Jitter: normal noise added to"
        " every point's position at the file's 60 fps. Played faster or slower: the take"
        " resampled in time (the manual boundaries move with it). Reach: every point moved"
        " to the waist + factor × (point - waist), as a smaller or larger performer.",
        "",
        "| perturbation | this version F1 ±10 / ±5, N_d / N_c | first version's rule |",
        "|---|---|---|",
        f"| none | {s10.f1:.3f} / {s5.f1:.3f}, {s10.ratio:.2f} | {v1_held[10.0].f1:.3f} /"
        f" {v1_held[5.0].f1:.3f}, {v1_held[10.0].ratio:.2f} |",
        *[
            f"| {label} | {a[10.0].f1:.3f} / {a[5.0].f1:.3f}, {a[10.0].ratio:.2f} |"
            f" {b[10.0].f1:.3f} / {b[5.0].f1:.3f}, {b[10.0].ratio:.2f} |"
            for label, a, b in pert_rows
        ],
        "",
        "### CMU takes: primitives per part",
        "",
        "Whole takes, defaults. The CMU truth marks changes of activity (6 and 5"
        " boundaries), not primitives, so every primitive method over-detects there by"
        " design: read the counts against each other and C_10 (recall of the activity"
        " changes), not precision. 86_01 travels (walk, jump, punch...); 13_29 is"
        " exercises in place.",
        "",
        *cmu_lines,
        "",
        "### Which method when",
        "",
        "- **Reaching, pick and place, gestures with pauses** (the DFKI task): speedvalley2026."
        f" Held-out F1 ±10 / ±5 {s10.f1:.3f} / {s5.f1:.3f}, precision at ±10"
        f" {s10.precision:.2f}, N_d / N_c {s10.ratio:.2f}; yukawa2004 with its defaults on"
        f" the same runs: {yukawa[10.0].f1:.3f} / {yukawa[5.0].f1:.3f}, precision"
        f" {yukawa[10.0].precision:.2f}, N_d / N_c {yukawa[10.0].ratio:.2f} (it finds the"
        " manual boundaries too, but with more boundaries between them). Within one subject,"
        " one task.",
        "- **A turn without a move** (the wrist or head rotates while the point stays) and"
        " **movements that flow into each other without slowing down**: yukawa2004."
        " speedvalley2026 ignores rotation (no case 4) and needs a drop in speed between"
        " two movements; the paper's method has its rotation extrema and speed steps. This"
        " follows from how the methods work; no shared take has truth to measure it.",
        "- **The paper's reference behaviour** (comparing with the 2004 figures): yukawa2004.",
        "- **Dance that travels, exercises** (the CMU takes): no primitive-level truth is"
        " available, so neither method can be called better. Both catch every activity"
        " change (C_10 above); speedvalley2026 gives fewer primitives on most parts, but"
        " activity-level truth cannot tell whether yukawa2004's extra ones are false. On"
        " 86_01 no comb appears: the densest 13 s of the right arm is in the table.",
        "",
    ]
    with open(path, "a", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
