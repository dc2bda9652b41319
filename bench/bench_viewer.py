"""Front-end speed benchmark of the capture page (a benchmark, not a timed test).

Targets (results in docs/benchmarks.md): a 10-minute 120 fps capture (72,000 frames,
31 joints) is ready to play <= 3 s after the page opens on localhost, and plays at
>= 50 frames per second in headless Chromium at 1280 x 720 with its software WebGL
(requestAnimationFrame timing); the motion payload is binary, at most 4 bytes per
channel per frame before compression.

How:

1. The take: buyofu.synthetic.generate(seconds=600, fps=120, seed=0) as BVH, cached in
   bench/out/ under the same name bench_core.py uses (keyed by a hash of synthetic.py).
2. A fresh SQLite database and media folder in a temporary BUYOFU_VAR_DIR, migrated; a
   child process creates a user and the capture with archive.ingest.create_capture and
   makes its first run succeed with archive.execution's claim_run + execute_run (no worker needed;
   the queued message stays unread in the temporary filesystem broker).
3. gunicorn (default, 2 sync workers as on this 2-core machine) or `manage.py runserver
   --noreload` on a free 127.0.0.1 port, warmed up by two page loads that are not
   counted (a cold worker's first request is server start-up). Traffic: 127.0.0.1 only.
4. Debian's /usr/bin/chromium through Playwright's sync API, the e2e tests' flags
   (software WebGL: SwiftShader through ANGLE), viewport 1280 x 720. Each repeat has a
   fresh browser context (cold HTTP cache, signed in through a POST of the login form
   from the context's request client, which shares the cookies but not the cache) and a
   fresh page. bench/viewer_probe.js is installed as an init script: it wraps the hub's
   set() (read-only timing, no change to the front end).

Figures (medians of --repeats, each on a fresh page):

(a) ready to play: performance.now() (ms since navigation start) at the second
    requestAnimationFrame callback after hub.set("motion", ...) returned, i.e. the motion
    is fetched and decoded, the viewer has built its buffers and drawn frame 0, that
    frame has been presented, and Play plays. Also recorded: the page's own data-ready
    (motion + runs + curves) and a breakdown (HTML, modules, capture JSON, motion bytes,
    decode, scene build).
(b) playback: after data-ready and a settle, Play is clicked; after a warm-up, the page
    collects requestAnimationFrame timestamps for --play-seconds. fps = (n - 1) / (last
    - first). Also: new poses shown per second (rAF callbacks at which hub.state.frame
    differs from the previous callback's), the displayed frame index's advance (capture
    frames per second; real time is the capture's fps), and the skeleton redraws (calls
    of hub.set("frame")) per second with their mean cost.
(c) payload: the motion response's Resource Timing (decodedBodySize, encodedBodySize)
    and headers, against frames x (points x 3) x 4 bytes.

When a target is missed (or with --profile), an extra repeat, not counted, profiles where
the time goes: the renderer's CPU profile over the load and the playback (DevTools
Protocol), a Chrome trace of a playback (main-thread events), and a what-if ladder of
playbacks with parts of the page switched off in that page only (diagnostic):
bench/out/viewer_profile.txt and "profile" in viewer.json.

Prints a Markdown table and writes bench/out/viewer.json and bench/out/viewer_fragment.md
(--quick: a 60-second take, bench/out/quick/). Numbers are printed truncated towards the
unfavourable side (never rounded into a pass); the PASS/MISS uses the unrounded values.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from tests import processes  # noqa: E402  the browser tests' Chromium and process helpers

sys.path.insert(0, str(REPO / "bench"))
from bench_core import synthetic_path  # noqa: E402  the same cached take as the core benchmark

CHROMIUM_ARGS = processes.CHROMIUM_ARGS
stop = processes.stop
CHROMIUM = str(processes.CHROMIUM)
BACKEND = REPO / "backend"
OUT = REPO / "bench" / "out"
PROBE = REPO / "bench" / "viewer_probe.js"
STATIC = BACKEND / "web" / "static" / "web"
VIEWPORT = {"width": 1280, "height": 720}
FPS = 120
USER, PASSWORD = "bench-viewer", "bench-viewer-pass-1"

READY_TARGET_S = 3.0
FPS_TARGET = 50.0
BYTES_PER_CHANNEL_TARGET = 4.0

PLAYBACK_JS = """async ({seconds, warmup}) => {
  const hub = window.buyofu.hub, B = window.__bench;
  const play = document.getElementById('play');
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  if (!hub.state.playing) play.click();
  await sleep(warmup * 1000);
  const ts = [], frames = [];
  let on = true;
  const loop = (t) => { ts.push(t); frames.push(hub.state.frame); if (on) requestAnimationFrame(loop); };
  const sets0 = B.frameSets, ms0 = B.frameSetMs, lt0 = B.longTasks.length;
  B.frameSetMaxMs = 0;
  const t0 = performance.now(), f0 = hub.state.frame;
  requestAnimationFrame(loop);
  await sleep(seconds * 1000);
  on = false;
  const t1 = performance.now(), f1 = hub.state.frame, playing = hub.state.playing;
  if (hub.state.playing) play.click();
  return {
    ts, frames, t0, t1, f0, f1, playingAtEnd: playing, speed: hub.state.speed,
    frameSets: B.frameSets - sets0, frameSetMs: B.frameSetMs - ms0,
    frameSetMaxMs: B.frameSetMaxMs, longTasks: B.longTasks.slice(lt0),
  };
}"""

LOAD_JS = """() => {
  const B = window.__bench;
  const nav = performance.getEntriesByType('navigation')[0];
  const res = performance.getEntriesByType('resource').map((e) => ({
    name: new URL(e.name).pathname, start: e.startTime, requestStart: e.requestStart,
    responseStart: e.responseStart, end: e.responseEnd, transfer: e.transferSize,
    encoded: e.encodedBodySize, decoded: e.decodedBodySize,
  }));
  const canvas = document.querySelector('#viewport canvas');
  let gl = null, renderer = '', vendor = '';
  if (canvas) {
    gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
    const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
    if (ext) {
      renderer = gl.getParameter(ext.UNMASKED_RENDERER_WEBGL);
      vendor = gl.getParameter(ext.UNMASKED_VENDOR_WEBGL);
    }
  }
  const m = window.buyofu && window.buyofu.hub.state.motion;
  return {
    t: B.t, motionBytes: B.motionBytes, longTasks: B.longTasks,
    nav: nav && {responseEnd: nav.responseEnd, domInteractive: nav.domInteractive,
                 domContentLoaded: nav.domContentLoadedEventEnd, load: nav.loadEventEnd},
    resources: res,
    canvas: canvas && {width: canvas.width, height: canvas.height},
    webgl: {renderer, vendor},
    motion: m && {nFrames: m.nFrames, nPoints: m.nPoints, fps: m.fps},
    dpr: window.devicePixelRatio,
  };
}"""

# dark pixels of the canvas (bones and joints; the grid is lighter), as the e2e test
INK_JS = """() => {
  const src = document.querySelector('#viewport canvas');
  const w = 320, h = 180, c = document.createElement('canvas'); c.width = w; c.height = h;
  const g = c.getContext('2d'); g.drawImage(src, 0, 0, w, h);
  const d = g.getImageData(0, 0, w, h).data; let ink = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] < 380) ink += 1;
  return ink;
}"""


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------
# Setup child: runs in the temporary database's environment (Django is never imported
# in the parent, whose Playwright event loop would trip Django's async-safety check)


def setup_child(spec: dict[str, Any]) -> None:
    sys.path[:0] = [str(BACKEND), str(REPO)]
    os.environ.setdefault("DJANGO_SETTINGS_MODULE", "config.settings")
    import django

    django.setup()
    from django.contrib.auth import get_user_model

    from archive.execution import claim_run, execute_run
    from archive.ingest import create_capture
    from archive.models import SegmentationRun

    user = get_user_model().objects.create_user(USER, password=PASSWORD)
    path = Path(spec["path"])
    t0 = time.perf_counter()
    with open(path, "rb") as f:
        capture, run = create_capture(
            user,
            f,
            path.name,
            metadata={"title": f"Viewer benchmark {path.stem}", "visibility": "private"},
        )
    t1 = time.perf_counter()
    if not claim_run(str(run.id), "bench-viewer"):
        raise SystemExit("could not claim the first run")
    status = execute_run(str(run.id), "bench-viewer")
    t2 = time.perf_counter()
    run = SegmentationRun.objects.get(pk=run.id)
    print(
        json.dumps(
            {
                "capture_id": str(capture.id),
                "run_id": str(run.id),
                "run_status": status,
                "n_frames": capture.n_frames,
                "n_points": capture.n_points,
                "n_joints": sum(1 for e in capture.skeleton["end_sites"] if not e)
                if capture.skeleton.get("end_sites")
                else capture.n_points,
                "fps": capture.fps,
                "create_capture_s": t1 - t0,
                "execute_run_s": t2 - t1,
            }
        )
    )


# ---------------------------------------------------------------------------
# The take, the database, the server


def ensure_take(seconds: int) -> tuple[Path, dict[str, Any]]:
    path = synthetic_path(seconds)
    info: dict[str, Any] = {"path": str(path.relative_to(REPO)), "seconds": seconds, "fps": FPS}
    if path.exists():
        info["cached"] = True
        return path, info
    log(f"generating {path.name} ({seconds} s at {FPS} fps; cached for later runs) ...")
    sys.path.insert(0, str(BACKEND))
    from buyofu.synthetic import bvh_text, generate

    t0 = time.perf_counter()
    data = bvh_text(generate(seconds=seconds, fps=FPS, seed=0))
    OUT.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".bvh.part")
    tmp.write_bytes(data)
    tmp.replace(path)
    info.update(cached=False, generate_s=time.perf_counter() - t0)
    return path, info


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bench_env(var: Path) -> dict[str, str]:
    e = dict(os.environ)
    for k in ("DJANGO_DEBUG", "CELERY_BROKER_URL", "DJANGO_SETTINGS_MODULE"):
        e.pop(k, None)
    e.update(
        DATABASE_URL=f"sqlite:///{var / 'buyofu.sqlite3'}",
        BUYOFU_VAR_DIR=str(var),
        BUYOFU_MEDIA_ROOT=str(var / "media"),
        DJANGO_SETTINGS_MODULE="config.settings",
    )
    return e


def start_server(kind: str, port: int, env: dict[str, str], logfile: Path) -> subprocess.Popen:
    if kind == "gunicorn":
        cmd = [str(Path(sys.executable).with_name("gunicorn")), "config.wsgi", "--chdir"]
        cmd += [str(BACKEND), "-b", f"127.0.0.1:{port}", "-w", "2", "--timeout", "120"]
    else:
        cmd = [sys.executable, "manage.py", "runserver", f"127.0.0.1:{port}", "--noreload"]
    with open(logfile, "wb") as out:
        proc = subprocess.Popen(
            cmd, cwd=REPO, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            with urllib.request.urlopen(url + "/accounts/login/", timeout=2):
                return proc
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                stop(proc)
                raise RuntimeError(f"server did not start: {logfile.read_text()[-2000:]}") from None
            time.sleep(0.2)


# ---------------------------------------------------------------------------
# Machine load


def cpu_busy(seconds: float = 1.0) -> float:
    """Busy cores over `seconds` (from /proc/stat)."""

    def sample() -> tuple[int, int]:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        idle = v[3] + (v[4] if len(v) > 4 else 0)
        return sum(v), idle

    t0, i0 = sample()
    time.sleep(seconds)
    t1, i1 = sample()
    total = t1 - t0
    return (os.cpu_count() or 1) * (1 - (i1 - i0) / total) if total else 0.0


def wait_for_load(max_load: float, max_wait_s: float) -> dict[str, Any]:
    t0 = time.monotonic()
    load = os.getloadavg()[0]
    while load > max_load and time.monotonic() - t0 < max_wait_s:
        log(f"load average {load:.2f} > {max_load}: waiting (another benchmark?) ...")
        time.sleep(15)
        load = os.getloadavg()[0]
    return {
        "load_1min": load,
        "waited_s": time.monotonic() - t0,
        "gave_up": load > max_load,
    }


def wait_quiet(max_busy: float, max_wait_s: float) -> float:
    """Wait (bounded) until the machine is nearly idle; returns the last busy-core reading."""
    t0 = time.monotonic()
    busy = cpu_busy()
    while busy > max_busy and time.monotonic() - t0 < max_wait_s:
        busy = cpu_busy()
    return busy


# ---------------------------------------------------------------------------
# The browser


def sign_in(ctx: Any, base: str) -> None:
    """POST the login form from the context's request client: session cookie, cold cache."""
    r = ctx.request.get(f"{base}/accounts/login/")
    assert r.ok, r.status
    token = next(c["value"] for c in ctx.cookies() if c["name"] == "csrftoken")
    r = ctx.request.post(
        f"{base}/accounts/login/",
        form={"username": USER, "password": PASSWORD, "csrfmiddlewaretoken": token, "next": "/"},
        headers={"Referer": f"{base}/accounts/login/"},
        max_redirects=0,
    )
    assert r.status == 302, (r.status, r.text()[:500])
    assert any(c["name"] == "sessionid" for c in ctx.cookies()), "no session cookie"


def motion_resource(load: dict[str, Any], capture_id: str) -> dict[str, Any]:
    path = f"/api/captures/{capture_id}/motion/"
    return next(r for r in load["resources"] if r["name"] == path)


def breakdown(load: dict[str, Any], capture_id: str) -> dict[str, float]:
    """Where the time to ready goes (ms since navigation start, and spans)."""
    t = load["t"]
    res = {r["name"]: r for r in load["resources"]}
    mot = motion_resource(load, capture_id)
    three = next((r for n, r in res.items() if n.endswith("/three.module.js")), None)
    plotly = next((r for n, r in res.items() if n.endswith("/plotly.min.js")), None)
    page_js = next((r for n, r in res.items() if n.endswith("/pages/capture.js")), None)
    cap = res.get(f"/api/captures/{capture_id}/")
    runs = next(
        (r for n, r in res.items() if n.endswith(f"/api/captures/{capture_id}/runs/")), None
    )
    out = {
        "html_response_end_ms": load["nav"]["responseEnd"],
        "plotly_js_response_end_ms": plotly["end"] if plotly else math.nan,
        "capture_page_js_response_end_ms": page_js["end"] if page_js else math.nan,
        "dom_content_loaded_ms": load["nav"]["domContentLoaded"],
        "three_module_end_ms": three["end"] if three else math.nan,
        "capture_json_end_ms": cap["end"] if cap else math.nan,
        "capture_set_ms": t.get("captureSet", math.nan),
        "motion_request_start_ms": mot["start"],
        "motion_first_byte_ms": mot["responseStart"],
        "motion_response_end_ms": mot["end"],
        "motion_download_ms": mot["end"] - mot["responseStart"],
        "motion_body_in_hand_ms": t.get("motionBody", math.nan),
        "runs_list_end_ms": runs["end"] if runs else math.nan,
        "motion_set_start_ms": t["motionSetStart"],
        "decode_ms": t["motionSetStart"] - t.get("motionBody", math.nan),
        "scene_build_first_draw_ms": t["motionSet"] - t["motionSetStart"],
        "motion_set_ms": t["motionSet"],
        "first_raf_ms": t["firstRaf"],
        "second_raf_ms": t["secondRaf"],
        "data_ready_ms": t.get("dataReady", math.nan),
    }
    return out


def playback_stats(pb: dict[str, Any], fps: float) -> dict[str, Any]:
    ts, frames = pb["ts"], pb["frames"]
    dts = [b - a for a, b in zip(ts, ts[1:], strict=False)]
    span_s = (ts[-1] - ts[0]) / 1000 if len(ts) > 1 else math.nan
    new_poses = sum(1 for a, b in zip(frames, frames[1:], strict=False) if a != b)
    wall_s = (pb["t1"] - pb["t0"]) / 1000
    q = statistics.quantiles(dts, n=100) if len(dts) >= 2 else [math.nan] * 99
    return {
        "raf_callbacks": len(ts),
        "raf_span_s": span_s,
        "raf_fps": (len(ts) - 1) / span_s if span_s else math.nan,
        "raf_interval_median_ms": statistics.median(dts) if dts else math.nan,
        "raf_interval_p95_ms": q[94],
        "raf_interval_max_ms": max(dts) if dts else math.nan,
        "raf_intervals_over_25ms": sum(1 for d in dts if d > 25),
        "new_poses_per_s": new_poses / span_s if span_s else math.nan,
        "frame_index_advance_per_s": (frames[-1] - frames[0]) / span_s if span_s else math.nan,
        "capture_fps": fps,
        "speed": pb["speed"],
        "skeleton_redraws_per_s": pb["frameSets"] / wall_s,
        "redraw_mean_ms": pb["frameSetMs"] / pb["frameSets"] if pb["frameSets"] else math.nan,
        "redraw_max_ms": pb["frameSetMaxMs"],
        "long_tasks": pb["longTasks"],
        "playing_at_end": pb["playingAtEnd"],
    }


def warm_up(browser: Any, base: str, capture_id: str) -> float:
    """Two page loads to data-ready, not counted: the server's workers import their views,
    open the database and read the motion file once (a cold worker's first request is a
    server start-up cost, not the page's)."""
    t0 = time.perf_counter()
    ctx = browser.new_context(viewport=VIEWPORT)
    try:
        sign_in(ctx, base)
        for _ in range(2):
            page = ctx.new_page()
            page.goto(f"{base}/captures/{capture_id}/")
            page.wait_for_selector("#capture[data-ready=true]", state="attached", timeout=300_000)
            page.close()
    finally:
        ctx.close()
    return time.perf_counter() - t0


def one_repeat(
    browser: Any, base: str, capture_id: str, args: argparse.Namespace, probe: str
) -> dict[str, Any]:
    ctx = browser.new_context(viewport=VIEWPORT)
    try:
        sign_in(ctx, base)
        ctx.add_init_script(probe)
        page = ctx.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        headers: dict[str, str] = {}
        page.on(
            "response",
            lambda r: (
                headers.update(r.headers) if r.url.endswith(f"/{capture_id}/motion/") else None
            ),
        )
        t_goto = time.perf_counter()
        page.goto(f"{base}/captures/{capture_id}/", wait_until="commit")
        page.wait_for_function(
            "window.__bench && window.__bench.t.secondRaf !== undefined", timeout=120_000
        )
        wall_ready = time.perf_counter() - t_goto
        page.wait_for_selector("#capture[data-ready=true]", state="attached", timeout=300_000)
        ink = page.evaluate(INK_JS)
        page.wait_for_timeout(int(args.settle * 1000))
        pb = page.evaluate(PLAYBACK_JS, {"seconds": args.play_seconds, "warmup": args.warmup})
        load = page.evaluate(LOAD_JS)
        if errors:
            raise RuntimeError(f"page errors: {errors}")
        return {
            "ready_ms": load["t"]["secondRaf"],
            "wall_goto_to_ready_s": wall_ready,
            "breakdown": breakdown(load, capture_id),
            "load_long_tasks": [x for x in load["longTasks"] if x[0] < load["t"]["secondRaf"]],
            "playback": playback_stats(pb, load["motion"]["fps"]),
            "motion_resource": motion_resource(load, capture_id),
            "motion_headers": {
                k: v
                for k, v in headers.items()
                if k in ("content-type", "content-length", "content-encoding", "cache-control")
                or k.startswith("x-buyofu")
            },
            "motion_bytes_in_page": load["motionBytes"],
            "canvas": load["canvas"],
            "dpr": load["dpr"],
            "webgl": load["webgl"],
            "skeleton_ink_at_ready": ink,
            "motion": load["motion"],
        }
    finally:
        ctx.close()


# ---------------------------------------------------------------------------
# Profile (an extra repeat, not counted in the figures): the renderer's CPU profile over
# the load and over the playback window, through the Chrome DevTools Protocol


def profile_summary(prof: dict[str, Any], top: int = 18) -> dict[str, Any]:
    """Self and inclusive time per function, and self time per script, in ms."""
    nodes = {n["id"]: n for n in prof["nodes"]}
    parent: dict[int, int] = {}
    for n in prof["nodes"]:
        for c in n.get("children", []):
            parent[c] = n["id"]

    def key(n: dict[str, Any]) -> str:
        cf = n["callFrame"]
        fn = cf["functionName"] or "(anonymous)"
        url = cf["url"].rsplit("/", 1)[-1]
        return f"{fn} {url}:{cf['lineNumber'] + 1}" if url else fn

    def script(n: dict[str, Any]) -> str:
        url = n["callFrame"]["url"]
        return url.split("/static/web/", 1)[-1] if url else n["callFrame"]["functionName"]

    samples, deltas = prof.get("samples", []), prof.get("timeDeltas", [])
    self_t: dict[str, float] = {}
    incl: dict[str, float] = {}
    by_script: dict[str, float] = {}
    total = 0.0
    for i, sid in enumerate(samples):
        dt = (deltas[i + 1] if i + 1 < len(deltas) else 0) / 1000  # µs -> ms
        total += dt
        n = nodes[sid]
        self_t[key(n)] = self_t.get(key(n), 0.0) + dt
        by_script[script(n)] = by_script.get(script(n), 0.0) + dt
        seen = set()
        cur: int | None = sid
        while cur is not None:
            k = key(nodes[cur])
            if k not in seen:
                seen.add(k)
                incl[k] = incl.get(k, 0.0) + dt
            cur = parent.get(cur)

    def best(d: dict[str, float]) -> list[tuple[str, float]]:
        return sorted(d.items(), key=lambda kv: -kv[1])[:top]

    return {
        "total_ms": total,
        "self_ms": best(self_t),
        "inclusive_ms": [kv for kv in best(incl) if kv[0] not in ("(root)",)],
        "script_self_ms": best(by_script),
    }


def profile_run(
    browser: Any, base: str, capture_id: str, args: argparse.Namespace, probe: str
) -> dict[str, Any]:
    ctx = browser.new_context(viewport=VIEWPORT)
    try:
        sign_in(ctx, base)
        ctx.add_init_script(probe)
        page = ctx.new_page()
        cdp = ctx.new_cdp_session(page)
        cdp.send("Profiler.enable")
        cdp.send("Profiler.setSamplingInterval", {"interval": 250})
        cdp.send("Profiler.start")
        page.goto(f"{base}/captures/{capture_id}/", wait_until="commit")
        page.wait_for_function(
            "window.__bench && window.__bench.t.secondRaf !== undefined", timeout=120_000
        )
        load_prof = cdp.send("Profiler.stop")["profile"]
        page.wait_for_selector("#capture[data-ready=true]", state="attached", timeout=300_000)
        page.wait_for_timeout(int(args.settle * 1000))
        cdp.send("Profiler.start")
        pb = page.evaluate(PLAYBACK_JS, {"seconds": args.play_seconds, "warmup": args.warmup})
        play_prof = cdp.send("Profiler.stop")["profile"]
        load = page.evaluate(LOAD_JS)
        trace_main = trace_playback(browser, page, args)
        page.wait_for_timeout(int(args.settle * 1000))
        ladder = what_if_ladder(page, args, load["motion"]["fps"])
        return {
            "note": "an extra repeat under the CPU profiler and the tracer (not counted in the figures)",
            "ready_ms": load["t"]["secondRaf"],
            "breakdown": breakdown(load, capture_id),
            "load_long_tasks": [x for x in load["longTasks"] if x[0] < load["t"]["secondRaf"]],
            "load_profile": profile_summary(load_prof),
            "playback": playback_stats(pb, load["motion"]["fps"]),
            "playback_profile": profile_summary(play_prof),
            "playback_trace_main_thread_ms": trace_main,
            "what_if": ladder,
        }
    finally:
        ctx.close()


# cumulative diagnostic changes for the what-if ladder (profiled page only)
WHAT_IF = [
    (
        "the viewer's WebGL canvas display:none (no compositing of the 3-D view)",
        "() => { document.querySelector('#viewport canvas').style.display = 'none'; }",
    ),
    (
        "and the curves display:none",
        "() => { document.getElementById('plots').style.display = 'none'; }",
    ),
    (
        "and the side panels and the ruler display:none",
        "() => { document.querySelector('.side').style.display = 'none';"
        " document.getElementById('ruler').style.display = 'none'; }",
    ),
    (
        "Plotly.relayout a no-op (plots.js moveCursor redraws nothing)",
        "() => { window.Plotly.relayout = () => Promise.resolve(); }",
    ),
    (
        "and the lanes' cursors display:none",
        "() => { const s = document.createElement('style');"
        " s.textContent = '.lane .cursor { display: none }'; document.head.appendChild(s); }",
    ),
    (
        "and the lanes display:none",
        "() => { document.getElementById('lanes').style.display = 'none'; }",
    ),
]


def what_if_ladder(page: Any, args: argparse.Namespace, fps: float) -> list[dict[str, Any]]:
    out = []
    for change, js in WHAT_IF:
        page.evaluate(js)
        page.wait_for_timeout(int(args.settle * 1000))
        pb = page.evaluate(PLAYBACK_JS, {"seconds": args.play_seconds, "warmup": args.warmup})
        out.append({"change": change, "playback": playback_stats(pb, fps)})
    return out


def trace_playback(browser: Any, page: Any, args: argparse.Namespace) -> list[list[Any]]:
    """Chrome trace of one playback: the renderer main thread's events by total time."""
    page.wait_for_timeout(int(args.settle * 1000))
    browser.start_tracing(page=page, categories=["devtools.timeline"])
    page.evaluate(PLAYBACK_JS, {"seconds": args.play_seconds, "warmup": args.warmup})
    events = json.loads(browser.stop_tracing())["traceEvents"]
    main = {
        (e["pid"], e["tid"])
        for e in events
        if e.get("ph") == "M"
        and e.get("name") == "thread_name"
        and e["args"].get("name") == "CrRendererMain"
    }
    total: dict[str, float] = {}
    count: dict[str, int] = {}
    for e in events:
        if e.get("ph") == "X" and "dur" in e and (e["pid"], e["tid"]) in main:
            total[e["name"]] = total.get(e["name"], 0.0) + e["dur"] / 1000
            count[e["name"]] = count.get(e["name"], 0) + 1
    top = sorted(total.items(), key=lambda kv: -kv[1])[:25]
    return [[name, ms, count[name]] for name, ms in top]


def profile_text(p: dict[str, Any]) -> str:
    out = [f"# {p['note']}", ""]
    pb = p["playback"]
    out.append(
        f"ready {p['ready_ms']:.1f} ms; playback rAF {pb['raf_fps']:.1f} fps,"
        f" new poses {pb['new_poses_per_s']:.1f}/s, skeleton redraws"
        f" {pb['skeleton_redraws_per_s']:.1f}/s at {pb['redraw_mean_ms']:.2f} ms each"
    )
    out.append("what-if (diagnostic changes in the profiled page only, cumulative):")
    for w in p["what_if"]:
        st = w["playback"]
        out.append(
            f"  {w['change']}: rAF {st['raf_fps']:.1f} fps, new poses {st['new_poses_per_s']:.1f}/s,"
            f" index {st['frame_index_advance_per_s']:.1f} frames/s, {len(st['long_tasks'])} long tasks"
        )
    lt = pb["long_tasks"]
    if lt:
        durs = [d for _, d in lt]
        out.append(
            f"long tasks while playing: {len(lt)}, {sum(durs):.0f} ms in all, median"
            f" {statistics.median(durs):.0f} ms, max {max(durs):.0f} ms"
        )
    out.append(
        f"long tasks before ready: {[(round(s), round(d)) for s, d in p['load_long_tasks']]}"
    )
    out += ["", "## time to ready (ms since navigation start)"]
    out += [f"  {k:28s} {v:9.1f}" for k, v in p["breakdown"].items()]
    out += ["", "## playback trace: renderer main thread events (nested: inclusive ms, count)"]
    out += [f"  {ms:9.1f} ms {n:6d}  {name}" for name, ms, n in p["playback_trace_main_thread_ms"]]
    for name in ("load_profile", "playback_profile"):
        prof = p[name]
        out += ["", f"## {name}: {prof['total_ms']:.0f} ms sampled on the renderer main thread"]
        for title, rows in (
            ("self time by script", prof["script_self_ms"]),
            ("self time by function", prof["self_ms"]),
            ("inclusive time by function", prof["inclusive_ms"]),
        ):
            out.append(f"### {title}")
            out += [
                f"  {ms:9.1f} ms {100 * ms / prof['total_ms']:5.1f} %  {k}"
                for k, ms in rows
                if prof["total_ms"]
            ]
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------
# Report


def floor_to(x: float, nd: int) -> float:
    f = 10**nd
    return math.floor(x * f) / f


def ceil_to(x: float, nd: int) -> float:
    f = 10**nd
    return math.ceil(x * f) / f


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def table(res: dict[str, Any]) -> str:
    s = res["summary"]
    n = res["take"]
    rows = [
        "| Figure | Measured | Target | |",
        "|---|---|---|---|",
        (
            f"| Ready to play: navigation start → motion fetched and decoded, frame 0 drawn and"
            f" presented (median of {s['repeats']}; runs {fmt_list(s['ready_s_all'], 3, up=True)} s)"
            f" | {ceil_to(s['ready_s'], 3):.3f} s | ≤ {READY_TARGET_S:g} s"
            f" | {verdict(s['ready_s'] <= READY_TARGET_S)} |"
        ),
        (
            f"| Playback frame rate: requestAnimationFrame callbacks per second while playing,"
            f" {res['config']['play_seconds']:g} s (median of {s['repeats']};"
            f" runs {fmt_list(s['raf_fps_all'], 1)})"
            f" | {floor_to(s['raf_fps'], 1):.1f} fps | ≥ {FPS_TARGET:g} fps"
            f" | {verdict(s['raf_fps'] >= FPS_TARGET)} |"
        ),
        (
            f"| New skeleton poses shown per second (rAF callbacks at which the displayed frame"
            f" index changed; median; runs {fmt_list(s['new_poses_all'], 1)})"
            f" | {floor_to(s['new_poses_per_s'], 1):.1f} /s | ≥ {FPS_TARGET:g} /s"
            f" | {verdict(s['new_poses_per_s'] >= FPS_TARGET)} |"
        ),
        (
            f"| Displayed frame index advance (capture frames per second; real time ="
            f" {n['fps']:g}; median) | {floor_to(s['index_advance_per_s'], 1):.1f} frames/s"
            f" | (information) | {s['realtime_pct']:.1f} % of real time |"
        ),
        (
            f"| Motion payload: {s['payload_bytes']:,} bytes ({s['content_type']},"
            f" {s['content_encoding'] or 'no content-encoding'}) for {n['n_frames']:,} frames ×"
            f" {n['n_points'] * 3} channels ({n['n_points']} points × 3)"
            f" | {ceil_to(s['bytes_per_channel_frame'], 3):.3f} bytes per channel per frame"
            f" | ≤ {BYTES_PER_CHANNEL_TARGET:g}, binary"
            f" | {verdict(s['payload_ok'])} |"
        ),
        (
            f"| Page data-ready (motion, runs and the run's curves loaded; median; information)"
            f" | {ceil_to(s['data_ready_s'], 3):.3f} s | — | — |"
        ),
    ]
    return "\n".join(rows)


def fmt_list(xs: list[float], nd: int, up: bool = False) -> str:
    r = ceil_to if up else floor_to
    return ", ".join(f"{r(x, nd):.{nd}f}" for x in xs)


def summarize(runs: list[dict[str, Any]], take: dict[str, Any]) -> dict[str, Any]:
    med = statistics.median
    ready = [r["ready_ms"] / 1000 for r in runs]
    raf = [r["playback"]["raf_fps"] for r in runs]
    poses = [r["playback"]["new_poses_per_s"] for r in runs]
    adv = [r["playback"]["frame_index_advance_per_s"] for r in runs]
    r0 = runs[0]
    payload = r0["motion_resource"]["decoded"]
    channels = take["n_points"] * 3
    per = payload / (take["n_frames"] * channels)
    ctype = r0["motion_headers"].get("content-type", "")
    enc = r0["motion_headers"].get("content-encoding", "")
    keys = r0["breakdown"].keys()
    return {
        "repeats": len(runs),
        "ready_s": med(ready),
        "ready_s_all": ready,
        "raf_fps": med(raf),
        "raf_fps_all": raf,
        "new_poses_per_s": med(poses),
        "new_poses_all": poses,
        "index_advance_per_s": med(adv),
        "realtime_pct": 100 * med(adv) / take["fps"],
        "data_ready_s": med([r["breakdown"]["data_ready_ms"] / 1000 for r in runs]),
        "payload_bytes": payload,
        "payload_encoded_bytes": r0["motion_resource"]["encoded"],
        "payload_expected_float32_bytes": take["n_frames"] * channels * 4,
        "bytes_per_channel_frame": per,
        "content_type": ctype,
        "content_encoding": enc,
        "payload_ok": per <= BYTES_PER_CHANNEL_TARGET and ctype == "application/octet-stream",
        "breakdown_median_ms": {k: med([r["breakdown"][k] for r in runs]) for k in keys},
        "pass": {
            "ready": med(ready) <= READY_TARGET_S,
            "raf_fps": med(raf) >= FPS_TARGET,
            "new_poses": med(poses) >= FPS_TARGET,
        },
    }


def fragment(res: dict[str, Any]) -> str:
    b = res["summary"]["breakdown_median_ms"]
    c = res["config"]
    lines = [
        "## Capture page (front end)",
        "",
        f"`.venv/bin/python bench/bench_viewer.py{' --quick' if c['quick'] else ''}` on"
        f" {res['machine']['cpus']} cores; {res['take']['seconds']} s take at"
        f" {res['take']['fps']:g} fps ({res['take']['n_frames']:,} frames,"
        f" {res['take']['n_joints']} joints, {res['take']['n_points']} points),"
        f" {c['server']} on 127.0.0.1, headless Chromium"
        f" {res['browser']['version']} at {VIEWPORT['width']}×{VIEWPORT['height']},"
        f" WebGL renderer `{res['runs'][0]['webgl']['renderer']}`; fresh browser context and"
        f" page per repeat (cold HTTP cache).",
        "",
        table(res),
        "",
        "Where the time to ready goes (medians, ms since navigation start):",
        "",
        "| Step | ms |",
        "|---|---|",
    ]
    for k, v in b.items():
        lines.append(f"| {k} | {v:.1f} |")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smoke run: a 60-second take")
    ap.add_argument("--seconds", type=int, help="take length (default 600, --quick 60)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--play-seconds", type=float, default=10.0)
    ap.add_argument("--warmup", type=float, default=0.5, help="seconds of play before timing")
    ap.add_argument("--settle", type=float, default=1.0, help="seconds after data-ready")
    ap.add_argument("--server", choices=["gunicorn", "runserver"], default="gunicorn")
    ap.add_argument("--max-load", type=float, default=1.5, help="wait while loadavg is above")
    ap.add_argument("--max-load-wait", type=float, default=1800.0)
    ap.add_argument("--profile", action="store_true", help="profile even when all targets pass")
    ap.add_argument("--keep", action="store_true", help="keep the temporary var folder")
    ap.add_argument("--setup-child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.setup_child:
        setup_child(json.loads(args.setup_child))
        return
    seconds = args.seconds or (60 if args.quick else 600)
    out_dir = OUT / "quick" if args.quick else OUT
    out_dir.mkdir(parents=True, exist_ok=True)
    if not (STATIC / "js" / "pages" / "capture.js").exists():
        raise SystemExit("front end not built: cd frontend && npm run build")

    load_before = wait_for_load(args.max_load, args.max_load_wait)
    log(f"load average {load_before['load_1min']:.2f}")
    take_path, take = ensure_take(seconds)
    probe = PROBE.read_text()

    var = Path(tempfile.mkdtemp(prefix="buyofu-bench-viewer-"))
    env = bench_env(var)
    server = None
    try:
        subprocess.run(
            [sys.executable, "manage.py", "migrate", "--noinput", "-v0"],
            cwd=REPO,
            env=env,
            check=True,
        )
        log(f"creating the capture from {take_path.name} and running its first run ...")
        out = subprocess.run(
            [sys.executable, __file__, "--setup-child", json.dumps({"path": str(take_path)})],
            cwd=REPO,
            env=env,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        made = json.loads(out.strip().splitlines()[-1])
        take.update(made)
        if made["run_status"] != "succeeded":
            raise SystemExit(f"the first run ended {made['run_status']}")
        log(
            f"capture {made['capture_id']}: {made['n_frames']} frames × {made['n_points']} points,"
            f" create {made['create_capture_s']:.1f} s, run {made['execute_run_s']:.1f} s"
        )
        port = free_port()
        server = start_server(args.server, port, env, var / "server.log")
        base = f"http://127.0.0.1:{port}"

        from playwright.sync_api import sync_playwright

        runs: list[dict[str, Any]] = []
        prof: dict[str, Any] | None = None
        warm_s = math.nan
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            try:
                version = browser.version
                log("warming the server up (two page loads, not counted) ...")
                warm_s = warm_up(browser, base, made["capture_id"])
                for k in range(args.repeats):
                    busy = wait_quiet(0.3, 120)
                    log(f"repeat {k + 1}/{args.repeats} (busy cores before: {busy:.2f}) ...")
                    r = one_repeat(browser, base, made["capture_id"], args, probe)
                    r["busy_cores_before"] = busy
                    r["load_1min_before"] = os.getloadavg()[0]
                    pb = r["playback"]
                    log(
                        f"  ready {r['ready_ms'] / 1000:.3f} s, rAF {pb['raf_fps']:.1f} fps,"
                        f" new poses {pb['new_poses_per_s']:.1f}/s,"
                        f" index {pb['frame_index_advance_per_s']:.1f} frames/s,"
                        f" redraw {pb['redraw_mean_ms']:.2f} ms"
                    )
                    runs.append(r)
                missed = not all(summarize(runs, take)["pass"].values())
                if missed or args.profile:
                    log("profiling an extra repeat (CPU profile of load and playback) ...")
                    prof = profile_run(browser, base, made["capture_id"], args, probe)
            finally:
                browser.close()
    finally:
        if server is not None:
            stop(server)
        if args.keep:
            log(f"kept {var}")
        else:
            shutil.rmtree(var, ignore_errors=True)

    res: dict[str, Any] = {
        "config": {
            "quick": args.quick,
            "repeats": args.repeats,
            "play_seconds": args.play_seconds,
            "warmup_s": args.warmup,
            "settle_s": args.settle,
            "server": args.server,
            "server_warm_up_s": warm_s,
            "viewport": VIEWPORT,
            "chromium_args": CHROMIUM_ARGS,
        },
        "machine": {
            "cpus": os.cpu_count(),
            "platform": platform.platform(),
            "load_before": load_before,
        },
        "browser": {"executable": CHROMIUM, "version": version},
        "take": take,
        "targets": {
            "ready_s_max": READY_TARGET_S,
            "fps_min": FPS_TARGET,
            "bytes_per_channel_frame_max": BYTES_PER_CHANNEL_TARGET,
        },
        "runs": runs,
    }
    res["summary"] = summarize(runs, take)
    if prof is not None:
        res["profile"] = prof
        (out_dir / "viewer_profile.txt").write_text(profile_text(prof))
        log(f"wrote {out_dir / 'viewer_profile.txt'}")
    (out_dir / "viewer.json").write_text(json.dumps(res, indent=2, default=str) + "\n")
    frag = fragment(res)
    (out_dir / "viewer_fragment.md").write_text(frag)
    print(frag)
    log(f"wrote {out_dir / 'viewer.json'} and {out_dir / 'viewer_fragment.md'}")


if __name__ == "__main__":
    main()
