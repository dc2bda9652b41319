/**
 * Playback as a pure function: where the cursor is after `dt` seconds of wall time.
 * Uses the capture's real rate; `range` ({start, end}, end exclusive) bounds playback.
 */

/**
 * @param {object} s {position (fractional frame), fps, speed, direction (+1/-1), nFrames,
 *                   range: {start, end} | null, loop: boolean}
 * @param {number} dt wall seconds since the last tick
 * @returns {{position: number, stopped: boolean}}
 */
export function advance(s, dt) {
  const start = s.range ? s.range.start : 0;
  const end = s.range ? s.range.end : s.nFrames; // exclusive
  const last = Math.max(start, end - 1);
  const span = Math.max(1, end - start);
  let p = s.position + (s.direction || 1) * dt * s.fps * s.speed;
  if (p > last) {
    if (!s.loop) return { position: last, stopped: true };
    p = start + ((p - start) % span);
  } else if (p < start) {
    if (!s.loop) return { position: start, stopped: true };
    p = last - ((start - p) % span);
  }
  return { position: p, stopped: false };
}

/** The range that playback keeps to: the selection if any, else the whole take. */
export function playRange(selection, nFrames) {
  if (selection && selection.end > selection.start) {
    return { start: Math.max(0, selection.start), end: Math.min(nFrames, selection.end) };
  }
  return { start: 0, end: nFrames };
}
