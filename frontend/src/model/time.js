/** Time ↔ frame at a capture's own rate. Frames are 0-based; times are seconds. */

/** The analysis rate of the paper's procedures: parameters in frames are frames at 30 fps. */
export const ANALYSIS_FPS = 30;

export function frameToTime(frame, fps) {
  return frame / fps;
}

/** The frame shown at time t: the last frame that started at or before t, clamped. */
export function timeToFrame(t, fps, nFrames) {
  const f = Math.floor(t * fps + 1e-9);
  return clampFrame(f, nFrames);
}

/** The nearest frame to t (for placing a boundary where the pointer is). */
export function nearestFrame(t, fps, nFrames) {
  return clampFrame(Math.round(t * fps), nFrames);
}

export function clampFrame(frame, nFrames) {
  if (!(nFrames > 0)) return 0;
  return Math.min(Math.max(0, Math.trunc(frame)), nFrames - 1);
}

/** thr_d given in frames at 30 fps → the API's seconds (yukawa2004's params.thr_d_s). */
export function framesAt30ToSeconds(frames) {
  return frames / ANALYSIS_FPS;
}

/** Seconds with a fixed number of decimals, for labels. */
export function formatSeconds(t, decimals = 2) {
  return Number.isFinite(t) ? t.toFixed(decimals) : "–";
}

/** Frame-step arithmetic: one step forward or back, clamped to [0, n-1]. */
export function stepFrame(frame, delta, nFrames) {
  return clampFrame(frame + delta, nFrames);
}
