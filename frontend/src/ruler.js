/**
 * The time ruler above the lanes: the page's one time axis (the hub's `view`, seconds).
 * Seconds, or frames on demand; zoom (wheel, + / −, the buttons), pan (drag, Shift+wheel,
 * Shift+←/→), 0 for the whole take; a drag in the upper band sets a loop range (the
 * selection, looped); a click moves the cursor. [ and ] jump to the previous / next
 * boundary of the selected part (of any part when none is selected), Home / End to the
 * first / last frame. While playing, the view pages along with the cursor.
 */

import {
  clampView,
  follow,
  loopFromDrag,
  minSpan,
  neighbourBoundary,
  panBy,
  tickLabel,
  tickStep,
  ticksIn,
  xToTime,
  zoomAt,
} from "./model/timeaxis.js";
import { PARTS } from "./model/boundaries.js";
import { shownBoundaries } from "./model/parts.js";
import { nearestFrame } from "./model/time.js";
import { t } from "./i18n.js";

const ZOOM_STEP = 1.5;
const LOOP_BAND_PX = 10;

export function createRuler(els, hub) {
  const track = els.track;
  const canvas = document.createElement("canvas");
  canvas.setAttribute("aria-hidden", "true");
  const strip = document.createElement("div");
  strip.className = "loop-strip";
  strip.title = t("ruler.loopHint");
  const band = document.createElement("div");
  band.className = "loop-band";
  band.hidden = true;
  const cursor = document.createElement("div");
  cursor.className = "ruler-cursor";
  cursor.setAttribute("aria-hidden", "true");
  track.append(canvas, strip, band, cursor);
  let frames = false;
  let width = 0;

  const cap = () => hub.state.capture;
  const duration = () => (cap() ? cap().n_frames / cap().fps : 1);
  const view = () => hub.state.view || [0, duration()];
  const minS = () => minSpan(cap() ? cap().fps : 30);

  function setView(v) {
    const next = clampView(v, duration(), minS());
    const cur = view();
    if (Math.abs(next[0] - cur[0]) < 1e-9 && Math.abs(next[1] - cur[1]) < 1e-9) return;
    hub.set("view", next);
  }

  function zoom(factor, at) {
    const v = view();
    const pivot = at === undefined ? Math.min(Math.max(hub.state.frame / (cap() ? cap().fps : 30), v[0]), v[1]) : at;
    setView(zoomAt(v, pivot, factor, duration(), minS()));
  }

  function pan(share) {
    const v = view();
    setView(panBy(v, share * (v[1] - v[0]), duration(), minS()));
  }

  function timeAt(clientX) {
    const r = track.getBoundingClientRect();
    return xToTime(clientX - r.left - track.clientLeft, view(), track.clientWidth);
  }

  function draw() {
    const c = cap();
    width = track.clientWidth;
    const h = track.clientHeight;
    const dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(width * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(width * dpr);
      canvas.height = Math.round(h * dpr);
    }
    const g = canvas.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, width, h);
    if (!c) return;
    const v = view();
    const fps = c.fps;
    const { step, minor } = tickStep(v[1] - v[0], width, 64, fps, frames);
    const x = (s) => ((s - v[0]) / (v[1] - v[0])) * width;
    g.strokeStyle = "#8d8a82";
    g.lineWidth = 1;
    g.beginPath();
    for (const s of ticksIn(v, minor)) {
      const px = Math.round(x(s)) + 0.5;
      g.moveTo(px, h - 5);
      g.lineTo(px, h);
    }
    g.stroke();
    g.strokeStyle = "#1d1d1f";
    g.fillStyle = "#1d1d1f";
    g.font = "11px ui-monospace, monospace";
    g.textBaseline = "alphabetic";
    g.beginPath();
    for (const s of ticksIn(v, step)) {
      const px = Math.round(x(s)) + 0.5;
      g.moveTo(px, h - 10);
      g.lineTo(px, h);
      g.fillText(tickLabel(s, step, fps, frames), px + 3, h - 4);
    }
    g.stroke();
    g.fillStyle = "#55585e";
    g.textAlign = "right";
    g.fillText(frames ? t("ruler.frames") : "s", width - 3, LOOP_BAND_PX - 1);
    g.textAlign = "left";
    track.setAttribute("aria-valuemax", String(Math.round(duration() * 100) / 100));
    track.setAttribute(
      "aria-valuetext",
      t("ruler.valueText", { from: v[0].toFixed(2), to: v[1].toFixed(2) }),
    );
    placeBand(hub.state.selection);
    moveCursor(hub.state.frame);
  }

  function placeBand(sel) {
    const c = cap();
    band.hidden = !(c && sel);
    if (band.hidden) return;
    const v = view();
    const a = ((sel.start / c.fps - v[0]) / (v[1] - v[0])) * 100;
    const b = ((sel.end / c.fps - v[0]) / (v[1] - v[0])) * 100;
    band.style.left = `${a.toFixed(4)}%`;
    band.style.width = `${(b - a).toFixed(4)}%`;
    band.classList.toggle("on", Boolean(hub.state.loop));
  }

  function moveCursor(frame) {
    const c = cap();
    if (!c) return;
    const v = view();
    if (!width) width = track.clientWidth;
    const share = (frame / c.fps - v[0]) / (v[1] - v[0]);
    cursor.style.display = share >= 0 && share <= 1 ? "" : "none";
    cursor.style.transform = `translateX(${(share * width).toFixed(1)}px)`;
    if (!hub.state.playing) track.setAttribute("aria-valuenow", (frame / c.fps).toFixed(2));
  }

  // Pointer: the upper band draws a loop range; below it a drag pans, a click seeks.
  track.addEventListener("pointerdown", (ev) => {
    if (ev.button !== 0 || !cap()) return;
    ev.preventDefault();
    const r = track.getBoundingClientRect();
    const inBand = ev.clientY - r.top < LOOP_BAND_PX + track.clientTop;
    const t0 = timeAt(ev.clientX);
    const v0 = view();
    const x0 = ev.clientX;
    let moved = false;
    track.setPointerCapture(ev.pointerId);
    const onMove = (e) => {
      if (Math.abs(e.clientX - x0) > 3) moved = true;
      if (!moved) return;
      if (inBand) {
        const c = cap();
        hub.set("selection", loopFromDrag(t0, timeAt(e.clientX), c.fps, c.n_frames));
      } else {
        const dt = ((x0 - e.clientX) / (track.clientWidth || 1)) * (v0[1] - v0[0]);
        setView(panBy(v0, dt, duration(), minS()));
      }
    };
    const onUp = (e) => {
      track.removeEventListener("pointermove", onMove);
      track.removeEventListener("pointerup", onUp);
      track.removeEventListener("pointercancel", onUp);
      const c = cap();
      if (inBand && moved) {
        hub.set("loop", true);
        placeBand(hub.state.selection);
      } else if (!moved && e.type === "pointerup") {
        hub.set("frame", nearestFrame(timeAt(e.clientX), c.fps, c.n_frames));
      }
    };
    track.addEventListener("pointermove", onMove);
    track.addEventListener("pointerup", onUp);
    track.addEventListener("pointercancel", onUp);
  });

  /** Wheel: on the ruler it zooms (Shift or a sideways wheel pans); on the lanes and the
   * curves only with Ctrl (or ⌘) held, so that the page still scrolls there. */
  function onWheel(ev, plain) {
    if (!cap()) return;
    const sideways = Math.abs(ev.deltaX) > Math.abs(ev.deltaY);
    if (!plain && !(ev.ctrlKey || ev.metaKey) && !sideways) return;
    ev.preventDefault();
    const scale = ev.deltaMode === 1 ? 16 : ev.deltaMode === 2 ? 400 : 1;
    if (ev.shiftKey || sideways) {
      const d = (sideways ? ev.deltaX : ev.deltaY) * scale;
      pan(d / (track.clientWidth || 800));
      return;
    }
    const factor = Math.exp((-ev.deltaY * scale) / 300);
    zoom(factor, timeAt(ev.clientX));
  }
  track.addEventListener("wheel", (ev) => onWheel(ev, true), { passive: false });
  for (const el of els.wheelAreas || []) el.addEventListener("wheel", (ev) => onWheel(ev, false), { passive: false });

  els.zoomIn.addEventListener("click", () => zoom(ZOOM_STEP));
  els.zoomOut.addEventListener("click", () => zoom(1 / ZOOM_STEP));
  els.zoomAll.addEventListener("click", () => setView([0, duration()]));
  els.unit.addEventListener("click", () => {
    frames = !frames;
    els.unit.setAttribute("aria-pressed", String(frames));
    draw();
  });

  function jumpToBoundary(dir) {
    const c = cap();
    if (!c || !hub.state.run) return;
    const part = hub.state.part;
    const f = hub.state.frame;
    let best = null;
    for (const p of part ? [part] : PARTS) {
      const b = neighbourBoundary(shownBoundaries(hub.state.run, hub.state.edit, p), f, dir);
      if (b !== null && (best === null || (dir > 0 ? b < best : b > best))) best = b;
    }
    if (best === null) return;
    hub.set("playing", false);
    hub.set("frame", best);
    setView(follow(view(), best / c.fps, duration(), 0.1));
  }

  // Keys: anywhere but in a text field (a focused tick keeps its own ←/→).
  document.addEventListener("keydown", (ev) => {
    const tag = (ev.target && ev.target.tagName) || "";
    if (["INPUT", "SELECT", "TEXTAREA"].includes(tag) && ev.target.type !== "range") return;
    if (ev.ctrlKey || ev.metaKey || ev.altKey || !cap()) return;
    const k = ev.key;
    let done = true;
    if (k === "+" || k === "=") zoom(ZOOM_STEP);
    else if (k === "-" || k === "_") zoom(1 / ZOOM_STEP);
    else if (k === "0") setView([0, duration()]);
    else if (ev.shiftKey && k === "ArrowLeft") pan(-0.25);
    else if (ev.shiftKey && k === "ArrowRight") pan(0.25);
    else if (k === "[") jumpToBoundary(-1);
    else if (k === "]") jumpToBoundary(1);
    else if (k === "Home" && tag !== "INPUT") hub.set("frame", 0);
    else if (k === "End" && tag !== "INPUT") hub.set("frame", cap().n_frames - 1);
    else done = false;
    if (done) {
      ev.preventDefault();
      ev.stopImmediatePropagation();
    }
  }, true);

  hub.on("frame", (f) => {
    moveCursor(f);
    const c = cap();
    if (!c) return;
    // the view pages with the cursor while playing (and when a jump leaves it)
    const tf = f / c.fps;
    const v = view();
    if (tf < v[0] || tf > v[1]) {
      const span = v[1] - v[0];
      setView(hub.state.playing ? [tf - 0.02 * span, tf + 0.98 * span] : follow(v, tf, duration(), 0.1));
    }
  });
  hub.on("view", draw);
  hub.on("capture", draw);
  hub.on("selection", placeBand);
  hub.on("loop", () => placeBand(hub.state.selection));
  hub.on("playing", (on) => {
    if (!on) moveCursor(hub.state.frame);
  });
  new ResizeObserver(() => {
    width = 0;
    draw();
  }).observe(track);

  return { zoom, pan, setView, jumpToBoundary, isFrames: () => frames, draw };
}
