"""How often a transcribed draft names the truth label, on the shared DFKI takes,
leave-one-run-out (``make bench-transcribe``; the table goes into docs/scores.md).

For each run left out, the *confirmed symbols* are the truth labels of the **other** runs'
right-arm segments (a label's ``_part`` suffix dropped: a part of a movement is that
movement; ``unlabeled_gap`` makes no symbol), each symbol's members the shapes of those
segments (``buyofu.symbols.describe``), its exemplar the medoid. The left-out run's
primitives are transcribed (``buyofu.notation.transcribe``) and compared with their own
truth label, in two settings:

- ``truth spans``: the primitives are the run's own truth segments (symbol recognition
  alone);
- ``speedvalley2026``: the primitives are the automatic run's (the method the README
  recommends for these takes), each labelled by the truth segment it overlaps most.

Reported per threshold: *correct* (the draft's symbol is the truth label), *wrong* (another
symbol), *unknown* (beyond the threshold), among labelled primitives; and the share of
``unlabeled_gap`` primitives the draft calls unknown.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))
sys.path.insert(0, str(ROOT))

from bench.accuracy import shared_recordings  # noqa: E402
from buyofu.evaluation import read_recording, run_recording  # noqa: E402
from buyofu.notation.transcribe import (  # noqa: E402
    DEFAULT_THRESHOLD,
    SymbolShapes,
    transcribe,
)
from buyofu.symbols import describe, distance_matrix  # noqa: E402

PART = "RAM"
GAP = "unlabeled_gap"
THRESHOLDS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, float("inf"))
BEGIN, END = "<!-- transcribe-bench:begin -->", "<!-- transcribe-bench:end -->"


def label_class(label: str) -> str:
    return re.sub(r"_part$", "", label)


def truth_segments(truth: Any) -> list[tuple[int, int, str]]:
    edges = [0, *truth.boundaries, truth.n_frames]
    return [(edges[i], edges[i + 1], label_class(truth.labels[i])) for i in range(len(edges) - 1)]


def overlap_label(span: tuple[int, int], segs: list[tuple[int, int, str]]) -> str:
    s, e = span
    best, lab = -1, GAP
    for a, b, label in segs:
        o = min(e, b) - max(s, a)
        if o > best:
            best, lab = o, label
    return lab


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data")
    ap.add_argument("--markdown", type=Path, help="replace the bench block of this file")
    ap.add_argument("--rule", default="member", choices=["member", "exemplar"])
    args = ap.parse_args(argv)
    recs = [r for r in shared_recordings(args.data) if r.dataset == "dfki"]
    if not recs:
        print(f"no DFKI takes under {args.data}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    runs: dict[str, dict[str, Any]] = {}
    for rec in recs:
        m = read_recording(rec)
        segs = truth_segments(rec.truth)
        spans = [(s, e) for s, e, _ in segs]
        auto, _ = run_recording(rec, m, "speedvalley2026")
        edges = [0, *auto, m.n_frames]
        auto_spans = [(edges[i], edges[i + 1]) for i in range(len(edges) - 1)]
        runs[rec.name] = {
            "truth": (describe(m, PART, spans), [lab for *_, lab in segs]),
            "speedvalley2026": (
                describe(m, PART, auto_spans),
                [overlap_label(sp, segs) for sp in auto_spans],
            ),
        }
    rows: list[str] = []
    for setting in ("truth", "speedvalley2026"):
        counts = {t: np.zeros(4, dtype=int) for t in THRESHOLDS}  # correct wrong unknown n
        gaps = {t: np.zeros(2, dtype=int) for t in THRESHOLDS}  # unknown, n
        for held in runs:
            symbols: list[SymbolShapes] = []
            by_class: dict[str, list[Any]] = {}
            for name, r in runs.items():
                if name == held:
                    continue
                shapes, labels = r["truth"]
                for sh, lab in zip(shapes, labels, strict=True):
                    if lab != GAP:
                        by_class.setdefault(lab, []).append(sh)
            for lab, members in sorted(by_class.items()):
                d = distance_matrix(members)
                symbols.append(SymbolShapes(lab, PART, members, int(np.argmin(d.sum(axis=1)))))
            shapes, labels = runs[held][setting]
            for t in THRESHOLDS:
                placed = transcribe(shapes, symbols, threshold=t, rule=args.rule)
                for p, lab in zip(placed, labels, strict=True):
                    if lab == GAP:
                        gaps[t] += [p.symbol is None, 1]
                        continue
                    c = counts[t]
                    c[3] += 1
                    if p.symbol is None:
                        c[2] += 1
                    elif p.symbol == lab:
                        c[0] += 1
                    else:
                        c[1] += 1
        for t in THRESHOLDS:
            c, g = counts[t], gaps[t]
            n = max(1, c[3])
            rows.append(
                f"| {setting} | {'∞' if t == float('inf') else f'{t:g}'}"
                f"{' (default)' if t == DEFAULT_THRESHOLD else ''} | {c[3]} | {c[0] / n:.0%}"
                f" | {c[1] / n:.0%} | {c[2] / n:.0%} | {g[0]}/{g[1]} |"
            )
    took = time.perf_counter() - t0
    table = "\n".join(
        [
            BEGIN,
            f"Leave-one-run-out over the {len(runs)} DFKI takes (part {PART}, rule"
            f" `{args.rule}`); `make bench-transcribe`, {took:.0f} s.",
            "",
            "| primitives | threshold | labelled | correct | wrong | unknown | gaps called unknown |",
            "|---|---|---|---|---|---|---|",
            *rows,
            END,
        ]
    )
    print(table)
    if args.markdown:
        text = args.markdown.read_text(encoding="utf-8")
        if BEGIN in text and END in text:
            head, rest = text.split(BEGIN, 1)
            text = head + table + rest.split(END, 1)[1]
        else:
            text += "\n" + table + "\n"
        args.markdown.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
