"""Speed benchmarks of the motion core (a benchmark, never a timed test).

``make bench`` runs ``.venv/bin/python bench/bench_core.py``; ``--quick`` is a short smoke
run on small generated files. Every measurement runs in a child process on one core
(``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1``); peak memory is the
child's peak RSS (``os.wait4``). Figures are medians of repeated runs, and each ratio is
taken between measurements of the same run.

Measured (targets from the issue):

- parse rate of the BVH motion block (bytes after the ``Frame Time`` line / time of the
  numeric parse) >= 100 MB/s, and the whole-file read rate (``read_bvh``: parse, forward
  kinematics, orientations), on ``../shared/data/cmu/86_01.bvh`` and on a generated
  1-hour 120 fps take (432,000 frames, 31 joints);
- ``read_bvh`` >= 30x faster than ``bvhio.readAsBvh`` (on the 1-hour take bvhio reads a
  prefix and is extrapolated per frame);
- features and boundaries of the five parts of the 1-hour take (``segment``) <= 3 s;
  file to boundaries <= 10 s; peak RSS <= 2 GB;
- ``buyofu segment --json`` (all five parts) >= 30x faster than the naive peer
  (``bench/naive_yukawa.py``, the right hand) on a generated 10-minute 120 fps take,
  both measured as whole processes (interpreter start, imports, reading, the work,
  writing the output), with the right hand's boundaries compared;
- ``buyofu --help`` and ``buyofu methods`` <= 0.3 s as whole processes.

Generated takes are cached in ``bench/out/`` (gitignored), keyed by a hash of
``buyofu/synthetic.py``. Results go to ``bench/out/results.json`` and a Markdown
fragment for ``docs/benchmarks.md`` to ``bench/out/benchmarks_fragment.md``
(``bench/out/quick/`` with ``--quick``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
OUT = BENCH / "out"
CMU_FILE = ROOT.parent / "shared" / "data" / "cmu" / "86_01.bvh"
SYNTHETIC_SRC = ROOT / "backend" / "buyofu" / "synthetic.py"
ONE_CORE = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
# the whole-process runs of buyofu: OMP_NUM_THREADS (which Arrow's thread pool also reads)
# unset, the rest of ONE_CORE kept
USER_THREADS: dict[str, str | None] = {"OMP_NUM_THREADS": None}
FPS = 120

# Targets: (comparison, value).
TARGETS = {
    "parse_mb_s": (">=", 100.0),
    "vs_bvhio": (">=", 30.0),
    "segment_s": ("<=", 3.0),
    "end_to_end_s": ("<=", 10.0),
    "peak_rss_gb": ("<=", 2.0),
    "vs_naive": (">=", 30.0),
    "startup_s": ("<=", 0.3),
}


# ---------------------------------------------------------------------------------------
# Workers: run in a child process, print one JSON line.
# ---------------------------------------------------------------------------------------


def _motion_body(data: bytes) -> tuple[Any, bytes]:
    from buyofu.readers.bvh import parse_hierarchy

    h = parse_hierarchy(data, "bench")
    return h, data[h.motion_offset :]


def work_generate(a: dict[str, Any]) -> dict[str, Any]:
    from buyofu.synthetic import bvh_text, generate

    t0 = time.perf_counter()
    take = generate(seconds=a["seconds"], fps=a["fps"], seed=a["seed"])
    data = bvh_text(take)
    out = Path(a["path"])
    tmp = out.with_suffix(".tmp")
    tmp.write_bytes(data)
    tmp.replace(out)
    return {"seconds": time.perf_counter() - t0, "bytes": len(data), "frames": take.n_frames}


def work_read(a: dict[str, Any]) -> dict[str, Any]:
    """Numeric parse of the motion block, and the whole read_bvh, ``reps`` times each."""
    import pyarrow  # imported before timing, as bvhio is in its worker

    # the size of Arrow's CPU pool (its CSV reader's threads): every core unless given
    # (the child's OMP_NUM_THREADS=1, which Arrow also reads, is meant for numpy's BLAS)
    pyarrow.set_cpu_count(int(a.get("arrow_threads") or len(os.sched_getaffinity(0))))

    from buyofu.readers.bvh import _parse_motion_block, read_bvh

    path = a["path"]
    data = Path(path).read_bytes()
    h, body = _motion_body(data)
    parse_s = []
    parser = ""
    for _ in range(a["reps"]):
        t0 = time.perf_counter()
        values, parser = _parse_motion_block(data, h, "bench")
        parse_s.append(time.perf_counter() - t0)
        del values
    del data
    read_s = []
    for _ in range(a["reps"]):
        t0 = time.perf_counter()
        motion = read_bvh(path)
        read_s.append(time.perf_counter() - t0)
        n_frames = motion.n_frames
        del motion
    return {
        "file_bytes": Path(path).stat().st_size,
        "body_bytes": len(body),
        "n_frames": n_frames,
        "parse_s": parse_s,
        "read_s": read_s,
        "parser": parser,
    }


def work_pipeline(a: dict[str, Any]) -> dict[str, Any]:
    """File to boundaries, once: read_bvh then segment (all five parts)."""
    from buyofu.readers.bvh import read_bvh
    from buyofu.segment import segment

    t0 = time.perf_counter()
    motion = read_bvh(a["path"])
    t1 = time.perf_counter()
    result = segment(motion)
    t2 = time.perf_counter()
    return {
        "n_frames": motion.n_frames,
        "read_s": t1 - t0,
        "segment_s": t2 - t1,
        "total_s": t2 - t0,
        "boundaries": {p: r.boundaries for p, r in result.parts.items()},
    }


def work_bvhio(a: dict[str, Any]) -> dict[str, Any]:
    import bvhio

    fn = getattr(bvhio, a.get("api", "readAsBvh"))
    times = []
    for _ in range(a["reps"]):
        t0 = time.perf_counter()
        obj = fn(a["path"])
        times.append(time.perf_counter() - t0)
        del obj
    return {"times": times}


def work_profile(a: dict[str, Any]) -> dict[str, Any]:
    """cProfile of read_bvh and of segment on one file; top functions to a text file."""
    import cProfile
    import io
    import pstats

    from buyofu.readers.bvh import read_bvh
    from buyofu.segment import segment

    texts = {}
    results: dict[str, Any] = {}
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    motion = prof.runcall(read_bvh, a["path"])
    results["read_s_profiled"] = time.perf_counter() - t0
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(a.get("top", 18))
    texts["read_bvh"] = buf.getvalue()
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.runcall(segment, motion)
    results["segment_s_profiled"] = time.perf_counter() - t0
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(a.get("top", 18))
    texts["segment"] = buf.getvalue()
    with open(a["out"], "w") as f:
        for name, text in texts.items():
            f.write(f"==== cProfile of {name} on {Path(a['path']).name} (by tottime) ====\n")
            f.write(text + "\n")
    results["top"] = {name: _top_lines(text, 8) for name, text in texts.items()}
    return results


def _top_lines(pstats_text: str, n: int) -> list[str]:
    lines = pstats_text.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("ncalls"):
            return [ln.rstrip() for ln in lines[i : i + 1 + n]]
    return []


WORKERS = {
    "generate": work_generate,
    "read": work_read,
    "pipeline": work_pipeline,
    "bvhio": work_bvhio,
    "profile": work_profile,
}


# ---------------------------------------------------------------------------------------
# Parent side
# ---------------------------------------------------------------------------------------


class ChildFailed(RuntimeError):
    pass


def run_process(
    cmd: list[str], timeout: float | None = None, env: dict[str, str | None] | None = None
) -> tuple[str, float, float, float]:
    """Run ``cmd`` on one core (numpy's threads), its output into a file: ``(stdout, wall
    seconds, peak RSS in MiB, CPU seconds (user + system, every thread))``. The wall time is the whole process: interpreter start,
    imports, the work and writing the output."""
    merged = {**os.environ, **ONE_CORE, **(env or {})}
    full_env = {k: v for k, v in merged.items() if v is not None}  # None: unset
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=full_env, cwd=ROOT)
        # A blocking wait, the timeout from a timer thread: polling every few ms woke this
        # process hundreds of times a second beside the child on two CPUs, and made a
        # one-second child about 0.03 s slower.
        killed = threading.Event()

        def kill() -> None:
            killed.set()
            proc.kill()

        timer = None if timeout is None else threading.Timer(timeout, kill)
        if timer is not None:
            timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            if timer is not None:
                timer.cancel()
        wall = time.perf_counter() - t0
        timed_out = killed.is_set()
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        stdout = out.read().decode()
        stderr = err.read().decode()
    name = " ".join(Path(c).name for c in cmd[:3])
    if timed_out:
        raise ChildFailed(f"{name} timed out after {timeout:.0f} s")
    if proc.returncode != 0:
        raise ChildFailed(f"{name} failed ({proc.returncode}):\n{stderr[-3000:]}")
    return stdout, wall, usage.ru_maxrss / 1024, usage.ru_utime + usage.ru_stime  # KiB


def run_child(task: str, args: dict[str, Any], timeout: float | None = None) -> dict[str, Any]:
    """Run one worker in a fresh one-core child; adds ``wall_s`` and ``peak_rss_mb``."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", task, json.dumps(args)]
    stdout, wall, rss, _ = run_process(cmd, timeout)
    result = json.loads(stdout.strip().splitlines()[-1])
    result["wall_s"] = wall
    result["peak_rss_mb"] = rss
    return result


def buyofu_command() -> list[str]:
    """The installed ``buyofu`` command of this interpreter's environment."""
    script = Path(sys.executable).parent / "buyofu"
    return [str(script)] if script.exists() else [sys.executable, "-m", "buyofu.cli"]


def baseline_source(rev: str) -> Path:
    """The core at git revision ``rev``, extracted into ``bench/out/`` (``backend/`` only),
    so the same run can time the code before a change beside the code after it."""
    commit = subprocess.run(
        ["git", "rev-parse", "--short", rev], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.strip()
    out = OUT / f"baseline-{commit}"
    if not (out / "backend" / "buyofu").is_dir():
        out.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(
            ["git", "archive", commit, "backend"], cwd=ROOT, capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    return out


def compile_bytecode(package: Path) -> None:
    """Write the bytecode of ``package`` (its ``__pycache__``), as installing it does:
    pip compiles every module of a wheel it installs, while an editable install leaves
    it to the first import, which ``PYTHONDONTWRITEBYTECODE=1`` (set on the machines of
    this project) turns into a compilation of every module at every start. The naive
    peer is one script, compiled at every run like any script; the standard library it
    imports comes with its bytecode."""
    import compileall

    compileall.compile_dir(str(package), quiet=1)


def whole_process(
    cmd: list[str], reps: int, env: dict[str, str | None] | None = None
) -> dict[str, Any]:
    """``reps`` runs of ``cmd`` as whole processes: wall times, their median, peak RSS and
    the last run's output."""
    return whole_processes({"run": (cmd, reps, env)})["run"]


def whole_processes(
    runs: dict[str, tuple[list[str], int, dict[str, str | None] | None]], warmup: int = 0
) -> dict[str, dict[str, Any]]:
    """:func:`whole_process` of several commands, ``{name: (cmd, reps, env)}``, their runs
    interleaved (one run of each in turn, for as many rounds as each has runs), so a
    machine that gets busier or quieter during the benchmark moves every command's times
    alike and their ratios stay comparable. ``warmup`` untimed runs of each first: on
    these virtual machines the first second-long run after another program (the peer's
    20 s, or nothing for a while) is 0.1-0.4 s slower than the next ones."""
    acc: dict[str, dict[str, Any]] = {
        name: {"cmd": cmd, "walls_s": [], "cpus_s": [], "peak_rss_mb": 0.0, "out": ""}
        for name, (cmd, _, _) in runs.items()
    }
    for _ in range(warmup):
        for cmd, _, env in runs.values():
            run_process(cmd, env=env)
    for i in range(max(reps for _, reps, _ in runs.values())):
        for name, (cmd, reps, env) in runs.items():
            if i >= reps:
                continue
            stdout, wall, peak, cpu = run_process(cmd, env=env)
            a = acc[name]
            a["walls_s"].append(wall)
            a["cpus_s"].append(cpu)
            a["peak_rss_mb"] = max(a["peak_rss_mb"], peak)
            a["out"] = stdout
    for a in acc.values():
        a["wall_s"] = med(a["walls_s"])
        a["cpu_s"] = med(a["cpus_s"])
    return acc


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def synthetic_path(seconds: int) -> Path:
    digest = hashlib.sha256(SYNTHETIC_SRC.read_bytes()).hexdigest()[:8]
    return OUT / f"synth_{seconds}s_{FPS}fps_seed0_{digest}.bvh"


def ensure_synthetic(seconds: int) -> tuple[Path, dict[str, Any]]:
    path = synthetic_path(seconds)
    info: dict[str, Any] = {"path": str(path.relative_to(ROOT)), "seconds": seconds, "fps": FPS}
    if path.exists():
        info["cached"] = True
        return path, info
    log(f"generating {path.name} ({seconds} s at {FPS} fps; cached for later runs) ...")
    res = run_child("generate", {"seconds": seconds, "fps": FPS, "seed": 0, "path": str(path)})
    info.update(cached=False, generate_s=res["seconds"])
    return path, info


def tiled_path(source: Path, seconds: int) -> Path:
    return OUT / f"{source.stem}_tiled_{seconds}s.bvh"


def ensure_tiled(source: Path, seconds: int) -> tuple[Path, dict[str, Any]]:
    """A real take made ``seconds`` long: its frames played forwards, then backwards,
    and so on (no jump where the copies meet), the hierarchy, the numbers and their
    digits as in the file. From CMU 86_01 (4,579 frames at 120 fps, six decimals) ten
    minutes are 72,000 frames and 68.7 MB: the size of the file issue 9 was measured on.
    Written to ``bench/out`` (not kept in the repository, like the shared data)."""
    path = tiled_path(source, seconds)
    info: dict[str, Any] = {"path": str(path.relative_to(ROOT)), "seconds": seconds, "fps": FPS}
    if path.exists() and path.stat().st_mtime >= source.stat().st_mtime:
        info["cached"] = True
        return path, info
    data = source.read_bytes()
    head, sep, rest = data.partition(b"\nMOTION")
    lines = rest.split(b"\n")  # "", Frames:, Frame Time:, the frames
    frames = [line.rstrip(b"\r") for line in lines[3:] if line.strip()]
    fps = round(1.0 / float(lines[2].split(b":", 1)[1]))
    n = int(seconds * fps)
    body: list[bytes] = []
    forwards = True
    while len(body) < n:
        body.extend(frames if forwards else frames[::-1])
        forwards = not forwards
    text = b"".join(
        [head, sep, b"\nFrames: %d\n" % n, lines[2].rstrip(b"\r"), b"\n"]
        + [b"\n".join(body[:n]), b"\n"]
    )
    OUT.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".part")
    tmp.write_bytes(text)
    tmp.replace(path)
    info["cached"] = False
    return path, info


def prefix_file(path: Path, n_frames: int) -> Path:
    """The first ``n_frames`` frames of a BVH as their own file (cached beside it)."""
    out = path.with_name(f"{path.stem}.first{n_frames}.bvh")
    if out.exists() and out.stat().st_mtime >= path.stat().st_mtime:
        return out
    data = path.read_bytes()
    import re

    m = re.search(rb"^Frames:[ \t]*(\d+)[ \t]*\r?\n(Frame Time:[^\n]*\n)", data, flags=re.M)
    if m is None:
        raise RuntimeError(f"{path}: no Frames/Frame Time header")
    start = m.end()
    end = start
    for _ in range(n_frames):
        end = data.index(b"\n", end) + 1
    head = data[: m.start()] + b"Frames: %d\n" % n_frames + m.group(2)
    tmp = out.with_suffix(".tmp")
    tmp.write_bytes(head + data[start:end])
    tmp.replace(out)
    return out


def med(xs: list[float]) -> float:
    return float(statistics.median(xs))


def verdict(key: str, value: float | None) -> str:
    if value is None:
        return "n/a"
    op, target = TARGETS[key]
    ok = value >= target if op == ">=" else value <= target
    return "PASS" if ok else "MISS"


def match_boundaries(a: list[int], b: list[int], tol: int) -> int:
    """Greedy one-to-one matches between two sorted boundary lists within ``tol`` frames."""
    i = j = hits = 0
    while i < len(a) and j < len(b):
        if abs(a[i] - b[j]) <= tol:
            hits += 1
            i += 1
            j += 1
        elif a[i] < b[j]:
            i += 1
        else:
            j += 1
    return hits


def match_pairs(a: list[int], b: list[int], tol: int) -> list[tuple[int, int]]:
    """Greedy one-to-one pairs between two sorted boundary lists within ``tol`` frames."""
    i = j = 0
    out = []
    while i < len(a) and j < len(b):
        if abs(a[i] - b[j]) <= tol:
            out.append((a[i], b[j]))
            i += 1
            j += 1
        elif a[i] < b[j]:
            i += 1
        else:
            j += 1
    return out


def agreement(ours: list[int], theirs: list[int], fps: float) -> dict[str, Any]:
    """Right-hand boundaries of buyofu and of the peer: counts, exact matches, and
    one-to-one matches within 5 and 10 frames at 30 fps (10 is the merge distance thr_d)."""
    per = fps / 30.0
    out: dict[str, Any] = {"buyofu": len(ours), "peer": len(theirs)}
    out["exact"] = len(set(ours) & set(theirs))
    for n in (5, 10):
        pairs = match_pairs(ours, theirs, int(round(n * per)))
        out[f"within_{n}"] = len(pairs)
        out[f"mean_offset_{n}"] = (
            sum(abs(x - y) for x, y in pairs) / len(pairs) / per if pairs else float("nan")
        )
    return out


def machine_info() -> dict[str, Any]:
    import numpy
    import pywt
    import scipy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import importlib.metadata as md

        bvhio_version = md.version("bvhio")
    except Exception:  # noqa: BLE001 - informational only
        bvhio_version = "not installed"
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    ).stdout.strip()
    return {
        "nproc": len(os.sched_getaffinity(0)),
        "cpu": cpu,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "pywavelets": pywt.__version__,
        "bvhio": bvhio_version,
        "platform": platform.platform(),
        "commit": commit + ("+local changes" if dirty else ""),
        "loadavg_start": list(os.getloadavg()),
        "date": dt.datetime.now().astimezone().isoformat(timespec="seconds"),
    }


# ---------------------------------------------------------------------------------------
# The benchmark
# ---------------------------------------------------------------------------------------


def read_and_pipeline(
    args: argparse.Namespace,
    paths: dict[str, Path],
    files: dict[str, dict[str, Any]],
    reading: dict[str, Any],
    peer: dict[str, Any],
    pipe: dict[str, Any],
    reps_fast: int,
    reps_slow: int,
) -> None:
    """Sections 1-3: reading against bvhio, and file to boundaries in-process."""
    quick = args.quick
    long_path = paths["long"]
    # 1. Reading: numeric parse and read_bvh.
    for key in [k for k in ("cmu", "long") if k in paths]:
        slow = paths[key].stat().st_size > 50e6
        log(f"read {paths[key].name} ...")
        r = run_child("read", {"path": str(paths[key]), "reps": reps_slow if slow else reps_fast})
        r["parse_s_median"] = med(r["parse_s"])
        r["read_s_median"] = med(r["read_s"])
        r["motion_mb_s"] = r["body_bytes"] / 1e6 / r["parse_s_median"]
        r["file_mb_s"] = r["file_bytes"] / 1e6 / r["read_s_median"]
        files[key]["n_frames"] = r["n_frames"]
        # the same read with Arrow's CSV reader on one thread (the default uses every core)
        one = run_child(
            "read",
            {
                "path": str(paths[key]),
                "reps": reps_slow if slow else reps_fast,
                "arrow_threads": 1,
            },
        )
        r["one_thread"] = {
            "parse_s_median": med(one["parse_s"]),
            "read_s_median": med(one["read_s"]),
            "motion_mb_s": one["body_bytes"] / 1e6 / med(one["parse_s"]),
        }
        reading[key] = r

    # 2. bvhio.readAsBvh (and readAsHierarchy on the CMU file, for context).
    if "cmu" in paths:
        log("bvhio on 86_01 ...")
        b = run_child("bvhio", {"path": str(paths["cmu"]), "reps": reps_fast}, timeout=900)
        b["median_s"] = med(b["times"])
        b["ratio"] = b["median_s"] / reading["cmu"]["read_s_median"]
        peer["cmu"] = b
        if not args.skip_hierarchy and not quick:
            h = run_child(
                "bvhio",
                {"path": str(paths["cmu"]), "reps": reps_slow, "api": "readAsHierarchy"},
                timeout=900,
            )
            h["median_s"] = med(h["times"])
            h["ratio"] = h["median_s"] / reading["cmu"]["read_s_median"]
            peer["cmu_hierarchy"] = h
    n_long = reading["long"]["n_frames"]
    n_pre = min(args.bvhio_frames if not quick else 1200, n_long)
    pre = prefix_file(long_path, n_pre) if n_pre < n_long else long_path
    log(f"bvhio on the first {n_pre} frames of {long_path.name} ...")
    b = run_child("bvhio", {"path": str(pre), "reps": reps_slow}, timeout=args.bvhio_cap_s)
    b["median_s"] = med(b["times"])
    b["frames"] = n_pre
    b["extrapolated_s"] = b["median_s"] * n_long / n_pre
    b["ratio"] = b["extrapolated_s"] / reading["long"]["read_s_median"]
    peer["long"] = b

    # 3. File to boundaries, and peak memory.
    for key, reps in (("long", reps_slow), ("ten", reps_fast), ("cmu", reps_fast)):
        if key not in paths:
            continue
        log(f"pipeline on {paths[key].name} x{reps} ...")
        runs = [run_child("pipeline", {"path": str(paths[key])}) for _ in range(reps)]
        pipe[key] = {
            "runs": [{k: v for k, v in r.items() if k != "boundaries"} for r in runs],
            "read_s": med([r["read_s"] for r in runs]),
            "segment_s": med([r["segment_s"] for r in runs]),
            "total_s": med([r["total_s"] for r in runs]),
            "wall_s": med([r["wall_s"] for r in runs]),
            "peak_rss_mb": max(r["peak_rss_mb"] for r in runs),
            "n_boundaries": {p: len(v) for p, v in runs[0]["boundaries"].items()},
            "boundaries": runs[0]["boundaries"],
        }
        files[key]["n_frames"] = runs[0]["n_frames"]


def run(args: argparse.Namespace) -> dict[str, Any]:
    quick = args.quick
    out_dir = OUT / "quick" if quick else OUT
    out_dir.mkdir(parents=True, exist_ok=True)
    long_s, ten_s = (60, 30) if quick else (3600, 600)
    reps_fast = 2 if quick else 5
    reps_slow = 1 if quick else 3
    res: dict[str, Any] = {"quick": quick, "machine": machine_info(), "targets": TARGETS}
    log(f"machine: {res['machine']}")

    only_whole = args.whole_process_only
    ten_path, ten_info = ensure_synthetic(ten_s)
    files: dict[str, dict[str, Any]] = {"ten": ten_info}
    paths = {"ten": ten_path}
    if not only_whole:
        long_path, files["long"] = ensure_synthetic(long_s)
        paths["long"] = long_path
    if CMU_FILE.exists():
        paths["cmu"] = CMU_FILE
        files["cmu"] = {"path": str(CMU_FILE), "fps": FPS}
        paths["cmu_ten"], files["cmu_ten"] = ensure_tiled(CMU_FILE, ten_s)
    else:
        log(f"{CMU_FILE} not found: the CMU rows are skipped")
    for key, p in paths.items():
        files[key]["bytes"] = p.stat().st_size
        p.read_bytes()  # into the page cache
    res["files"] = files

    reading: dict[str, Any] = {}
    peer: dict[str, Any] = {}
    pipe: dict[str, Any] = {}
    if not only_whole:
        read_and_pipeline(args, paths, files, reading, peer, pipe, reps_fast, reps_slow)
    res["reading"] = reading
    res["bvhio"] = peer
    res["pipeline"] = pipe

    # 4. Whole processes: `buyofu segment --json` (five parts) against the naive peer
    # (the right hand), each a fresh process in this run; no cache carries work between.
    naive: dict[str, Any] = {}
    cli = buyofu_command()
    peer_cmd = [sys.executable, str(BENCH / "naive_yukawa.py")]
    res["bytecode"] = not args.no_bytecode
    if res["bytecode"]:
        compile_bytecode(ROOT / "backend" / "buyofu")
        if args.baseline:
            compile_bytecode(baseline_source(args.baseline) / "backend" / "buyofu")
    for key in [k for k in ("ten", "cmu_ten", "cmu") if k in paths]:
        path = str(paths[key])
        # One run of each command in turn, so the ratios are of runs under the same load:
        # buyofu, buyofu with Arrow on one thread and the baseline after a warm-up run of
        # each, then the peers (a short run right after the peer's 20 s is slower: the
        # commands of about a second are not interleaved with it).
        # buyofu as a user runs it: numpy's BLAS on one core (ONE_CORE, as everywhere
        # here), but OMP_NUM_THREADS unset, so Arrow's CSV reader has its default pool
        # (every core); the one-thread rows set it to 1.
        seg = [*cli, "segment", "--json", path]
        runs: dict[str, tuple[list[str], int, dict[str, str | None] | None]] = {
            "buyofu": (seg, reps_fast, USER_THREADS),
            "buyofu_one_thread": (seg, reps_fast, {"OMP_NUM_THREADS": "1"}),
        }
        if args.baseline:
            src = baseline_source(args.baseline)
            runs["baseline"] = (
                [sys.executable, "-m", "buyofu.cli", "segment", "--json", path],
                reps_fast,
                {**USER_THREADS, "PYTHONPATH": str(src / "backend")},
            )
        peers: dict[str, tuple[list[str], int, dict[str, str | None] | None]] = {
            "peer": ([*peer_cmd, path], args.naive_reps, None)
        }
        if not args.skip_early:
            peers["peer_early"] = ([*peer_cmd, path, "--decimate-early"], reps_slow, None)
        for group in (runs, peers):
            log(
                f"{paths[key].name}, whole processes, interleaved: "
                + ", ".join(f"{name} x{reps}" for name, (_, reps, _) in group.items())
                + " ..."
            )
        got = whole_processes(runs, warmup=1)
        got.update(whole_processes(peers))
        ours, one = got["buyofu"], got["buyofu_one_thread"]
        doc = json.loads(ours.pop("out"))
        one.pop("out")
        files[key]["n_frames"] = doc["n_frames"]
        ours["n_boundaries"] = {p: len(r.get("boundaries", [])) for p, r in doc["parts"].items()}
        entry: dict[str, Any] = {"buyofu": ours, "buyofu_one_thread": one}
        if args.baseline:
            base = got["baseline"]
            base.pop("out")
            base["rev"] = baseline_source(args.baseline).name.removeprefix("baseline-")
            entry["baseline"] = base
        for name in peers:
            r = got[name]
            out = json.loads(r.pop("out"))
            r["times"] = out["times"]
            r["ratio"] = r["wall_s"] / ours["wall_s"]
            r["ratio_one_thread"] = r["wall_s"] / one["wall_s"]
            if "baseline" in entry:
                r["ratio_baseline"] = r["wall_s"] / entry["baseline"]["wall_s"]
            r["agreement"] = agreement(
                doc["parts"]["RAM"]["boundaries"], out["boundaries"], out["fps"]
            )
            entry[name] = r
        naive[key] = entry
    res["naive"] = naive

    # 4b. Start-up: the commands that need no capture.
    startup: dict[str, Any] = {}
    for name, argv in (("help", ["--help"]), ("methods", ["methods"])):
        r = whole_process([*cli, *argv], 3 if quick else 9)
        r.pop("out")
        startup[name] = r
    res["startup"] = startup

    # 5. Verdicts.
    verdicts: dict[str, Any] = {}
    for key in reading:
        verdicts[f"parse_{key}"] = verdict("parse_mb_s", reading[key]["motion_mb_s"])
    for key in ("cmu", "long"):
        if key in peer:
            verdicts[f"bvhio_{key}"] = verdict("vs_bvhio", peer[key]["ratio"])
    if "long" in pipe:
        L = pipe["long"]
        verdicts["segment_long"] = verdict("segment_s", L["segment_s"])
        verdicts["end_to_end_long"] = verdict("end_to_end_s", L["wall_s"])
        verdicts["peak_rss_long"] = verdict("peak_rss_gb", L["peak_rss_mb"] * 2**20 / 1e9)
    verdicts["naive_ten"] = verdict("vs_naive", naive["ten"]["peer"]["ratio"])
    if "cmu_ten" in naive:
        verdicts["naive_cmu_ten"] = verdict("vs_naive", naive["cmu_ten"]["peer"]["ratio"])
    if "peer_early" in naive["ten"]:
        verdicts["naive_early_ten"] = verdict("vs_naive", naive["ten"]["peer_early"]["ratio"])
    for name, r in startup.items():
        verdicts[f"startup_{name}"] = verdict("startup_s", r["wall_s"])
    res["verdicts"] = verdicts

    # 6. Profiles of misses.
    if not only_whole and not args.no_profile and any(v == "MISS" for v in verdicts.values()):
        prof_out = out_dir / "profile_long.txt"
        log(f"profiling read_bvh and segment on {paths['long'].name} -> {prof_out.name} ...")
        p = run_child("profile", {"path": str(paths["long"]), "out": str(prof_out)})
        p["file"] = str(prof_out.relative_to(ROOT))
        res["profile"] = p
    res["machine"]["loadavg_end"] = list(os.getloadavg())
    return res


# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------


def fmt(x: float, digits: int = 2) -> str:
    """Truncate (never round up) to ``digits`` decimals."""
    scale = 10**digits
    return f"{int(x * scale) / scale:.{digits}f}"


def fmt_up(x: float, digits: int = 2) -> str:
    """For figures where smaller is better: round up, so a time is never understated."""
    scale = 10**digits
    v = -int(-x * scale) / scale
    return f"{v:.{digits}f}"


def long_rows(L: dict[str, Any], name: str, vd: dict[str, str]) -> list[str]:
    return [
        f"| Features + boundaries, 5 parts (`segment`) | {name} "
        f"| {fmt_up(L['segment_s'], 2)} s | | | <= 3 s | {vd['segment_long']} |",
        f"| File to boundaries (child process wall, incl. imports) | {name} "
        f"| {fmt_up(L['wall_s'], 2)} s (in-process {fmt_up(L['total_s'], 2)} s: read "
        f"{fmt_up(L['read_s'], 2)} + segment {fmt_up(L['segment_s'], 2)}) | | | <= 10 s "
        f"| {vd['end_to_end_long']} |",
        f"| Peak RSS, file to boundaries | {name} "
        f"| {fmt_up(L['peak_rss_mb'] * 2**20 / 1e9, 2)} GB ({L['peak_rss_mb']:.0f} MiB) | | "
        f"| <= 2 GB | {vd['peak_rss_long']} |",
    ]


def table(res: dict[str, Any]) -> str:
    f = res["files"]
    rd = res["reading"]
    bv = res["bvhio"]
    pp = res["pipeline"]
    nv = res["naive"]
    vd = res["verdicts"]
    long_name = "1-hour synthetic" if not res["quick"] else "60 s synthetic"
    ten_name = "10-min synthetic" if not res["quick"] else f"{f['ten']['seconds']} s synthetic"
    names = {"cmu": "86_01.bvh", "long": long_name, "ten": ten_name}
    names["cmu_ten"] = (
        f"86_01.bvh tiled to {f['ten']['seconds'] // 60} min"
        if not res["quick"]
        else f"86_01.bvh tiled to {f['ten']['seconds']} s"
    )

    def frames(key: str) -> str:
        return f"{f[key]['n_frames']:,} fr, {f[key]['bytes'] / 1e6:.1f} MB"

    rows = [
        "| Measure | File | buyofu | Peer | Ratio | Target | Result |",
        "|---|---|---|---|---|---|---|",
    ]
    for key in ("cmu", "long"):
        if key not in rd:
            continue
        r = rd[key]
        rows.append(
            f"| Motion-block parse rate (numeric parse) | {names[key]} ({frames(key)}) "
            f"| {fmt(r['motion_mb_s'], 1)} MB/s ({fmt_up(r['parse_s_median'], 3)} s) | | "
            f"| >= 100 MB/s | {vd[f'parse_{key}']} |"
        )
        rows.append(
            f"| Whole-file read rate (`read_bvh`) | {names[key]} "
            f"| {fmt(r['file_mb_s'], 1)} MB/s ({fmt_up(r['read_s_median'], 3)} s) | | | - | - |"
        )
    for key in ("cmu", "long"):
        if key not in bv:
            continue
        b = bv[key]
        if key == "long":
            peer = (
                f"`bvhio.readAsBvh` {fmt(b['extrapolated_s'], 1)} s (extrapolated from "
                f"{b['frames']:,} frames: {fmt(b['median_s'], 2)} s)"
            )
        else:
            peer = f"`bvhio.readAsBvh` {fmt(b['median_s'], 3)} s"
        rows.append(
            f"| Read, `read_bvh` vs bvhio | {names[key]} "
            f"| {fmt_up(rd[key]['read_s_median'], 3)} s | {peer} | {fmt(b['ratio'], 1)}x "
            f"| >= 30x | {vd[f'bvhio_{key}']} |"
        )
        one = rd[key].get("one_thread")
        if one:
            peer_s = b["extrapolated_s"] if key == "long" else b["median_s"]
            rows.append(
                f"| Read, `read_bvh` vs bvhio, Arrow on one thread | {names[key]} "
                f"| {fmt_up(one['read_s_median'], 3)} s (parse {fmt(one['motion_mb_s'], 1)} MB/s)"
                f" | (as above) | {fmt(peer_s / one['read_s_median'], 1)}x | - | - |"
            )
    if "cmu_hierarchy" in bv:
        h = bv["cmu_hierarchy"]
        rows.append(
            f"| Read, `read_bvh` vs bvhio (context) | {names['cmu']} "
            f"| {fmt_up(rd['cmu']['read_s_median'], 3)} s "
            f"| `bvhio.readAsHierarchy` {fmt(h['median_s'], 2)} s | {fmt(h['ratio'], 1)}x | - | - |"
        )
    L = pp.get("long")
    if L is not None:
        rows += long_rows(L, names["long"], vd)
    for key in ("ten", "cmu_ten", "cmu"):
        if key not in nv:
            continue
        e = nv[key]
        ours = e["buyofu"]
        for name, label in (("peer", "naive peer"), ("peer_early", "naive peer, decimated early")):
            if name not in e:
                continue
            n = e[name]
            if key == "ten":
                verdict_cell = (
                    f">= 30x | {vd['naive_ten' if name == 'peer' else 'naive_early_ten']}"
                )
            elif key == "cmu_ten" and name == "peer":
                verdict_cell = f">= 30x | {vd['naive_cmu_ten']}"
            else:
                verdict_cell = "- | -"
            rows.append(
                f"| `buyofu segment --json` (5 parts) vs {label} (right hand), whole processes "
                f"| {names[key]} ({frames(key)}) | {fmt_up(ours['wall_s'], 2)} s "
                f"(CPU {fmt_up(ours['cpu_s'], 2)} s) | {fmt(n['wall_s'], 1)} s "
                f"(CPU {fmt(n['cpu_s'], 1)} s) | {fmt(n['ratio'], 1)}x "
                f"(CPU {fmt(n['cpu_s'] / ours['cpu_s'], 1)}x) | {verdict_cell} |"
            )
        if "baseline" in e:
            b = e["baseline"]
            rows.append(
                f"| (the same, the code before: {b['rev']}) | {names[key]} "
                f"| {fmt_up(b['wall_s'], 2)} s (CPU {fmt_up(b['cpu_s'], 2)} s) | (as above) "
                f"| {fmt(e['peer']['ratio_baseline'], 1)}x "
                f"(CPU {fmt(e['peer']['cpu_s'] / b['cpu_s'], 1)}x) | - | - |"
            )
        one = e["buyofu_one_thread"]
        rows.append(
            f"| (the same, Arrow on one thread) | {names[key]} | {fmt_up(one['wall_s'], 2)} s "
            f"(CPU {fmt_up(one['cpu_s'], 2)} s) | (as above) "
            f"| {fmt(e['peer']['ratio_one_thread'], 1)}x "
            f"(CPU {fmt(e['peer']['cpu_s'] / one['cpu_s'], 1)}x) | - | - |"
        )
    for name, label in (("help", "`buyofu --help`"), ("methods", "`buyofu methods`")):
        r = res["startup"][name]
        rows.append(
            f"| {label}, whole process | - | {fmt_up(r['wall_s'], 3)} s "
            f"(CPU {fmt_up(r['cpu_s'], 3)} s) | | | <= 0.3 s "
            f"| {vd[f'startup_{name}']} |"
        )
    return "\n".join(rows)


def agreement_text(res: dict[str, Any]) -> str:
    out = []
    take = f"{res['files']['ten']['seconds']} s take" if res["quick"] else "10-minute take"
    for key, label in (("ten", f"the {take}"), ("cmu_ten", "86_01 tiled"), ("cmu", "86_01.bvh")):
        e = res["naive"].get(key)
        if e is None:
            continue
        a = e["peer"]["agreement"]
        out.append(
            f"Right hand on {label}: buyofu {a['buyofu']} boundaries, the peer {a['peer']}; "
            f"{a['exact']} identical, {a['within_5']} matched one-to-one within ±5 frames at "
            f"30 fps (mean offset {a['mean_offset_5']:.1f}), {a['within_10']} within ±10 = "
            f"thr_d (mean offset {a['mean_offset_10']:.1f})."
        )
    return " ".join(out)


def fragment(res: dict[str, Any], tab: str) -> str:
    m = res["machine"]
    f = res["files"]
    bv = res["bvhio"].get("long")
    lines = [
        f"## Motion core speed ({m['date'][:10]}{', quick smoke run' if res['quick'] else ''})",
        "",
        "Reproduce: `make bench` (runs `.venv/bin/python bench/bench_core.py`; "
        "`--quick` for a short smoke run).",
        "",
        f"Machine: {m['nproc']} CPUs available (`nproc`), {m['cpu']}; Python {m['python']}, "
        f"NumPy {m['numpy']}, SciPy {m['scipy']}, PyWavelets {m['pywavelets']}, "
        f"bvhio {m['bvhio']}; {m['platform']}; commit {m['commit']}. Load average "
        f"{m['loadavg_start'][0]:.2f} at the start, {m['loadavg_end'][0]:.2f} at the end "
        "(a shared, noisy machine).",
        "",
        "Every measurement runs in a child process with `OMP_NUM_THREADS=1 "
        "OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1`: numpy on one core. Arrow's CSV reader "
        "(the BVH motion block) uses its own thread pool, every core by default (Arrow "
        "reads OMP_NUM_THREADS too: the read rows set the pool to every core, the "
        "whole-process runs of buyofu leave OMP_NUM_THREADS unset); the 'one thread' rows "
        "pin it to one (`pyarrow.set_cpu_count(1)`, or `OMP_NUM_THREADS=1` for the "
        "command). Figures are medians "
        f"(fast measurements x{2 if res['quick'] else 5}, slow ones x{1 if res['quick'] else 3}, "
        "the naive peer as listed in results.json), ratios are between measurements of the same "
        "run. Rates are truncated, times rounded up.",
        "",
        tab,
        "",
        "Notes:",
        "",
        "- Synthetic takes: `buyofu.synthetic.generate(seconds, fps=120, seed=0)` written by "
        "`bvh_text` (31 joints, 96 channels, 4 decimals): "
        + "; ".join(
            f"{f[k]['path']} ({f[k]['n_frames']:,} frames)" for k in ("long", "ten") if k in f
        )
        + ".",
    ]
    if "cmu_ten" in f and "n_frames" in f["cmu_ten"]:
        lines.append(
            f"- A real take of the same length: CMU 86_01 played forwards, then backwards, and "
            f"so on to {f['cmu_ten']['n_frames']:,} frames ({f['cmu_ten']['path']}, "
            f"{f['cmu_ten']['bytes'] / 1e6:.1f} MB: its six decimals make it larger than the "
            "synthetic take; the size of the file issue 9 was measured on)."
        )
    if bv is not None:
        lines += [
            "- Motion-block rate: bytes after the `Frame Time` line / time of the numeric parse "
            f"(`_parse_motion_block`: Arrow's CSV reader, `{rd_parser(res)}` here, and the "
            "finiteness check; `np.loadtxt` for other layouts). Whole-file rate: "
            "file bytes / `read_bvh` (read, parse, forward kinematics, orientations).",
            f"- bvhio: `bvhio.readAsBvh(path)` (parse, Euler to quaternion per joint; no forward "
            f"kinematics), timed in its own process. On the long take it read the first "
            f"{bv['frames']:,} frames and the time is extrapolated linearly per frame "
            f"(x{f['long']['n_frames'] / bv['frames']:.1f}); it was not run on the whole file.",
            "- End to end: wall time of a child process that imports buyofu, reads the file and "
            "segments all five parts (`read_bvh` + `segment`); the in-process time excludes "
            "interpreter start and imports. Peak RSS: `ru_maxrss` of that child (`os.wait4`); "
            "2 GB = 2e9 bytes.",
        ]
    lines += [
        "- Whole processes: the wall time of a fresh process from start to exit (interpreter, "
        "imports, reading, the work, writing the JSON to a file), medians of "
        f"{2 if res['quick'] else 5} runs for buyofu, the peer as listed in results.json; "
        "the runs of buyofu, its variants and the baseline on a file are interleaved (one "
        "of each in turn, after one untimed warm-up run of each), then the peers' (also "
        "interleaved), so a change in the machine's load moves them alike. "
        "`buyofu segment --json FILE` segments all five parts; the peer "
        "(`bench/naive_yukawa.py`, written from the paper alone: its own line-by-line BVH "
        "parser, forward kinematics over every joint with nested lists, the Haar step by "
        "block means, procedures 1-3 in Python loops) the right hand only. The default peer "
        "runs its kinematics on every frame of the file; the 'decimated early' variant only "
        "on the 30 fps frames it analyses (the same boundaries, a stronger peer). "
        + (
            "The package's bytecode (and the baseline's) is written before the runs, as an "
            "install writes it (`compile_bytecode`); "
            if res.get("bytecode")
            else "Run with `--no-bytecode`: every buyofu process compiled the package's "
            "source (`PYTHONDONTWRITEBYTECODE=1`); "
        )
        + "the peer, a script, is compiled at every run. "
        + agreement_text(res),
    ]
    if "profile" in res:
        lines.append(
            f"- Profiles of the misses: `{res['profile']['file']}` (cProfile of `read_bvh` and "
            "`segment` on the long take)."
        )
    return "\n".join(lines) + "\n"


def rd_parser(res: dict[str, Any]) -> str:
    return ", ".join(sorted({r.get("parser", "?") for r in res["reading"].values()}))


def main() -> None:
    ap = argparse.ArgumentParser(description="Speed benchmarks of the motion core.")
    ap.add_argument("--quick", action="store_true", help="short smoke run on small files")
    ap.add_argument(
        "--bvhio-frames", type=int, default=36000, help="prefix bvhio reads of the long take"
    )
    ap.add_argument("--bvhio-cap-s", type=float, default=900.0, help="time cap of a bvhio run")
    ap.add_argument("--naive-reps", type=int, default=1, help="runs of the (slow) naive peer")
    ap.add_argument("--skip-early", action="store_true", help="skip the decimated-early peer")
    ap.add_argument(
        "--skip-hierarchy", action="store_true", help="skip bvhio.readAsHierarchy (context)"
    )
    ap.add_argument("--no-profile", action="store_true", help="do not profile misses")
    ap.add_argument(
        "--baseline",
        metavar="REV",
        help="also time `buyofu segment --json` of the core at git revision REV (before/after)",
    )
    ap.add_argument(
        "--no-bytecode",
        action="store_true",
        help="do not write the package's bytecode first (every run then compiles it when"
        " PYTHONDONTWRITEBYTECODE is set)",
    )
    ap.add_argument(
        "--whole-process-only",
        action="store_true",
        help="only the whole-process rows: buyofu segment --json vs the naive peer, start-up",
    )
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("worker_args", nargs="?", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(WORKERS[args.worker](json.loads(args.worker_args))))
        return
    res = run(args)
    tab = table(res)
    frag = fragment(res, tab)
    out_dir = OUT / "quick" if args.quick else OUT
    (out_dir / "results.json").write_text(json.dumps(res, indent=2, default=str) + "\n")
    (out_dir / "benchmarks_fragment.md").write_text(frag)
    print(tab)
    print()
    print(agreement_text(res))
    if "profile" in res:
        for name, top in res["profile"]["top"].items():
            print(f"\nTop of the {name} profile ({res['profile']['file']}):")
            print("\n".join(top))
    print(f"\nwrote {out_dir / 'results.json'} and {out_dir / 'benchmarks_fragment.md'}")


if __name__ == "__main__":
    main()
