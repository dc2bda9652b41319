/** The library's pose strip: front-view poses → line segments in one SVG box (no DOM). */

/**
 * Lay `poses` (from GET /api/captures/{id}/poses/) side by side in a `width` × `height`
 * box: one scale for all (the tallest pose fills the height less a margin), each pose
 * centred in its slot, y up turned into SVG's y down. Returns per pose its segments
 * `[x1, y1, x2, y2]` (a point to its parent, both present) and its points `[x, y]`.
 */
export function poseStrip(body, width, height, margin = 4) {
  const poses = (body && body.poses) || [];
  const parents = (body && body.parents) || [];
  if (!poses.length) return [];
  let span = 0;
  for (const p of poses) {
    const ys = p.points.filter(Boolean).map((q) => q[1]);
    const xs = p.points.filter(Boolean).map((q) => q[0]);
    if (ys.length) span = Math.max(span, Math.max(...ys) - Math.min(...ys), Math.max(...xs) - Math.min(...xs));
  }
  const slot = width / poses.length;
  const scale = span > 0 ? Math.min((height - 2 * margin) / span, (slot - 2 * margin) / span) : 1;
  return poses.map((p, i) => {
    const present = p.points.filter(Boolean);
    if (!present.length) return { frame: p.frame, segments: [], points: [] };
    const xs = present.map((q) => q[0]);
    const ys = present.map((q) => q[1]);
    const cx = (Math.min(...xs) + Math.max(...xs)) / 2;
    const bottom = Math.min(...ys);
    const at = (q) => [slot * (i + 0.5) + (q[0] - cx) * scale, height - margin - (q[1] - bottom) * scale];
    const points = p.points.map((q) => (q ? at(q) : null));
    const segments = [];
    points.forEach((q, k) => {
      const parent = parents[k];
      if (q && parent >= 0 && points[parent]) segments.push([...points[parent], ...q]);
    });
    return { frame: p.frame, segments, points: points.filter(Boolean) };
  });
}
