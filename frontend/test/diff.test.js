import { test } from "node:test";
import assert from "node:assert/strict";
import { diffBoundaries, diffRuns } from "../src/model/diff.js";

test("boundaries are same, shifted, added or removed", () => {
  const d = diffBoundaries([10, 50, 90], [10, 53, 120, 130], 5);
  assert.deepEqual(d.same, [10]);
  assert.deepEqual(d.shifted, [{ from: 50, to: 53, delta: 3 }]);
  assert.deepEqual(d.added, [120, 130]);
  assert.deepEqual(d.removed, [90]);
});

test("matching is one-to-one, nearest first", () => {
  const d = diffBoundaries([10, 12], [11], 5);
  assert.equal(d.shifted.length, 1);
  assert.equal(d.removed.length, 1);
  assert.deepEqual(diffBoundaries([10], [20], 5), { same: [], shifted: [], added: [20], removed: [10] });
});

test("runs are compared per part, with unavailable parts named", () => {
  const a = { result: { parts: { RAM: { available: true, boundaries: [5] }, LAM: { available: false } } } };
  const b = { result: { parts: { RAM: { available: true, boundaries: [5, 9] }, LAM: { available: true, boundaries: [3] } } } };
  const d = diffRuns(a, b, 2);
  assert.deepEqual(d.RAM.added, [9]);
  assert.deepEqual(d.LAM, { unavailable: "A" });
});
