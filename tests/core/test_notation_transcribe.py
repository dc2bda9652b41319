"""buyofu.notation.transcribe: each primitive as its nearest symbol of its part, or unknown
beyond the threshold; the distance is to the symbol's nearest member (or its exemplar)."""

from __future__ import annotations

import math

import pytest

from buyofu.notation.transcribe import SymbolShapes, to_notation_frames, transcribe
from buyofu.symbols import describe, distance
from buyofu.synthetic import demo_motion


@pytest.fixture(scope="module")
def shapes():
    motion, planted = demo_motion(seconds=30, fps=30.0, seed=5)
    edges = [0, *planted["RAM"], motion.n_frames]
    spans = [(a, b) for a, b in zip(edges, edges[1:], strict=False) if b - a >= 5]
    ram = describe(motion, "RAM", spans)
    legs = describe(motion, "LG", spans[:3])
    assert len(ram) >= 5
    return ram, legs


def test_a_member_is_placed_as_its_symbol_at_distance_zero(shapes):
    ram, _ = shapes
    a = SymbolShapes("A", "RAM", [ram[0], ram[1]])
    b = SymbolShapes("B", "RAM", [ram[2]])
    out = transcribe([ram[1], ram[2]], [a, b], threshold=0.0)
    assert [(o.symbol, o.distance) for o in out] == [("A", 0.0), ("B", 0.0)]


def test_the_nearest_symbol_wins_and_beyond_the_threshold_it_is_unknown(shapes):
    ram, _ = shapes
    a = SymbolShapes("A", "RAM", [ram[0]])
    b = SymbolShapes("B", "RAM", [ram[1]])
    probe = ram[3]
    da, db = distance(probe, ram[0]), distance(probe, ram[1])
    want = "A" if da < db else "B"
    near = min(da, db)
    (placed,) = transcribe([probe], [a, b], threshold=near)
    assert placed.symbol == want and placed.distance == pytest.approx(near)
    (unknown,) = transcribe([probe], [a, b], threshold=near * 0.99)
    assert unknown.symbol is None and unknown.nearest == want


def test_member_and_exemplar_rules_differ_when_the_exemplar_is_far(shapes):
    ram, _ = shapes
    probe = ram[4]
    sym = SymbolShapes("A", "RAM", [ram[0], probe], exemplar=0)
    (member,) = transcribe([probe], [sym], threshold=0.0, rule="member")
    (exemplar,) = transcribe([probe], [sym], threshold=math.inf, rule="exemplar")
    assert member.distance == 0.0 and exemplar.distance == pytest.approx(distance(probe, ram[0]))
    assert exemplar.distance > 0


def test_symbols_of_another_part_are_never_proposed(shapes):
    ram, legs = shapes
    (out,) = transcribe([legs[0]], [SymbolShapes("A", "RAM", [ram[0]])], threshold=math.inf)
    assert out.symbol is None and out.distance == math.inf


def test_bad_parameters_are_refused(shapes):
    ram, _ = shapes
    with pytest.raises(ValueError, match="threshold"):
        transcribe(ram[:1], [], threshold=-1)
    with pytest.raises(ValueError, match="unknown rule"):
        transcribe(ram[:1], [], rule="centroid")


def test_frames_are_converted_to_the_notation_rate():
    assert to_notation_frames(120, 240, 120.0, 30.0) == (30, 30)
    assert to_notation_frames(0, 1, 120.0, 30.0) == (0, 1)  # at least one frame
