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
