/**
 * The viewer's motion: little-endian float32, frame-major, n_frames × n_points × 3,
 * metres, Y up, NaN for a missing sample (GET /api/captures/{id}/motion/).
 */

export function decodeMotion(buffer, nFrames, nPoints, fps) {
  const expected = nFrames * nPoints * 3 * 4;
  if (buffer.byteLength !== expected) {
    throw new Error(`motion: ${buffer.byteLength} bytes, expected ${expected} (${nFrames} × ${nPoints} × 3 float32)`);
  }
  const view = new DataView(buffer);
  const positions = new Float32Array(nFrames * nPoints * 3);
  for (let i = 0; i < positions.length; i += 1) positions[i] = view.getFloat32(i * 4, true);
  return { nFrames, nPoints, fps, positions };
}

/** Bone index pairs [child, parent], skipping roots (parent -1). */
export function bonePairs(parents) {
  const out = [];
  parents.forEach((p, i) => {
    if (p >= 0) out.push([i, p]);
  });
  return out;
}

/** Point i of frame f as [x, y, z] (NaN when missing). */
export function pointAt(motion, f, i) {
  const k = (f * motion.nPoints + i) * 3;
  const p = motion.positions;
  return [p[k], p[k + 1], p[k + 2]];
}

/** Bounding box over all finite samples: {min: [x,y,z], max: [x,y,z], center, size}. */
export function bounds(motion) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const p = motion.positions;
  for (let k = 0; k < p.length; k += 3) {
    for (let a = 0; a < 3; a += 1) {
      const v = p[k + a];
      if (Number.isFinite(v)) {
        if (v < min[a]) min[a] = v;
        if (v > max[a]) max[a] = v;
      }
    }
  }
  if (!Number.isFinite(min[0])) return { min: [0, 0, 0], max: [0, 0, 0], center: [0, 0, 0], size: 1 };
  const center = [0, 1, 2].map((a) => (min[a] + max[a]) / 2);
  const size = Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2], 0.1);
  return { min, max, center, size };
}

/** Fill `lineBuf` (Float32Array, 6 per bone) and `pointBuf` (3 per point) for frame f.
 * A bone with a missing end collapses to its parent's position and is hidden by zero length. */
export function fillFrame(motion, f, pairs, lineBuf, pointBuf) {
  const p = motion.positions;
  const base = f * motion.nPoints * 3;
  pointBuf.set(p.subarray(base, base + motion.nPoints * 3));
  for (let i = 0; i < pointBuf.length; i += 1) if (!Number.isFinite(pointBuf[i])) pointBuf[i] = 0;
  pairs.forEach(([c, q], j) => {
    const kc = base + c * 3;
    const kq = base + q * 3;
    const ok = [0, 1, 2].every((a) => Number.isFinite(p[kc + a]) && Number.isFinite(p[kq + a]));
    for (let a = 0; a < 3; a += 1) {
      lineBuf[j * 6 + a] = ok ? p[kc + a] : 0;
      lineBuf[j * 6 + 3 + a] = ok ? p[kq + a] : 0;
    }
  });
}
