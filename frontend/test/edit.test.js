import { test } from "node:test";
import assert from "node:assert/strict";
import { addBoundary, deleteBoundary, editableFrom, manualRunBody, moveBoundary, sameBoundaries } from "../src/model/edit.js";
import { UndoStack } from "../src/model/undo.js";

const run = { result: { parts: { RAM: { available: true, boundaries: [10, 20] }, LAM: { available: false } } } };

test("editing starts from a run's available parts", () => {
  assert.deepEqual(editableFrom(run), { RAM: [10, 20] });
});

test("add, move and delete keep boundaries sorted, unique and inside the take", () => {
  let b = editableFrom(run);
  b = addBoundary(b, "RAM", 15, 100);
  assert.deepEqual(b.RAM, [10, 15, 20]);
  b = addBoundary(b, "RAM", 15, 100);
  assert.deepEqual(b.RAM, [10, 15, 20]);
  b = addBoundary(b, "RAM", 0, 100);
  assert.deepEqual(b.RAM, [1, 10, 15, 20]);
  b = moveBoundary(b, "RAM", 15, 150, 100);
  assert.deepEqual(b.RAM, [1, 10, 20, 99]);
  b = moveBoundary(b, "RAM", 99, 20, 100);
  assert.deepEqual(b.RAM, [1, 10, 20]);
  b = deleteBoundary(b, "RAM", 1);
  assert.deepEqual(b.RAM, [10, 20]);
  b = addBoundary(b, "HD", 50, 100);
  assert.deepEqual(b.HD, [50]);
});

test("edits return new objects (the undo stack keeps the old ones)", () => {
  const a = editableFrom(run);
  const b = addBoundary(a, "RAM", 30, 100);
  assert.deepEqual(a.RAM, [10, 20]);
  assert.notEqual(a, b);
});

test("undo and redo walk the snapshots; a new edit drops the redo branch", () => {
  const s = new UndoStack({ RAM: [1] });
  s.push({ RAM: [1, 2] });
  s.push({ RAM: [1, 2, 3] });
  assert.deepEqual(s.undo(), { RAM: [1, 2] });
  assert.deepEqual(s.undo(), { RAM: [1] });
  assert.equal(s.canUndo(), false);
  assert.deepEqual(s.undo(), { RAM: [1] });
  assert.deepEqual(s.redo(), { RAM: [1, 2] });
  s.push({ RAM: [5] });
  assert.equal(s.canRedo(), false);
  assert.deepEqual(s.undo(), { RAM: [1, 2] });
});

test("a manual run body is what the API takes", () => {
  assert.deepEqual(manualRunBody({ RAM: [10, 20] }), { kind: "manual", source: "hand", parts: { RAM: { boundaries: [10, 20] } } });
  assert.ok(sameBoundaries({ RAM: [1, 2] }, { RAM: [1, 2] }));
  assert.ok(!sameBoundaries({ RAM: [1, 2] }, { RAM: [1, 3] }));
});

test("an added boundary may not make a primitive shorter than the method's minimum", async () => {
  const { minimumFrames, shortPrimitive } = await import("../src/model/edit.js");
  const min = minimumFrames(1 / 3, 30);
  assert.equal(min, 10);
  assert.equal(minimumFrames(1 / 3, 120), 40);
  assert.equal(minimumFrames(null, 30), 0);
  const before = { RAM: [50, 100] };
  // "Add at cursor" at frame 0: clamped to 1, a one-frame primitive [0, 1]
  assert.deepEqual(shortPrimitive(before, addBoundary(before, "RAM", 0, 200), "RAM", { kind: "add", frame: 1 }, 200, min), { start: 0, end: 1, frames: 1 });
  assert.deepEqual(shortPrimitive(before, addBoundary(before, "RAM", 55, 200), "RAM", { kind: "add", frame: 55 }, 200, min), { start: 50, end: 55, frames: 5 });
  assert.equal(shortPrimitive(before, addBoundary(before, "RAM", 75, 200), "RAM", { kind: "add", frame: 75 }, 200, min), null);
  assert.equal(shortPrimitive(before, addBoundary(before, "RAM", 191, 200), "RAM", { kind: "add", frame: 191 }, 200, min)?.frames, 9);
  assert.equal(shortPrimitive(before, addBoundary(before, "RAM", 190, 200), "RAM", { kind: "add", frame: 190 }, 200, min), null);
  assert.equal(shortPrimitive(before, addBoundary(before, "RAM", 55, 200), "RAM", { kind: "add", frame: 55 }, 200, 1), null);
});

test("a move may not shorten a neighbour below the minimum, but may widen one already short", async () => {
  const { shortPrimitive } = await import("../src/model/edit.js");
  const before = { RAM: [3, 50, 100] };
  const mv = (from, to) => shortPrimitive(before, moveBoundary(before, "RAM", from, to, 200), "RAM", { kind: "move", from, to }, 200, 10);
  assert.equal(mv(50, 51), null);
  assert.deepEqual(mv(50, 95), { start: 95, end: 100, frames: 5 });
  assert.deepEqual(mv(50, 12), { start: 3, end: 12, frames: 9 });
  assert.equal(mv(3, 4), null); // the run's own 3-frame primitive at the start gets longer
  assert.deepEqual(mv(3, 2), { start: 0, end: 2, frames: 2 });
  assert.equal(mv(50, 100), null); // dropped onto another boundary: a merge
});

test("a correction is dirty once it differs from where it started", async () => {
  const { isDirty } = await import("../src/model/edit.js");
  assert.equal(isDirty({ RAM: [10] }, { RAM: [10] }), false);
  assert.equal(isDirty({ RAM: [10] }, { RAM: [11] }), true);
  assert.equal(isDirty(null, { RAM: [11] }), false);
});
