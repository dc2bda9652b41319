import { test } from "node:test";
import assert from "node:assert/strict";
import { advance, playRange } from "../src/model/playback.js";

const base = { position: 0, fps: 60, speed: 1, direction: 1, nFrames: 600, range: null, loop: false };

test("one wall second at 1x moves fps frames", () => {
  assert.equal(advance(base, 1).position, 60);
  assert.equal(advance({ ...base, speed: 0.25 }, 1).position, 15);
  assert.equal(advance({ ...base, speed: 2 }, 1).position, 120);
});

test("playback stops at the end unless it loops", () => {
  const r = advance({ ...base, position: 590 }, 1);
  assert.deepEqual(r, { position: 599, stopped: true });
  const l = advance({ ...base, position: 590, loop: true }, 1);
  assert.equal(l.stopped, false);
  assert.ok(l.position >= 0 && l.position < 600);
  assert.equal(l.position, 50);
});

test("a selection bounds and loops playback", () => {
  const range = playRange({ start: 100, end: 160 }, 600);
  const r = advance({ ...base, position: 150, range, loop: true }, 0.5);
  assert.equal(r.position, 120);
  const s = advance({ ...base, position: 150, range }, 0.5);
  assert.deepEqual(s, { position: 159, stopped: true });
  assert.deepEqual(playRange(null, 600), { start: 0, end: 600 });
});

test("backwards playback stops at the start", () => {
  assert.deepEqual(advance({ ...base, position: 10, direction: -1 }, 1), { position: 0, stopped: true });
});
