/**
 * The five Buyo-fu parts as the capture page draws them: one colour each (the lanes'
 * labels, the figure's limbs) and the end point whose trail the figure can show.
 */

/** Right red, left green (the usual motion-capture sides); the others away from both. */
export const PART_COLORS = {
  HD: "#a86f00",
  BD: "#2f5f8a",
  RAM: "#c0392b",
  LAM: "#1e8449",
  LG: "#7d3c98",
};

/** A point of no part (the waist, the root): grey. */
export const NO_PART_COLOR = "#6b6b6b";

/** The role whose path is a part's trail (its end point). */
export const END_ROLES = { HD: "head", BD: "chest", RAM: "right_hand", LAM: "left_hand", LG: "right_foot" };

/**
 * The part of every point of the capture (null: none), from its part map's membership
 * (point name → part) over the skeleton's names.
 */
export function pointParts(capture) {
  const names = (capture.skeleton && capture.skeleton.names) || [];
  const membership = (capture.part_map && capture.part_map.membership) || {};
  return names.map((n) => membership[n] || null);
}

/** The index of part's end point (END_ROLES through the part map's roles), or -1. */
export function endPointIndex(capture, part) {
  const names = (capture.skeleton && capture.skeleton.names) || [];
  const roles = (capture.part_map && capture.part_map.roles) || {};
  const name = roles[END_ROLES[part]];
  return name ? names.indexOf(name) : -1;
}

/** The index of the root (waist) point, for the camera's follow mode; -1 when unknown. */
export function rootIndex(capture) {
  const names = (capture.skeleton && capture.skeleton.names) || [];
  const roles = (capture.part_map && capture.part_map.roles) || {};
  const parents = (capture.skeleton && capture.skeleton.parents) || [];
  const byRole = roles.root ? names.indexOf(roles.root) : -1;
  return byRole >= 0 ? byRole : parents.indexOf(-1);
}

/** The boundaries shown for a part: the correction being edited, else the run's. */
export function shownBoundaries(run, edit, part) {
  if (edit && edit.boundaries && edit.boundaries[part]) return edit.boundaries[part];
  const pr = run && run.result && run.result.parts ? run.result.parts[part] : null;
  return pr && pr.available ? pr.boundaries || [] : [];
}
