/**
 * Pure parts of the clip player (clip.js): which frame a looped clip or a sequence of
 * clips shows after some wall time, and the box a clip's camera frames. Frames are at
 * the capture's own rate; a range is [start, end) (end exclusive, as primitives are).
 */

/** The frame a clip of [start, end) shows `elapsed` seconds after it started, looped.
 * @param {number} elapsed seconds of wall time (≥ 0)
 * @param {number} fps the capture's frame rate
 * @param {number} speed playback rate (1 = real time)
 * @returns {number} a frame in [start, end); `start` for an empty range */
export function loopFrame(elapsed, fps, start, end, speed = 1) {
  const n = end - start;
  if (!(n > 0) || !(fps > 0)) return start;
  const k = Math.floor(Math.max(0, elapsed) * fps * speed);
  return start + (k % n);
}

/** Where a sequence of clips (each played once, the whole looped) is after `elapsed` s.
 * @param {{start: number, end: number, fps: number}[]} items
 * @returns {{index: number, frame: number, local: number} | null} the item, its frame
 *   and the seconds into that item; null for an empty sequence */
export function sequenceAt(elapsed, items, speed = 1) {
  const lengths = items.map((it) => (it.end > it.start && it.fps > 0 ? (it.end - it.start) / it.fps : 0));
  const total = lengths.reduce((a, b) => a + b, 0);
  if (!items.length || !(total > 0)) return null;
  let t = (Math.max(0, elapsed) * speed) % total;
  for (let i = 0; i < items.length; i += 1) {
    if (t < lengths[i] || i === items.length - 1) {
      const it = items[i];
      const frame = Math.min(it.end - 1, it.start + Math.floor(t * it.fps));
      return { index: i, frame: Math.max(it.start, frame), local: t };
    }
    t -= lengths[i];
  }
  return null;
}

/** The seconds a sequence lasts at speed 1. */
export function sequenceDuration(items) {
  return items.reduce((a, it) => a + (it.end > it.start && it.fps > 0 ? (it.end - it.start) / it.fps : 0), 0);
}

/** Bounding box of the finite samples of frames [start, end) of a decoded motion
 * (model/motion.js): {min, max, center, size}; the whole take's box shape. */
export function rangeBounds(motion, start, end) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const p = motion.positions;
  const a = Math.max(0, Math.min(start, motion.nFrames));
  const b = Math.max(a, Math.min(end, motion.nFrames));
  for (let k = a * motion.nPoints * 3; k < b * motion.nPoints * 3; k += 3) {
    for (let ax = 0; ax < 3; ax += 1) {
      const v = p[k + ax];
      if (Number.isFinite(v)) {
        if (v < min[ax]) min[ax] = v;
        if (v > max[ax]) max[ax] = v;
      }
    }
  }
  if (!Number.isFinite(min[0])) return { min: [0, 0, 0], max: [0, 0, 0], center: [0, 0, 0], size: 1 };
  const center = [0, 1, 2].map((ax) => (min[ax] + max[ax]) / 2);
  const size = Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2], 0.1);
  return { min, max, center, size };
}

/**
 * Where a clip's camera stands and looks, for a range's box (`rangeBounds`): across the
 * movement, from the side of the box's shorter horizontal extent (an arm reaching along
 * the camera's line of sight looked like a dot), far enough for the two extents it sees
 * (the longer horizontal one and the height) to fill about three quarters of a 35°
 * view, plus half the depth; a little from above and aside. `{position, target}`.
 */
export function clipCamera(box) {
  const ext = [0, 1, 2].map((ax) => box.max[ax] - box.min[ax]);
  const alongX = ext[2] > ext[0]; // deeper than wide: look along x
  const seen = Math.max(alongX ? ext[2] : ext[0], ext[1], 0.4);
  const depth = alongX ? ext[0] : ext[2];
  const dist = seen * 2.1 + depth / 2;
  const cy = (box.min[1] + box.max[1]) / 2;
  const [cx, , cz] = box.center;
  const position = alongX
    ? [cx + dist, cy + seen * 0.35, cz + seen * 0.35]
    : [cx + seen * 0.35, cy + seen * 0.35, cz + dist];
  return { position, target: [cx, cy, cz] };
}

/** Indices of the skeleton's points that belong to `part` in a capture's part map
 * (`part_map.parts[part].points` are names); empty when the map does not say. */
export function partPoints(skeleton, partMap, part) {
  const names = (partMap && partMap.parts && partMap.parts[part] && partMap.parts[part].points) || [];
  const wanted = new Set(names);
  const out = [];
  (skeleton && skeleton.names ? skeleton.names : []).forEach((n, i) => {
    if (wanted.has(n)) out.push(i);
  });
  return out;
}

/** The frames to fetch a primitive at: clamped into the take, end > start. */
export function clipRange(primitive, nFrames) {
  const start = Math.max(0, Math.min(primitive.start_frame, nFrames - 1));
  const end = Math.max(start + 1, Math.min(primitive.end_frame, nFrames));
  return { start, end };
}
