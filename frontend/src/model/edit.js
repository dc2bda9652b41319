/**
 * Manual correction as pure functions on {PART: [frames]}: every result is a new object
 * that keeps the output convention (sorted, unique, in 1 .. nFrames-1).
 */

function clampBoundary(frame, nFrames) {
  return Math.min(Math.max(1, Math.round(frame)), nFrames - 1);
}

function normalize(list) {
  return [...new Set(list)].sort((a, b) => a - b);
}

/** Editable copy of a run's boundaries for every available part. */
export function editableFrom(run) {
  const out = {};
  const parts = (run && run.result && run.result.parts) || {};
  for (const [part, pr] of Object.entries(parts)) {
    if (pr.available) out[part] = [...pr.boundaries];
  }
  return out;
}

export function addBoundary(bounds, part, frame, nFrames) {
  const f = clampBoundary(frame, nFrames);
  return { ...bounds, [part]: normalize([...(bounds[part] || []), f]) };
}

export function deleteBoundary(bounds, part, frame) {
  return { ...bounds, [part]: (bounds[part] || []).filter((b) => b !== frame) };
}

/** Move `from` to `to` (clamped); dropping it onto another boundary merges the two. */
export function moveBoundary(bounds, part, from, to, nFrames) {
  const rest = (bounds[part] || []).filter((b) => b !== from);
  return { ...bounds, [part]: normalize([...rest, clampBoundary(to, nFrames)]) };
}

/** The POST body of a manual run. */
export function manualRunBody(bounds, source = "hand") {
  const parts = {};
  for (const [part, list] of Object.entries(bounds)) parts[part] = { boundaries: [...list] };
  return { kind: "manual", source, parts };
}

export function sameBoundaries(a, b) {
  const ka = Object.keys(a).sort();
  const kb = Object.keys(b).sort();
  if (ka.join() !== kb.join()) return false;
  return ka.every((k) => a[k].length === b[k].length && a[k].every((v, i) => v === b[k][i]));
}

/** The two primitives that meet at boundary `frame` of `list`: [[start, frame], [frame, end]]. */
function primitivesAt(list, frame, nFrames) {
  const i = list.indexOf(frame);
  if (i < 0) return [];
  const before = i > 0 ? list[i - 1] : 0;
  const after = i + 1 < list.length ? list[i + 1] : nFrames;
  return [
    [before, frame],
    [frame, after],
  ];
}

/**
 * The primitive an edit would make shorter than the method's minimum, or null when the
 * edit may go ahead. `edit` is {kind: "add", frame} or {kind: "move", from, to} (frames
 * as the edit functions clamp them); `minFrames` the minimum in the capture's frames.
 *
 * An added boundary splits a primitive: both halves must last `minFrames`. A moved one
 * may not make the primitive on either side shorter than the minimum, unless that side was
 * already shorter and the move lengthens it (a run's own short primitive at the take's
 * end can still be widened one frame a press); a move onto another boundary merges the two and is let be.
 * @returns {null | {start: number, end: number, frames: number}}
 */
export function shortPrimitive(before, after, part, edit, nFrames, minFrames) {
  if (!(minFrames > 1)) return null;
  const prev = before[part] || [];
  const next = after[part] || [];
  const landing = edit.kind === "add" ? edit.frame : edit.to;
  if (edit.kind === "add" && prev.includes(landing)) return null; // nothing new
  if (edit.kind === "move" && landing !== edit.from && prev.includes(landing)) return null; // a merge
  const around = edit.kind === "move" ? primitivesAt(prev, edit.from, nFrames).map(([a, b]) => b - a) : [];
  const was = around.length ? around : [Infinity, Infinity];
  const now = primitivesAt(next, landing, nFrames);
  for (let side = 0; side < now.length; side += 1) {
    const [start, end] = now[side];
    const frames = end - start;
    if (frames < minFrames && frames < was[side]) return { start, end, frames };
  }
  return null;
}

/** The method's minimum primitive (seconds) in the capture's frames, rounded up. */
export function minimumFrames(minSeconds, fps) {
  if (!(minSeconds > 0) || !(fps > 0)) return 0;
  return Math.ceil(minSeconds * fps - 1e-6);
}

/** True when the correction differs from where it started (there is something to lose). */
export function isDirty(start, current) {
  return Boolean(start && current) && !sameBoundaries(start, current);
}
