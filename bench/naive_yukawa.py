"""A naive peer for the speed benchmark: Yukawa, Obara & Tamamoto (2004), loop by loop.

This is the implementation a researcher would typically write from the paper, with the
same parameters and the same readings as ``buyofu.segment.yukawa2004`` (so boundaries
agree), but no vectorisation:

- the BVH is parsed line by line with ``str.split`` and ``float``;
- forward kinematics runs per frame and per joint in Python loops, with 3x3 matrices as
  nested lists;
- features (points relative to the waist origin, legs turned to face front, Qw of the
  rotation relative to the waist and to frame 0), speed (central differences), the Haar step
  approximation (block means), procedures 1-3 and the output convention are Python
  loops over frames;
- like buyofu, the procedures run at the paper's 30 fps: forward kinematics and the
  prepared points and Qw are computed at the file's rate, then decimated (when the rate
  is a whole multiple of 30) or linearly interpolated to 30 fps; boundaries are mapped
  back to the file's frames. With ``decimate_early`` (``--decimate-early``) the peer
  instead keeps every k-th frame right after parsing, so forward kinematics runs on the
  analysis frames only: the same boundaries, less work, a stronger peer.

It is a benchmark peer only (not part of the package). Run it alone with::

    .venv/bin/python bench/naive_yukawa.py FILE.bvh [--frames N] [--decimate-early]

which prints the boundaries per part and the time of each stage as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time

# Same defaults as buyofu.segment.yukawa2004.Yukawa2004Params.
THR_V = 0.02
THR_R = 0.05
THR_D_S = 10 / 30
STEP_BLOCK_S = 4 / 30
SHRINK_COARSEST_S = 16 / 30  # buyofu's default step: Haar shrinkage (universal threshold)
ANALYSIS_FPS = 30.0  # the procedures run at the paper's 30 fps

WAIST = "root"
# The representative points of each part on a CMU-named skeleton (as buyofu maps them).
PART_POINTS = {
    "HD": ["head"],
    "BD": ["thorax"],
    "RAM": ["rhand"],
    "LAM": ["lhand"],
    "LG": ["rfoot", "lfoot"],
}


# --- reading -------------------------------------------------------------------------


def read_bvh(path, max_frames=None):
    """Joints (dicts) and frames (lists of floats) of a BVH file, and its frame rate."""
    joints = []
    stack = []
    pending = None
    with open(path) as f:
        for line in f:
            toks = line.split()
            if not toks:
                continue
            key = toks[0]
            if key == "ROOT" or key == "JOINT":
                parent = stack[-1] if stack else -1
                pending = {"name": toks[1], "parent": parent, "offset": [0.0, 0.0, 0.0]}
                pending["channels"] = []
            elif key == "End":
                parent = stack[-1]
                name = joints[parent]["name"] + "_end"
                pending = {"name": name, "parent": parent, "offset": [0.0, 0.0, 0.0]}
                pending["channels"] = []
            elif key == "{":
                joints.append(pending)
                stack.append(len(joints) - 1)
            elif key == "}":
                stack.pop()
            elif key == "OFFSET":
                joints[stack[-1]]["offset"] = [float(toks[1]), float(toks[2]), float(toks[3])]
            elif key == "CHANNELS":
                joints[stack[-1]]["channels"] = toks[2:]
            elif key == "MOTION":
                break
        n_frames = int(f.readline().split(":")[1])
        frame_time = float(f.readline().split(":")[1])
        if max_frames is not None:
            n_frames = min(n_frames, max_frames)
        frames = []
        for line in f:
            toks = line.split()
            if not toks:
                continue
            frames.append([float(t) for t in toks])
            if len(frames) >= n_frames:
                break
    fps = 1.0 / frame_time
    if abs(fps - round(fps)) <= 1e-4 * round(fps):  # 0.00833333 s is 120 fps
        fps = float(round(fps))
    return joints, frames, fps


# --- 3x3 matrix helpers (nested lists) ---------------------------------------------------


def matmul(a, b):
    out = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    for i in range(3):
        for j in range(3):
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]
    return out


def matvec(a, v):
    return [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]


def transpose(a):
    return [[a[0][0], a[1][0], a[2][0]], [a[0][1], a[1][1], a[2][1]], [a[0][2], a[1][2], a[2][2]]]


def axis_rotation(axis, degrees):
    r = math.radians(degrees)
    c = math.cos(r)
    s = math.sin(r)
    if axis == "X":
        return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
    if axis == "Y":
        return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def identity():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def matrix_to_quaternion(m):
    """(x, y, z, w) of a rotation matrix (Shepperd's method)."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w = 0.25 * s
        x = (m[2][1] - m[1][2]) / s
        y = (m[0][2] - m[2][0]) / s
        z = (m[1][0] - m[0][1]) / s
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        w = (m[2][1] - m[1][2]) / s
        x = 0.25 * s
        y = (m[0][1] + m[1][0]) / s
        z = (m[0][2] + m[2][0]) / s
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        w = (m[0][2] - m[2][0]) / s
        x = (m[0][1] + m[1][0]) / s
        y = 0.25 * s
        z = (m[1][2] + m[2][1]) / s
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        w = (m[1][0] - m[0][1]) / s
        x = (m[0][2] + m[2][0]) / s
        y = (m[1][2] + m[2][1]) / s
        z = 0.25 * s
    return [x, y, z, w]


# --- forward kinematics ----------------------------------------------------------------


def guess_scale(joints):
    """Metres per file unit from the rest-pose height (as buyofu guesses it)."""
    ys = []
    for j in joints:
        y = j["offset"][1]
        p = j["parent"]
        while p >= 0:
            y += joints[p]["offset"][1]
            p = joints[p]["parent"]
        ys.append(y)
    height = max(ys) - min(ys)
    if height < 5:
        return 1.0
    if height < 400:
        return 0.01
    return 0.001


def forward_kinematics(joints, frames, keep):
    """Per frame: global position (metres) and rotation matrix of the joints in ``keep``."""
    scale = guess_scale(joints)
    index = {j["name"]: k for k, j in enumerate(joints)}
    kept = [index[name] for name in keep]
    positions = {name: [] for name in keep}
    rotations = {name: [] for name in keep}
    for values in frames:
        glob_pos = []
        glob_rot = []
        col = 0
        for j in joints:
            local_r = identity()
            local_t = list(j["offset"])
            for ch in j["channels"]:
                v = values[col]
                col += 1
                if ch.endswith("rotation"):
                    local_r = matmul(local_r, axis_rotation(ch[0], v))
                else:
                    local_t["XYZ".index(ch[0])] = v  # a position channel replaces the offset
            p = j["parent"]
            if p < 0:
                glob_pos.append(local_t)
                glob_rot.append(local_r)
            else:
                d = matvec(glob_rot[p], local_t)
                pp = glob_pos[p]
                glob_pos.append([pp[0] + d[0], pp[1] + d[1], pp[2] + d[2]])
                glob_rot.append(matmul(glob_rot[p], local_r))
        for name, k in zip(keep, kept, strict=True):
            gp = glob_pos[k]
            positions[name].append([gp[0] * scale, gp[1] * scale, gp[2] * scale])
            rotations[name].append(glob_rot[k])
    return positions, rotations


# --- features --------------------------------------------------------------------------


def heading_rotation(angle):
    """Rotation about the vertical (Y) axis."""
    return axis_rotation("Y", math.degrees(angle))


def waist_heading(r_waist):
    """Heading angle: the twist about Y of the waist's orientation."""
    x, y, z, w = matrix_to_quaternion(r_waist)
    if math.sqrt(y * y + w * w) < 1e-12:
        return 0.0
    return 2.0 * math.atan2(y, w)


def qw_series(frames_rel):
    """Qw of each relative rotation taken against frame 0, signs kept continuous."""
    ref_t = transpose(frames_rel[0])
    out = []
    prev = None
    for m in frames_rel:
        q = matrix_to_quaternion(matmul(ref_t, m))
        if prev is not None:
            dot = q[0] * prev[0] + q[1] * prev[1] + q[2] * prev[2] + q[3] * prev[3]
            if dot < 0:
                q = [-q[0], -q[1], -q[2], -q[3]]
        out.append(q[3])
        prev = q
    if out[0] < 0:
        out = [-w for w in out]
    return out


def prepare(part, point, positions, rotations):
    """``(prepared positions, Qw series)`` of one representative point."""
    wp = positions[WAIST]
    wr = rotations[WAIST]
    pp = positions[point]
    pr = rotations[point]
    n = len(pp)
    prepared = []
    rel = []
    if part == "LG":
        heading = [waist_heading(wr[t]) for t in range(n)]
        for t in range(n):
            turn_t = transpose(heading_rotation(heading[t] - heading[0]))
            hub = [wp[t][0], 0.0, wp[t][2]]
            d = matvec(turn_t, [pp[t][0] - hub[0], pp[t][1] - hub[1], pp[t][2] - hub[2]])
            prepared.append([hub[0] + d[0], hub[1] + d[1], hub[2] + d[2]])
            rel.append(matmul(transpose(heading_rotation(heading[t])), pr[t]))
    else:
        for t in range(n):
            # the waist position is the origin (buyofu's default body_frame "waist_origin")
            prepared.append([pp[t][0] - wp[t][0], pp[t][1] - wp[t][1], pp[t][2] - wp[t][2]])
            rel.append(matmul(transpose(wr[t]), pr[t]))
    return prepared, qw_series(rel)


def speed(prepared, fps):
    """Norm of the central-difference velocity (one-sided at both ends), m/s."""
    n = len(prepared)
    out = []
    for t in range(n):
        if t == 0:
            a, b, div = prepared[0], prepared[1], 1.0
        elif t == n - 1:
            a, b, div = prepared[n - 2], prepared[n - 1], 1.0
        else:
            a, b, div = prepared[t - 1], prepared[t + 1], 2.0
        vx = (b[0] - a[0]) / div * fps
        vy = (b[1] - a[1]) / div * fps
        vz = (b[2] - a[2]) / div * fps
        out.append(math.sqrt(vx * vx + vy * vy + vz * vz))
    return out


def haar_step(signal, block):
    """Haar approximation with the details dropped: the mean of every block of frames."""
    n = len(signal)
    out = [0.0] * n
    for start in range(0, n, block):
        total = 0.0
        for k in range(start, start + block):
            total += signal[k] if k < n else signal[n - 1]  # pad with the last value
        mean = total / block
        for k in range(start, min(start + block, n)):
            out[k] = mean
    return out


def haar_shrink(signal, level):
    """Haar transform to ``level`` (orthonormal, as PyWavelets' periodization), hard
    threshold of the details at sigma * sqrt(2 ln n), inverse; loop by loop."""
    n = len(signal)
    block = 2**level
    padded = list(signal) + [signal[-1]] * ((-n) % block)
    m = len(padded)
    r2 = math.sqrt(2.0)
    approx = padded
    details = []
    for _ in range(level):
        a, d = [], []
        for k in range(0, len(approx), 2):
            a.append((approx[k] + approx[k + 1]) / r2)
            d.append((approx[k] - approx[k + 1]) / r2)
        details.append(d)
        approx = a
    finest = sorted(abs(x) for x in details[0])
    h = len(finest)
    med = finest[h // 2] if h % 2 else (finest[h // 2 - 1] + finest[h // 2]) / 2
    thr = med / 0.6745 * math.sqrt(2.0 * math.log(m))
    for d in details:
        for k in range(len(d)):
            if abs(d[k]) <= thr:
                d[k] = 0.0
    for d in reversed(details):
        out = []
        for k in range(len(d)):
            out.append((approx[k] + d[k]) / r2)
            out.append((approx[k] - d[k]) / r2)
        approx = out
    return approx[:n]


# --- procedures 1-3 --------------------------------------------------------------------


def resample(prepared, qw, fps):
    """Linear interpolation of prepared points and Qw at the analysis rate."""
    n = len(prepared)
    ratio = fps / ANALYSIS_FPS
    n_out = int(math.floor((n - 1) / ratio)) + 1
    out_p = []
    out_q = []
    for k in range(n_out):
        t = k * ratio
        i = min(int(math.floor(t)), n - 1)
        j = min(i + 1, n - 1)
        a = t - i
        out_p.append([prepared[i][c] * (1 - a) + prepared[j][c] * a for c in range(3)])
        out_q.append(qw[i] * (1 - a) + qw[j] * a)
    return out_p, out_q


def procedure1(step, thr_v_abs, thr_d, speed=None):
    """Speed jumps: cases 1 and 2, or 3 when the two jumps are closer than thr_d.

    With ``speed``, case 1 moves to the first frame after the speed's peak (between the
    previous jump and i) where the speed is at most thr_v above the level after jump i,
    and case 2 to the last frame before the speed's peak (between j and the next jump)
    where it is at most thr_v above the level before jump j (buyofu's ``localise``).
    """
    jumps = []
    for t in range(len(step) - 1):
        a = step[t + 1] - step[t]
        if abs(a) > thr_v_abs:
            jumps.append((t, a))
    out = []
    for k in range(len(jumps) - 1):
        i, ai = jumps[k]
        j, aj = jumps[k + 1]
        if ai < 0 and aj > 0:
            if speed is not None:
                lo = jumps[k - 1][0] + 1 if k > 0 else 0
                hi = jumps[k + 2][0] if k + 2 < len(jumps) else len(step) - 1
                peak1 = lo
                for t in range(lo, i + 1):
                    if speed[t] > speed[peak1]:
                        peak1 = t
                peak2 = j
                for t in range(j, hi + 1):
                    if speed[t] > speed[peak2]:
                        peak2 = t
                i2 = j2 = None
                for t in range(peak1, j + 1):
                    if speed[t] <= step[i + 1] + thr_v_abs:
                        i2 = t
                        break
                for t in range(peak2, i - 1, -1):
                    if speed[t] <= step[j] + thr_v_abs:
                        j2 = t
                        break
                i2 = i if i2 is None else i2
                j2 = j if j2 is None else j2
                if j2 >= i2:
                    i, j = i2, j2
            if j - i < thr_d:
                out.append(((i + j) // 2, {3}))
            else:
                out.append((i, {1}))
                out.append((j, {2}))
    return out


def procedure2(r, thr_r_abs):
    """Macroscopic extrema of Qw (case 4): a zigzag scan over the local extrema."""
    n = len(r)
    # local extrema: where the sign of the difference changes (plateaus at their start)
    ext = []
    last_sign = 0
    last_t = -1
    for t in range(n - 1):
        d = r[t + 1] - r[t]
        s = 1 if d > 0 else (-1 if d < 0 else 0)
        if s == 0:
            continue
        if last_sign != 0 and s != last_sign:
            ext.append(last_t + 1)
        last_sign = s
        last_t = t
    if not ext:
        return []
    points = [0] + ext + [n - 1]
    vals = [r[p] for p in points]
    kept = []
    trend = 0
    hi = lo = 0
    eps = 0.01 * thr_r_abs  # a new high or low must beat the last by this (plateaus)
    for k in range(1, len(points)):
        v = vals[k]
        if trend >= 0 and v > vals[hi] + eps:
            hi = k
        if trend <= 0 and v < vals[lo] - eps:
            lo = k
        if trend == 0:
            if vals[hi] - v >= thr_r_abs and hi != 0:
                kept.append(hi)
                trend, lo = -1, k
            elif v - vals[lo] >= thr_r_abs and lo != 0:
                kept.append(lo)
                trend, hi = 1, k
            elif vals[hi] - v >= thr_r_abs:
                trend, lo = -1, k
            elif v - vals[lo] >= thr_r_abs:
                trend, hi = 1, k
        elif trend > 0:
            if vals[hi] - v >= thr_r_abs:
                kept.append(hi)
                trend, lo = -1, k
        else:
            if v - vals[lo] >= thr_r_abs:
                kept.append(lo)
                trend, hi = 1, k
    return [(points[k], {4}) for k in kept if 0 < points[k] < n - 1]


def noise_threshold(signal):
    """Universal threshold from the finest Haar details of the signal, loop by loop."""
    n = len(signal) - len(signal) % 2
    if n < 2:
        return 0.0
    d = sorted(abs(signal[k] - signal[k + 1]) / math.sqrt(2.0) for k in range(0, n, 2))
    h = len(d)
    med = d[h // 2] if h % 2 else (d[h // 2 - 1] + d[h // 2]) / 2
    return med / 0.6745 * math.sqrt(2.0 * math.log(max(n, 2)))


def arrival(r, extrema, margin):
    """Each extremum moved back to the first frame from which r stays within margin."""
    out = []
    prev = 0
    for e, cases in extrema:
        a = e
        while a - 1 >= prev and abs(r[a - 1] - r[e]) <= margin:
            a -= 1
        if a == prev and abs(r[prev] - r[e]) <= margin:
            a = e  # within the margin all the way back: where it arrived cannot be told
        out.append((a, cases))
        prev = e
    return out


def procedure3(candidates, thr_d):
    """Merge candidates closer than thr_d into their floored mean, chaining."""
    out = []
    for frame, cases in sorted(candidates, key=lambda c: c[0]):
        if out and frame - out[-1][0] < thr_d:
            prev_frame, prev_cases = out[-1]
            out[-1] = ((prev_frame + frame) // 2, prev_cases | cases)
        else:
            out.append((frame, set(cases)))
    return out


def finish(candidates, n_frames):
    """Boundaries in 1 .. n_frames - 1, strictly increasing."""
    frames = []
    for frame, _ in candidates:
        f = min(max(frame, 1), n_frames - 1)
        if frames and f <= frames[-1]:
            continue
        frames.append(f)
    return frames


# --- the method ------------------------------------------------------------------------


def segment(path, max_frames=None, decimate_early=False):
    """Boundaries per part of a BVH file, and the seconds spent in each stage."""
    times = {}
    t0 = time.perf_counter()
    joints, frames, fps = read_bvh(path, max_frames)
    t1 = time.perf_counter()
    n = len(frames)
    ratio = fps / ANALYSIS_FPS
    whole = abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1
    every = int(round(ratio)) if whole else 1
    if whole and decimate_early:
        frames = frames[::every]  # decimate before the kinematics
        every = 1
    keep = [WAIST] + [p for points in PART_POINTS.values() for p in points]
    positions, rotations = forward_kinematics(joints, frames, keep)
    t2 = time.perf_counter()
    times["parse_s"] = t1 - t0
    times["fk_s"] = t2 - t1
    afps = ANALYSIS_FPS
    thr_d = THR_D_S * afps
    level = max(0, int(round(math.log2(max(SHRINK_COARSEST_S * afps, 1.0)))))
    boundaries = {}
    for part, points in PART_POINTS.items():
        candidates = []
        for point in points:
            prepared, qw = prepare(part, point, positions, rotations)
            if not whole:
                prepared, qw = resample(prepared, qw, fps)
            elif every > 1:
                prepared, qw = prepared[::every], qw[::every]
            v = speed(prepared, afps)
            step = haar_shrink(v, level) if level > 0 else list(v)
            thr_v_abs = THR_V * (max(v) - min(v))  # 2 % of the speed's range
            candidates += procedure1(step, thr_v_abs, thr_d, v)
            thr_r_abs = THR_R * (max(qw) - min(qw))
            margin = min(thr_r_abs, noise_threshold(qw))
            candidates += arrival(qw, procedure2(qw, thr_r_abs), margin)
        analysis = finish(procedure3(candidates, thr_d), len(prepared))
        native = []
        for b in analysis:  # analysis frames -> the file's frames
            f = min(max(int(round(b * fps / afps)), 1), n - 1)
            if not native or f > native[-1]:
                native.append(f)
        boundaries[part] = native
    t3 = time.perf_counter()
    times["segment_s"] = t3 - t2
    times["total_s"] = t3 - t0
    return {"n_frames": n, "fps": fps, "boundaries": boundaries, "times": times}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bvh")
    ap.add_argument("--frames", type=int, default=None, help="only the first N frames")
    ap.add_argument(
        "--decimate-early", action="store_true", help="keep analysis frames before kinematics"
    )
    args = ap.parse_args()
    print(json.dumps(segment(args.bvh, args.frames, args.decimate_early)))


if __name__ == "__main__":
    main()
