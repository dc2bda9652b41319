import { test } from "node:test";
import assert from "node:assert/strict";

import { poseStrip } from "../src/model/poses.js";

const body = {
  parents: [-1, 0, 1],
  poses: [
    { frame: 0, points: [[0, 0], [0, 1], [0, 2]] },
    { frame: 10, points: [[1, 0], null, [1, 1]] },
  ],
};

test("poses sit side by side, feet on the bottom margin, y turned down", () => {
  const [a, b] = poseStrip(body, 100, 50, 5);
  // the tallest pose spans 2 m: it fills the height less the margins (40 px → 20 px/m)
  assert.deepEqual(a.points[0], [25, 45]);
  assert.deepEqual(a.points[2], [25, 5]);
  assert.equal(a.segments.length, 2);
  assert.deepEqual(b.points[0], [75, 45]); // centred in the second slot
});

test("a bone is drawn only where the point and its parent are both present", () => {
  const [, b] = poseStrip(body, 100, 50, 5);
  assert.equal(b.segments.length, 0); // point 2's parent (1) is missing
});

test("no poses, no strip", () => {
  assert.deepEqual(poseStrip({ parents: [], poses: [] }, 100, 50), []);
});
