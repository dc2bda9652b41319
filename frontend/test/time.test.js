import { test } from "node:test";
import assert from "node:assert/strict";
import { clampFrame, frameToTime, framesAt30ToSeconds, nearestFrame, stepFrame, timeToFrame } from "../src/model/time.js";

test("time and frame convert at the capture's own rate", () => {
  assert.equal(frameToTime(120, 60), 2);
  assert.equal(timeToFrame(2, 60, 1200), 120);
  assert.equal(timeToFrame(2.017, 60, 1200), 121);
  assert.equal(nearestFrame(2.009, 60, 1200), 121);
});

test("frames are clamped to the take", () => {
  assert.equal(clampFrame(-5, 100), 0);
  assert.equal(clampFrame(500, 100), 99);
  assert.equal(timeToFrame(99, 30, 100), 99);
  assert.equal(stepFrame(0, -1, 10), 0);
  assert.equal(stepFrame(9, 1, 10), 9);
  assert.equal(stepFrame(4, 1, 10), 5);
});

test("thr_d in frames at 30 fps becomes seconds", () => {
  assert.equal(framesAt30ToSeconds(10), 10 / 30);
  assert.equal(framesAt30ToSeconds(15), 0.5);
});
