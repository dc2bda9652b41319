import { test } from "node:test";
import assert from "node:assert/strict";
import { clipCamera, clipRange, loopFrame, partPoints, rangeBounds, sequenceAt, sequenceDuration } from "../src/model/clip.js";

test("a looped clip stays inside its range and wraps at its end", () => {
  // 30 fps, frames [10, 40): 30 frames, one second
  assert.equal(loopFrame(0, 30, 10, 40), 10);
  assert.equal(loopFrame(0.5, 30, 10, 40), 25);
  assert.equal(loopFrame(0.999, 30, 10, 40), 39);
  assert.equal(loopFrame(1.0, 30, 10, 40), 10);
  assert.equal(loopFrame(2.5, 30, 10, 40), 25);
  assert.equal(loopFrame(0.5, 30, 10, 40, 2), 10); // twice as fast: one loop done
  for (let e = 0; e < 5; e += 0.037) {
    const f = loopFrame(e, 120, 100, 163);
    assert.ok(f >= 100 && f < 163, `${e} → ${f}`);
  }
  assert.equal(loopFrame(3, 30, 7, 7), 7); // an empty range shows its start
  assert.equal(loopFrame(-1, 30, 7, 20), 7);
});

test("a sequence plays each item once, in order, at its own rate, then loops", () => {
  const items = [
    { start: 0, end: 30, fps: 30 }, // 1 s
    { start: 100, end: 160, fps: 120 }, // 0.5 s
    { start: 5, end: 65, fps: 60 }, // 1 s
  ];
  assert.equal(sequenceDuration(items), 2.5);
  assert.deepEqual(sequenceAt(0, items), { index: 0, frame: 0, local: 0 });
  assert.equal(sequenceAt(0.5, items).frame, 15);
  const b = sequenceAt(1.25, items);
  assert.equal(b.index, 1);
  assert.equal(b.frame, 130);
  const c = sequenceAt(2.0, items);
  assert.equal(c.index, 2);
  assert.equal(c.frame, 35);
  assert.equal(sequenceAt(2.5, items).index, 0); // looped
  assert.equal(sequenceAt(3.75, items).index, 1);
  // every item is visited, frames inside the item's range
  const seen = new Set();
  for (let e = 0; e < 2.5; e += 0.01) {
    const at = sequenceAt(e, items);
    seen.add(at.index);
    const it = items[at.index];
    assert.ok(at.frame >= it.start && at.frame < it.end);
  }
  assert.deepEqual([...seen], [0, 1, 2]);
  assert.equal(sequenceAt(1, []), null);
  assert.equal(sequenceAt(1, [{ start: 3, end: 3, fps: 30 }]), null);
});

test("a clip frames the box of its own frames, not the whole take", () => {
  // 3 frames × 2 points; the last frame is far away
  const positions = new Float32Array([0, 0, 0, 1, 2, 0, 0, 0, 0, 1, 1, NaN, 9, 9, 9, 10, 10, 10]);
  const motion = { nFrames: 3, nPoints: 2, fps: 30, positions };
  const box = rangeBounds(motion, 0, 2);
  assert.deepEqual(box.min, [0, 0, 0]);
  assert.deepEqual(box.max, [1, 2, 0]);
  assert.equal(box.size, 2);
  assert.deepEqual(rangeBounds(motion, 2, 3).min, [9, 9, 9]);
  assert.equal(rangeBounds(motion, 5, 9).size, 1); // nothing there: a unit box
});

test("a primitive's part points come from the capture's part map; ranges are clamped", () => {
  const skeleton = { names: ["hips", "r_shoulder", "r_elbow", "r_hand", "head"] };
  const partMap = { parts: { RAM: { points: ["r_elbow", "r_hand", "r_shoulder"] } } };
  assert.deepEqual(partPoints(skeleton, partMap, "RAM"), [1, 2, 3]);
  assert.deepEqual(partPoints(skeleton, partMap, "LG"), []);
  assert.deepEqual(partPoints(skeleton, null, "RAM"), []);
  assert.deepEqual(clipRange({ start_frame: 10, end_frame: 20 }, 100), { start: 10, end: 20 });
  assert.deepEqual(clipRange({ start_frame: 95, end_frame: 120 }, 100), { start: 95, end: 100 });
  assert.deepEqual(clipRange({ start_frame: 5, end_frame: 5 }, 100), { start: 5, end: 6 });
});

test("the clip camera looks across the movement, from the side of the shorter extent", () => {
  // an arm reaching 0.6 m along z (toward the old camera, which saw it as a dot)
  const reach = { min: [0, 1, 0], max: [0.1, 1.2, 0.6], center: [0.05, 1.1, 0.3], size: 0.6 };
  const a = clipCamera(reach);
  assert.deepEqual(a.target, [0.05, 1.1, 0.3]);
  assert.ok(a.position[0] - 0.05 > 1.2, a.position); // from the side (x), 2.1 × 0.6 away
  assert.ok(Math.abs(a.position[2] - 0.3) < 0.25, a.position);
  // a dancer travelling 3 m along x: from the front (z), far enough for the 3 m
  const travel = { min: [-1.5, 0, -0.2], max: [1.5, 1.8, 0.2], center: [0, 0.9, 0], size: 3 };
  const b = clipCamera(travel);
  assert.ok(b.position[2] > 6 && Math.abs(b.position[0]) < 1.1, b.position);
  // a still point: at least 0.4 m of view
  const dot = { min: [0, 0, 0], max: [0, 0, 0], center: [0, 0, 0], size: 0.1 };
  assert.ok(clipCamera(dot).position[2] >= 0.84 - 1e-9);
});
