/**
 * The capture page's one time axis, as pure functions: the view [t0, t1] (seconds) that
 * the ruler, the lanes and the curves all show, its zoom and pan, the ruler's tick steps,
 * boundary navigation and snapping. No DOM here (frontend/test/timeaxis.test.js).
 */

/** The narrowest view: ten frames, and never under 0.05 s. */
export function minSpan(fps) {
  return Math.max(0.05, 10 / (fps || 30));
}

/** `view` moved and shrunk to lie in [0, duration], at least `min` wide. */
export function clampView(view, duration, min = 0.05) {
  const D = Math.max(duration, min);
  let span = Math.min(Math.max(view[1] - view[0], min), D);
  if (!Number.isFinite(span)) span = D;
  let t0 = Number.isFinite(view[0]) ? view[0] : 0;
  t0 = Math.min(Math.max(0, t0), D - span);
  return [t0, t0 + span];
}

/** Zoom by `factor` (> 1 zooms in) keeping time `at` under the same pixel. */
export function zoomAt(view, at, factor, duration, min = 0.05) {
  const span = (view[1] - view[0]) / factor;
  const share = (at - view[0]) / (view[1] - view[0] || 1);
  const t0 = at - share * span;
  return clampView([t0, t0 + span], duration, min);
}

/** Pan by `dt` seconds (positive: later), the span kept. */
export function panBy(view, dt, duration, min = 0.05) {
  return clampView([view[0] + dt, view[1] + dt], duration, min);
}

/** The view panned just enough to show time `t` (with a margin, share of the span). */
export function follow(view, t, duration, margin = 0.05) {
  const span = view[1] - view[0];
  if (t >= view[0] + margin * span && t <= view[1] - margin * span) return view;
  if (t < view[0] + margin * span) return clampView([t - margin * span, t - margin * span + span], duration);
  return clampView([t - (1 - margin) * span, t + margin * span], duration);
}

/** x in [0, width] of time t in the view. */
export function timeToX(t, view, width) {
  return ((t - view[0]) / (view[1] - view[0] || 1)) * width;
}

export function xToTime(x, view, width) {
  return view[0] + (x / (width || 1)) * (view[1] - view[0]);
}

const STEPS_S = [0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1200, 3600];

/**
 * The ruler's major step: the smallest "nice" step whose labels are at least `minPx`
 * apart. In seconds, or (frames = true) a whole number of frames at `fps`.
 * @returns {{step: number, minor: number}} seconds between major and minor ticks
 */
export function tickStep(span, width, minPx = 70, fps = 30, frames = false) {
  const want = (span / Math.max(width, 1)) * minPx; // seconds a label needs
  if (frames) {
    const nice = [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10000, 20000, 50000, 100000];
    const n = nice.find((k) => k / fps >= want) || nice.at(-1);
    const minorN = n % 5 === 0 ? n / 5 : n % 2 === 0 ? n / 2 : n;
    return { step: n / fps, minor: minorN / fps };
  }
  const step = STEPS_S.find((s) => s >= want) || STEPS_S.at(-1);
  const lead = Number(step.toPrecision(1)) / 10 ** Math.floor(Math.log10(step));
  return { step, minor: step / (lead === 2 ? 4 : 5) };
}

/** The major tick times in the view, multiples of `step`. */
export function ticksIn(view, step) {
  const out = [];
  const first = Math.ceil(view[0] / step - 1e-9);
  for (let k = first; k * step <= view[1] + 1e-9 && out.length < 1000; k += 1) out.push(k * step + 0);
  return out;
}

/** A ruler label: seconds with as many decimals as the step needs, or a frame number. */
export function tickLabel(t, step, fps, frames = false) {
  if (frames) return String(Math.round(t * fps));
  const decimals = step >= 1 ? 0 : step >= 0.1 ? 1 : 2;
  if (t >= 60 && step >= 1) {
    const m = Math.floor(t / 60);
    const s = t - m * 60;
    return `${m}:${String(Math.round(s)).padStart(2, "0")}`;
  }
  return t.toFixed(decimals);
}

/** The next boundary after `frame` (dir +1) or the previous one before it (dir -1); null at the end. */
export function neighbourBoundary(boundaries, frame, dir) {
  if (!boundaries || !boundaries.length) return null;
  if (dir > 0) {
    for (const b of boundaries) if (b > frame) return b;
    return null;
  }
  for (let i = boundaries.length - 1; i >= 0; i -= 1) if (boundaries[i] < frame) return boundaries[i];
  return null;
}

/**
 * Snapping while a tick is dragged: the candidate frame nearest to `frame` within
 * `tolFrames`, else `frame`. `exclude` (the dragged boundary's own frame) is skipped.
 * @returns {{frame: number, snapped: number | null}}
 */
export function snapFrame(frame, candidates, tolFrames, exclude = null) {
  let best = null;
  let bestD = Infinity;
  for (const c of candidates) {
    if (c === exclude || !Number.isFinite(c)) continue;
    const d = Math.abs(c - frame);
    if (d <= tolFrames && d < bestD) {
      best = c;
      bestD = d;
    }
  }
  return best === null ? { frame, snapped: null } : { frame: best, snapped: best };
}

/** The primitive [start, end) of `boundaries` (over n frames) that holds `frame`. */
export function primitiveAt(boundaries, frame, nFrames) {
  let start = 0;
  let end = nFrames;
  for (const b of boundaries || []) {
    if (b <= frame) start = b;
    else {
      end = b;
      break;
    }
  }
  return { start, end };
}

/** A loop range from a drag on the ruler between two times: frames [start, end), end > start. */
export function loopFromDrag(t0, t1, fps, nFrames) {
  const a = Math.max(0, Math.min(nFrames - 1, Math.round(Math.min(t0, t1) * fps)));
  const b = Math.max(a + 1, Math.min(nFrames, Math.round(Math.max(t0, t1) * fps)));
  return { start: a, end: b };
}

/**
 * The boundaries of a curve plot as a few line traces, one per case colour: x = [t, t,
 * null, …], y = [0, 1, null, …] on an axis of range [0, 1]. One SVG path per colour
 * instead of one shape per boundary (thousands on a long take): the page paints and
 * composites a handful of elements per plot while playing.
 * @param {(cases: number[]) => string} colorOf the colour of a boundary's cases
 * @returns {Array<{color: string, x: Array<number|null>, y: Array<number|null>, frames: number[]}>}
 */
export function boundaryLines(boundaries, cases, fps, colorOf) {
  const by = new Map();
  boundaries.forEach((b, i) => {
    const color = colorOf(cases ? cases[i] || [] : []);
    if (!by.has(color)) by.set(color, { color, x: [], y: [], frames: [] });
    const g = by.get(color);
    const t = b / fps;
    g.x.push(t, t, null);
    g.y.push(0, 1, null);
    g.frames.push(b);
  });
  return [...by.values()];
}
