/**
 * The difference between two runs' boundaries, per part. A boundary of B within
 * `tolerance` frames of an unmatched boundary of A is "shifted" (or "same" at distance
 * 0); the rest of B is "added", the rest of A "removed". Matching is greedy by distance,
 * one-to-one, like the service's scoring.
 */

export function diffBoundaries(a, b, tolerance) {
  const pairs = [];
  for (const x of a) {
    for (const y of b) {
      const d = Math.abs(x - y);
      if (d <= tolerance) pairs.push([d, x, y]);
    }
  }
  pairs.sort((p, q) => p[0] - q[0] || p[1] - q[1] || p[2] - q[2]);
  const usedA = new Set();
  const usedB = new Set();
  const same = [];
  const shifted = [];
  for (const [d, x, y] of pairs) {
    if (usedA.has(x) || usedB.has(y)) continue;
    usedA.add(x);
    usedB.add(y);
    if (d === 0) same.push(x);
    else shifted.push({ from: x, to: y, delta: y - x });
  }
  shifted.sort((p, q) => p.from - q.from);
  return {
    same: same.sort((p, q) => p - q),
    shifted,
    added: b.filter((y) => !usedB.has(y)),
    removed: a.filter((x) => !usedA.has(x)),
  };
}

/** Per part of either run: {PART: diff} or {PART: {unavailable: "A" | "B" | "both"}}. */
export function diffRuns(runA, runB, toleranceFrames) {
  const pa = (runA && runA.result && runA.result.parts) || {};
  const pb = (runB && runB.result && runB.result.parts) || {};
  const parts = [...new Set([...Object.keys(pa), ...Object.keys(pb)])];
  const out = {};
  for (const part of parts) {
    const a = pa[part];
    const b = pb[part];
    const okA = a && a.available;
    const okB = b && b.available;
    if (!okA || !okB) {
      out[part] = { unavailable: !okA && !okB ? "both" : !okA ? "A" : "B" };
      continue;
    }
    out[part] = diffBoundaries(a.boundaries, b.boundaries, toleranceFrames);
  }
  return out;
}

/** The comparison's matching tolerance in the capture's frames: `seconds` (1/3 s, the
 * scoring default) at `fps`, at least one frame. */
export function toleranceFrames(fps, seconds = 1 / 3) {
  return Math.max(1, Math.round(seconds * fps));
}

/**
 * A diffRuns result in seconds, per part: counts of each kind, the lists with times in
 * seconds (frames kept beside them for "frames on demand"), the mean |shift| in seconds.
 * {PART: {unavailable}} parts are passed through.
 */
export function diffSummary(diff, fps) {
  const out = {};
  const s = (f) => f / fps;
  for (const [part, d] of Object.entries(diff)) {
    if (d.unavailable) {
      out[part] = { unavailable: d.unavailable };
      continue;
    }
    const shifted = d.shifted.map((x) => ({ fromS: s(x.from), toS: s(x.to), deltaS: s(x.delta), from: x.from, to: x.to }));
    out[part] = {
      counts: { added: d.added.length, removed: d.removed.length, shifted: d.shifted.length, same: d.same.length },
      added: d.added.map((f) => ({ t: s(f), frame: f })),
      removed: d.removed.map((f) => ({ t: s(f), frame: f })),
      shifted,
      meanShiftS: shifted.length ? shifted.reduce((acc, x) => acc + Math.abs(x.deltaS), 0) / shifted.length : null,
    };
  }
  return out;
}

/** "12.37 s", or "12.37 s (f 371)" with frames on demand. */
export function formatAt(t, frame, withFrames = false) {
  const text = `${t.toFixed(2)} s`;
  return withFrames ? `${text} (f ${frame})` : text;
}
