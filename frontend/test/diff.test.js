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

test("the comparison is in seconds at the capture's rate, with frames kept on demand", async () => {
  const { diffSummary, formatAt, toleranceFrames } = await import("../src/model/diff.js");
  assert.equal(toleranceFrames(120), 40);
  assert.equal(toleranceFrames(30), 10);
  assert.equal(toleranceFrames(1), 1);
  const d = diffBoundaries([120, 600], [132, 900], toleranceFrames(120));
  const s = diffSummary({ RAM: d, LAM: { unavailable: "A" } }, 120);
  assert.deepEqual(s.RAM.counts, { added: 1, removed: 1, shifted: 1, same: 0 });
  assert.deepEqual(s.RAM.added, [{ t: 7.5, frame: 900 }]);
  assert.deepEqual(s.RAM.removed, [{ t: 5, frame: 600 }]);
  assert.equal(s.RAM.shifted[0].deltaS, 0.1);
  assert.equal(s.RAM.meanShiftS, 0.1);
  assert.deepEqual(s.LAM, { unavailable: "A" });
  assert.equal(formatAt(7.5, 900), "7.50 s");
  assert.equal(formatAt(7.5, 900, true), "7.50 s (f 900)");
});
