"""Symbols at archive scale (issue 11), against real PostgreSQL, Redis, gunicorn and a
Celery worker:

1. 100,000 synthetic primitive shapes of one part in PostgreSQL; the part's similar
   index (faiss HNSW, ``symbols.similar.build_index``): build time, the process's memory
   growth while building, the stored index's size.
2. Recall of the 10 nearest: ``symbols.similar.similar`` (index candidates re-ranked by the
   exact distance) against the exact search over all 100,000 (target >= 0.95).
3. ``GET /api/primitives/{id}/similar/?k=20`` through gunicorn over loopback, one
   authenticated client, sequential requests after one warm-up per web worker: median and
   p95 (target median <= 50 ms).
4. A suggestion of 10,000 primitives of the part (ten captures' current runs) clustered
   by a real worker (``POST /api/suggestions/`` to succeeded; target <= 60 s), with the
   worker's peak resident memory.

The shapes: the layout (samples x channels, which rotations are real) of a real RAM
primitive of a synthetic take (``buyofu.synthetic``), filled with n/5 smooth random
prototypes (random walks) and members around them (smooth noise of 0.6 times a
prototype's spread), so a shape's 10 nearest cross several prototypes. The web
processes' CPU time per similar request and the machine's load average are printed
too: on a shared machine the wall-clock times include waiting for a core. Run: `make bench-symbols` (the services `make test` starts). Prints a Markdown
table and writes bench/out/symbols.json. Its own database ``buyofu_bench_symbols``.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "backend")]
from tests import processes  # noqa: E402

DB_NAME = "buyofu_bench_symbols"
DB_URL = f"postgres://postgres@127.0.0.1:5432/{DB_NAME}"
BROKER = "redis://127.0.0.1:6379/13"
PART = "RAM"


def env() -> dict[str, str]:
    e = dict(os.environ)
    e.update(
        DATABASE_URL=DB_URL,
        CELERY_BROKER_URL=BROKER,
        BUYOFU_VAR_DIR=str(REPO / "var" / "bench-symbols"),
        BUYOFU_MEDIA_ROOT=str(REPO / "var" / "bench-symbols" / "media"),
        BUYOFU_THROTTLE_USER="1000000/minute",
        BUYOFU_THROTTLE_ANON="1000000/minute",
        DJANGO_SETTINGS_MODULE="config.settings",
    )
    return e


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def tree_cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process and its children (gunicorn's workers)."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    pids = [pid]
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        pids += [int(c) for c in children]
    except OSError:
        pass
    for p in pids:
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rpartition(")")[2].split()
            total += (int(fields[11]) + int(fields[12])) / tick
        except OSError:
            continue
    return total


def rss_kib(pid: int | str = "self", field: str = "VmRSS") -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def layout() -> tuple[tuple[int, int], tuple[bool, ...]]:
    """The series shape and rotation flags of a real RAM primitive of a synthetic take."""
    from buyofu.readers import read_motion
    from buyofu.symbols import describe
    from buyofu.synthetic import bvh_text, generate

    with tempfile.NamedTemporaryFile("wb", suffix=".bvh", delete=False) as f:
        f.write(bvh_text(generate(seconds=4, fps=30, seed=1)))
    motion = read_motion(f.name)
    os.unlink(f.name)
    (shape,) = describe(motion, PART, [(10, 50)])
    return tuple(shape.series.shape), tuple(shape.has_rotation)  # type: ignore[return-value]


def smooth(rng: np.random.Generator, n: int, t: int, c: int, scale: float) -> np.ndarray:
    walk = np.cumsum(rng.normal(size=(n, t, c)), axis=1)
    walk -= walk.mean(axis=1, keepdims=True)
    return (scale * walk / np.sqrt(t)).astype(np.float32)


def windows_of(series: np.ndarray) -> np.ndarray:
    """``(n, n_windows, t, c)``: each series resampled over the core's WINDOWS (the
    pieces its partial distance compares), as ``describe`` samples a piece."""
    from buyofu.symbols.shape import WINDOWS

    t = series.shape[1]
    grid = np.linspace(0.0, 1.0, t)
    out = np.empty((len(series), len(WINDOWS), *series.shape[1:]), dtype=np.float32)
    for w, (a, b) in enumerate(WINDOWS):
        at = np.linspace(a, b, t)
        lo = np.clip(np.searchsorted(grid, at, side="right") - 1, 0, t - 2)
        frac = ((at - grid[lo]) / (grid[lo + 1] - grid[lo])).astype(np.float32)
        out[:, w] = (
            series[:, lo] * (1 - frac)[None, :, None] + series[:, lo + 1] * frac[None, :, None]
        )
    return out


def synthetic_series(
    n: int, seed: int
) -> tuple[np.ndarray, np.ndarray, tuple[bool, ...], np.ndarray]:
    """Series, their windows, the rotation layout, and relative durations
    (``PrimitiveShape.tempo``): a prototype's own and a little spread."""
    (t, c), rot = layout()
    rng = np.random.default_rng(seed)
    n_proto = max(1, n // 5)  # about five members each: the 10 nearest cross prototypes
    protos = smooth(rng, n_proto, t, c, 1.0)
    which = rng.integers(0, n_proto, size=n)
    series = protos[which] + smooth(rng, n, t, c, 0.6)
    mask = np.ones(c, dtype=bool)
    for r, has in enumerate(rot):
        if not has:
            mask[4 * r + 3] = False
    series[:, :, ~mask] = 0.0
    tempos = rng.normal(-0.3, 0.4, size=n_proto)[which] + rng.normal(0.0, 0.1, size=n)
    return series, windows_of(series), rot, tempos


def populate(n: int, per_run: int, seed: int, user: object = None) -> dict[str, object]:
    """Captures, succeeded runs, primitives and their shapes, written in bulk; the
    captures are ``user``'s (default: a new user ``bench``). Also the suite's big
    suggestion (tests/service/test_symbols_worker.py, the cancel while clustering)."""
    import uuid as uuidlib

    from django.contrib.auth import get_user_model

    from archive.models import Capture, Primitive, SegmentationRun
    from buyofu.symbols import VERSION, PrimitiveShape
    from symbols.models import Shape

    if user is None:
        user = get_user_model().objects.create_user("bench", password="bench-pass")
    series, wins, rot, tempos = synthetic_series(n, seed)
    t0 = time.perf_counter()
    n_runs = n // per_run
    captures, runs = [], []
    for i in range(n_runs):
        c = Capture(
            owner=user,
            visibility="internal",
            format="bvh",
            sha256=f"{i:064x}",
            original_name=f"bench{i}.bvh",
            size_bytes=1,
            fps=30.0,
            n_frames=per_run * 40,
            duration_s=per_run * 40 / 30,
            units="cm",
            n_points=31,
            title=f"Bench take {i}",
        )
        captures.append(c)
        runs.append(
            SegmentationRun(
                capture=c,
                method="yukawa2004",
                algorithm_version="bench",
                status="succeeded",
                parts=[PART],
            )
        )
    Capture.objects.bulk_create(captures)
    SegmentationRun.objects.bulk_create(runs)
    k = 0
    for run in runs:
        prims, shapes = [], []
        for j in range(per_run):
            p = Primitive(
                id=uuidlib.uuid4(),
                run=run,
                capture=run.capture,
                part=PART,
                index=j,
                start_frame=40 * j,
                end_frame=40 * j + 40,
                start_s=40 * j / 30,
                end_s=(40 * j + 40) / 30,
                duration_s=40 / 30,
            )
            s = PrimitiveShape(
                PART,
                p.start_frame,
                p.end_frame,
                30.0,
                series[k],
                rot,
                1.33,
                1.0,
                windows=wins[k],
                tempo=float(tempos[k]),
            )
            prims.append(p)
            shapes.append(
                Shape(
                    primitive=p,
                    part=PART,
                    version=VERSION,
                    data=s.to_bytes(),
                    vector=np.ascontiguousarray(s.vector, dtype="<f4").tobytes(),
                    windows=np.ascontiguousarray(s.window_vectors, dtype="<f4").tobytes(),
                )
            )
            k += 1
        Primitive.objects.bulk_create(prims, batch_size=2000)
        Shape.objects.bulk_create(shapes, batch_size=2000)
    return {
        "n": n,
        "n_captures": n_runs,
        "layout": list(series.shape[1:]),
        "dim": int(series.shape[1] * series.shape[2]),
        "populate_s": round(time.perf_counter() - t0, 1),
        "series": series,
        "wins": wins,
        "tempos": tempos,
        "rot": rot,
        "user": user,
        "runs": runs,
    }


def exact_distances(series: np.ndarray, wins: np.ndarray, tempos: np.ndarray, q: int) -> np.ndarray:
    """The core's exact distance of similar lists (``buyofu.symbols.similar_distance``:
    the partial distance, the least of whole to whole, and ``PENALTY`` times whole to a
    piece of the other or a piece to the other whole, RMS over samples, here all shapes
    with the same channels; and ``TEMPO_WEIGHT`` times the difference of the relative
    durations, in quadrature) from shape ``q`` to every shape, vectorised."""
    from buyofu.symbols.similar import PENALTY, TEMPO_WEIGHT

    t = series.shape[1]
    flat = series.reshape(len(series), -1)
    wflat = wins.reshape(len(wins), wins.shape[1], -1)
    whole = ((flat - flat[q]) ** 2).sum(axis=1)
    to_piece = ((wflat - flat[q][None, None, :]) ** 2).sum(axis=2).min(axis=1)
    from_piece = np.min([((flat - w) ** 2).sum(axis=1) for w in wflat[q]], axis=0)
    d = np.minimum(np.sqrt(whole / t), PENALTY * np.sqrt(np.minimum(to_piece, from_piece) / t))
    d = np.hypot(d, TEMPO_WEIGHT * np.abs(tempos - tempos[q]))
    d[q] = np.inf
    return d


def check_exact_formula(
    series: np.ndarray, wins: np.ndarray, tempos: np.ndarray, rot: tuple[bool, ...]
) -> float:
    """The largest difference between ``exact_distances`` and the core's distance."""
    from buyofu.symbols import PrimitiveShape, similar_distance

    rng = np.random.default_rng(0)
    worst = 0.0
    for i in rng.integers(0, len(series), size=20):
        d = exact_distances(series, wins, tempos, int(i))
        a = PrimitiveShape(
            PART, 0, 1, 30.0, series[i], rot, 1.0, 1.0, windows=wins[i], tempo=float(tempos[i])
        )
        for j in rng.integers(0, len(series), size=10):
            if j == i:
                continue
            b = PrimitiveShape(
                PART, 0, 1, 30.0, series[j], rot, 1.0, 1.0, windows=wins[j], tempo=float(tempos[j])
            )
            worst = max(worst, abs(float(d[j]) - similar_distance(a, b)))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--per-run", type=int, default=1000)
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--cluster-n", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args()

    os.environ.update(env())
    subprocess.run(
        ["dropdb", "-h", "127.0.0.1", "-U", "postgres", "--if-exists", DB_NAME], check=True
    )
    subprocess.run(["createdb", "-h", "127.0.0.1", "-U", "postgres", DB_NAME], check=True)
    import django

    django.setup()
    from django.core.management import call_command

    call_command("migrate", verbosity=0)
    from archive.models import Primitive
    from symbols import similar
    from symbols.models import SimilarIndex

    out: dict[str, object] = {}
    world = populate(args.n, args.per_run, args.seed)
    series, wins, rot = world.pop("series"), world.pop("wins"), world.pop("rot")
    tempos = world.pop("tempos")
    user, runs = world.pop("user"), world.pop("runs")
    out.update(world)
    from django.db import connection

    with connection.cursor() as cur:  # as autovacuum would after such a load
        cur.execute("ANALYZE")
    out["exact_formula_max_error"] = check_exact_formula(series, wins, tempos, rot)  # type: ignore[arg-type]

    # 1. build
    rss0 = rss_kib()
    t0 = time.perf_counter()
    similar.build_index(PART)
    out["index_build_s"] = round(time.perf_counter() - t0, 2)
    out["index_build_rss_growth_mib"] = round((rss_kib() - rss0) / 1024, 1)
    row = SimilarIndex.objects.get(part=PART)
    out["index_faiss_build_s"] = round(row.timings["build_s"], 2)
    out["index_stored_mib"] = round(len(bytes(row.blob)) / 2**20, 1)
    out["index_items"] = row.n_items
    out["index_entries"] = row.timings["entries"]

    # 2. recall of the 10 nearest against the exact search
    # populate wrote them run by run in order: primitive j of run i is series[i * per_run + j]
    runs_order = {r.pk: i for i, r in enumerate(runs)}
    pos = {}
    for pk, run_id, index in Primitive.objects.filter(part=PART).values_list(
        "pk", "run_id", "index"
    ):
        pos[pk] = runs_order[run_id] * args.per_run + index
    by_pos = {v: k for k, v in pos.items()}
    rng = np.random.default_rng(args.seed + 1)
    queries = rng.choice(len(pos), size=args.queries, replace=False)
    hits, t_service, cpu_service = 0, [], []
    for q in queries:
        d = exact_distances(series, wins, tempos, int(q))  # type: ignore[arg-type]
        truth = {by_pos[int(i)] for i in np.argsort(d, kind="stable")[:10]}
        prim = Primitive.objects.select_related("run", "capture").get(pk=by_pos[int(q)])
        t1, c1 = time.perf_counter(), time.process_time()
        got = similar.similar(user, prim, 10)
        t_service.append(time.perf_counter() - t1)
        cpu_service.append(time.process_time() - c1)
        hits += len(truth & {p.pk for p, _ in got})
    out["recall_at_10"] = round(hits / (10 * len(queries)), 4)
    out["service_similar_median_ms"] = round(1000 * statistics.median(t_service), 1)
    out["service_similar_cpu_median_ms"] = round(1000 * statistics.median(cpu_service), 1)

    # 3. through gunicorn
    log_dir = REPO / "var" / "bench-symbols"
    log_dir.mkdir(parents=True, exist_ok=True)
    from rest_framework.authtoken.models import Token

    token = Token.objects.get_or_create(user=user)[0].key
    port = free_port()
    web = subprocess.Popen(
        processes.gunicorn_command(port, "--error-logfile", str(log_dir / "gunicorn.log")),
        cwd=REPO,
        env=env(),
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                http.client.HTTPConnection("127.0.0.1", port, timeout=2).request("GET", "/api/")
                break
            except OSError:
                assert time.monotonic() < deadline, "gunicorn did not start"
                time.sleep(0.3)
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        headers = {"Authorization": f"Token {token}"}

        def get(pk: object) -> tuple[int, float]:
            t1 = time.perf_counter()
            conn.request("GET", f"/api/primitives/{pk}/similar/?k=20", headers=headers)
            r = conn.getresponse()
            body = r.read()
            dt = time.perf_counter() - t1
            assert r.status == 200, (r.status, body[:300])
            return r.status, dt

        for q in queries[:4]:  # each web worker loads the index once
            get(by_pos[int(q)])
        cpu0 = tree_cpu_s(web.pid)
        times = [get(by_pos[int(q)])[1] for q in queries]
        out["api_similar_web_cpu_ms_per_request"] = round(
            1000 * (tree_cpu_s(web.pid) - cpu0) / len(queries), 1
        )
        out["api_similar_median_ms"] = round(1000 * statistics.median(times), 1)
        out["api_similar_p95_ms"] = round(1000 * float(np.percentile(times, 95)), 1)

        # 4. a suggestion of cluster_n primitives in a real worker
        n_caps = args.cluster_n // args.per_run
        captures = [str(r.capture_id) for r in runs[:n_caps]]
        wlog = log_dir / "worker.log"
        worker = processes.start_worker(env(), wlog)
        try:
            base = rss_kib(worker.pid)
            body = json.dumps({"part": PART, "captures": captures})
            t1 = time.perf_counter()
            conn.request(
                "POST",
                "/api/suggestions/",
                body=body,
                headers={**headers, "Content-Type": "application/json"},
            )
            r = conn.getresponse()
            created = json.loads(r.read())
            assert r.status == 202, created
            while True:
                conn.request("GET", f"/api/suggestions/{created['id']}/", headers=headers)
                resp = conn.getresponse()
                s = json.loads(resp.read())
                if s["status"] in ("succeeded", "failed", "canceled"):
                    break
                time.sleep(0.5)
            out["suggest_wall_s"] = round(time.perf_counter() - t1, 1)
            assert s["status"] == "succeeded", s["error"]
            out["suggest_worker_cluster_s"] = round(s["timings"]["cluster_s"], 1)
            out["suggest_worker_total_s"] = round(s["timings"]["total_s"], 1)
            out["suggest_n_primitives"] = s["result"]["n_primitives"]
            out["suggest_n_symbols"] = s["result"]["n_symbols"]
            out["suggest_method"] = s["method"]
            out["worker_rss_before_mib"] = round(base / 1024, 1)
            out["worker_peak_rss_mib"] = round(rss_kib(worker.pid, "VmHWM") / 1024, 1)
        finally:
            processes.stop(worker)
    finally:
        processes.stop(web)

    out["load_average_1_5_15"] = [round(x, 1) for x in os.getloadavg()]
    out["cpus"] = os.cpu_count()
    (REPO / "bench" / "out").mkdir(exist_ok=True)
    (REPO / "bench" / "out" / "symbols.json").write_text(json.dumps(out, indent=2))
    print("| measure | value |\n| --- | --- |")
    for key, value in out.items():
        print(f"| {key} | {value} |")


if __name__ == "__main__":
    main()
