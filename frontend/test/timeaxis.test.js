import { test } from "node:test";
import assert from "node:assert/strict";
import {
  clampView,
  follow,
  loopFromDrag,
  minSpan,
  neighbourBoundary,
  panBy,
  primitiveAt,
  snapFrame,
  tickLabel,
  tickStep,
  ticksIn,
  timeToX,
  xToTime,
  zoomAt,
} from "../src/model/timeaxis.js";

const close = (a, b, eps = 1e-9) => assert.ok(Math.abs(a - b) < eps, `${a} ≠ ${b}`);

test("clampView keeps the view inside the take and at least the minimum span", () => {
  assert.deepEqual(clampView([-2, 3], 10), [0, 5]);
  assert.deepEqual(clampView([8, 13], 10), [5, 10]);
  assert.deepEqual(clampView([2, 2.01], 10, 0.5), [2, 2.5]);
  assert.deepEqual(clampView([0, 50], 10), [0, 10]);
  assert.equal(minSpan(120), 0.08333333333333333);
  assert.equal(minSpan(1000), 0.05);
});

test("zoomAt keeps the time under the pointer where it was", () => {
  const v = [0, 10];
  const z = zoomAt(v, 4, 2, 100);
  close(z[1] - z[0], 5);
  // time 4 was at 40 % of the width and still is
  close((4 - z[0]) / (z[1] - z[0]), 0.4);
  const out = zoomAt(z, 4, 0.5, 100);
  close(out[0], 0);
  close(out[1], 10);
  // zooming out past the take clamps to the whole take
  assert.deepEqual(zoomAt([0, 10], 5, 0.1, 10), [0, 10]);
});

test("panBy keeps the span and stops at the ends", () => {
  assert.deepEqual(panBy([2, 4], 1, 10), [3, 5]);
  assert.deepEqual(panBy([2, 4], -5, 10), [0, 2]);
  assert.deepEqual(panBy([2, 4], 50, 10), [8, 10]);
});

test("follow pans only when the time leaves the view", () => {
  assert.deepEqual(follow([0, 10], 5, 100), [0, 10]);
  const f = follow([0, 10], 12, 100);
  close(f[1] - f[0], 10);
  assert.ok(f[0] < 12 && f[1] > 12);
});

test("timeToX and xToTime are inverse and linear", () => {
  close(timeToX(2.5, [2, 4], 800), 200);
  close(xToTime(200, [2, 4], 800), 2.5);
  for (const t of [2, 2.3, 3.99]) close(xToTime(timeToX(t, [2, 4], 913), [2, 4], 913), t);
});

test("tickStep leaves room for the labels, in seconds and in frames", () => {
  const s = tickStep(600, 1000, 70);
  assert.ok((s.step / 600) * 1000 >= 70, JSON.stringify(s));
  assert.equal(s.step, 60);
  assert.ok(s.minor < s.step);
  assert.equal(tickStep(1, 1000, 70).step, 0.1);
  const f = tickStep(1, 1000, 70, 120, true);
  assert.equal(Math.round(f.step * 120), 10);
  assert.ok((f.step / 1) * 1000 >= 70);
  assert.equal(Math.round(f.minor * 120), 2);
});

test("ticksIn lists the multiples of the step inside the view", () => {
  assert.deepEqual(ticksIn([0.95, 3.2], 1), [1, 2, 3]);
  assert.deepEqual(ticksIn([0, 1], 0.5), [0, 0.5, 1]);
});

test("tickLabel: seconds by the step, minutes past 60 s, frames on demand", () => {
  assert.equal(tickLabel(1.5, 0.5, 30), "1.5");
  assert.equal(tickLabel(2, 1, 30), "2");
  assert.equal(tickLabel(0.25, 0.05, 30), "0.25");
  assert.equal(tickLabel(125, 5, 30), "2:05");
  assert.equal(tickLabel(1.5, 0.5, 120, true), "180");
});

test("neighbourBoundary finds the previous and next boundary", () => {
  const b = [10, 20, 30];
  assert.equal(neighbourBoundary(b, 15, 1), 20);
  assert.equal(neighbourBoundary(b, 20, 1), 30);
  assert.equal(neighbourBoundary(b, 20, -1), 10);
  assert.equal(neighbourBoundary(b, 5, -1), null);
  assert.equal(neighbourBoundary(b, 30, 1), null);
  assert.equal(neighbourBoundary([], 3, 1), null);
});

test("snapFrame snaps to the nearest candidate within the tolerance, never to itself", () => {
  assert.deepEqual(snapFrame(52, [40, 50, 55], 4), { frame: 50, snapped: 50 });
  assert.deepEqual(snapFrame(53, [50, 55], 4), { frame: 55, snapped: 55 });
  assert.deepEqual(snapFrame(53, [40, 70], 4), { frame: 53, snapped: null });
  assert.deepEqual(snapFrame(53, [53, 70], 4, 53), { frame: 53, snapped: null });
});

test("primitiveAt gives the [start, end) holding a frame", () => {
  assert.deepEqual(primitiveAt([10, 20], 0, 30), { start: 0, end: 10 });
  assert.deepEqual(primitiveAt([10, 20], 10, 30), { start: 10, end: 20 });
  assert.deepEqual(primitiveAt([10, 20], 25, 30), { start: 20, end: 30 });
  assert.deepEqual(primitiveAt([], 5, 30), { start: 0, end: 30 });
});

test("loopFromDrag orders the ends and keeps at least one frame", () => {
  assert.deepEqual(loopFromDrag(2, 1, 30, 300), { start: 30, end: 60 });
  assert.deepEqual(loopFromDrag(1, 1, 30, 300), { start: 30, end: 31 });
  assert.deepEqual(loopFromDrag(-1, 50, 30, 300), { start: 0, end: 300 });
});

import { PART_COLORS, endPointIndex, pointParts, rootIndex, shownBoundaries } from "../src/model/parts.js";

test("parts: colours for the five, membership and end points from the part map", () => {
  assert.deepEqual(Object.keys(PART_COLORS), ["HD", "BD", "RAM", "LAM", "LG"]);
  assert.equal(new Set(Object.values(PART_COLORS)).size, 5);
  const capture = {
    skeleton: { names: ["root", "thorax", "head", "rhand"], parents: [-1, 0, 1, 1] },
    part_map: { membership: { thorax: "BD", head: "HD", rhand: "RAM" }, roles: { root: "root", head: "head", right_hand: "rhand" } },
  };
  assert.deepEqual(pointParts(capture), [null, "BD", "HD", "RAM"]);
  assert.equal(endPointIndex(capture, "RAM"), 3);
  assert.equal(endPointIndex(capture, "LAM"), -1);
  assert.equal(rootIndex(capture), 0);
  const run = { result: { parts: { RAM: { available: true, boundaries: [5, 9] }, LG: { available: false } } } };
  assert.deepEqual(shownBoundaries(run, null, "RAM"), [5, 9]);
  assert.deepEqual(shownBoundaries(run, null, "LG"), []);
  assert.deepEqual(shownBoundaries(run, { boundaries: { RAM: [6] } }, "RAM"), [6]);
});

import { boundaryLines } from "../src/model/timeaxis.js";

test("boundaryLines groups boundaries by colour into gapped vertical segments", () => {
  const colorOf = (c) => (c.length ? `c${Math.min(...c)}` : "manual");
  const lines = boundaryLines([30, 60, 90], [[1], [2, 3], [1]], 30, colorOf);
  assert.equal(lines.length, 2);
  const c1 = lines.find((l) => l.color === "c1");
  assert.deepEqual(c1.x, [1, 1, null, 3, 3, null]);
  assert.deepEqual(c1.y, [0, 1, null, 0, 1, null]);
  assert.deepEqual(c1.frames, [30, 90]);
  assert.deepEqual(lines.find((l) => l.color === "c2").frames, [60]);
  assert.deepEqual(boundaryLines([], [], 30, colorOf), []);
});
