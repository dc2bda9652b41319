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
