/**
 * Playback controls: play/pause, speed, frame step, loop a selection, scrubbing and the
 * keyboard (space, ←/→, J/K/L). The clock uses the capture's real frame rate; the cursor
 * lives in the hub (`frame`), shared with the lanes and the plots.
 */

import { advance, playRange } from "./model/playback.js";
import { stepFrame } from "./model/time.js";
import { t } from "./i18n.js";

export function createPlayer(els, hub) {
  let position = 0; // fractional frame while playing
  let direction = 1;
  let last = 0;
  let timer = 0;
  let raf = 0;
  // One tick per displayed frame (requestAnimationFrame), with a timer as a watchdog:
  // rAF stops in hidden or starved pages (headless Chromium under load), and the cursor
  // must follow the wall clock regardless.
  const WATCHDOG_MS = 100;

  function schedule() {
    raf = requestAnimationFrame(() => {
      clearTimeout(timer);
      tick(performance.now());
    });
    timer = setTimeout(() => {
      cancelAnimationFrame(raf);
      tick(performance.now());
    }, WATCHDOG_MS);
  }

  function unschedule() {
    clearTimeout(timer);
    cancelAnimationFrame(raf);
  }

  const n = () => (hub.state.motion ? hub.state.motion.nFrames : 0);
  const fps = () => (hub.state.motion ? hub.state.motion.fps : 30);

  function tick(now) {
    const dt = Math.min(0.25, (now - last) / 1000);
    last = now;
    const r = advance(
      {
        position,
        fps: fps(),
        speed: hub.state.speed,
        direction,
        nFrames: n(),
        range: playRange(hub.state.selection, n()),
        loop: hub.state.loop,
      },
      dt,
    );
    position = r.position;
    hub.set("frame", Math.round(position) >= n() ? n() - 1 : Math.floor(position));
    if (r.stopped) hub.set("playing", false);
    else schedule();
  }

  function play(dir = 1) {
    if (!n()) return;
    direction = dir;
    const range = playRange(hub.state.selection, n());
    position = hub.state.frame;
    if (position < range.start || position >= range.end - 1) position = dir > 0 ? range.start : range.end - 1;
    hub.set("playing", true);
  }

  function pause() {
    hub.set("playing", false);
  }

  hub.on("playing", (on) => {
    unschedule();
    if (!on) readout(hub.state.frame);
    els.play.textContent = on ? t("player.pause") : t("player.play");
    els.play.setAttribute("aria-pressed", on ? "true" : "false");
    if (on) {
      last = performance.now();
      schedule();
    }
  });

  // The read-outs (frame label, scrub slider) repaint the page; while playing they are
  // updated about 8 times a second, so that most frames change only composited layers
  // (the 3-D view, the cursors moved by a transform) and the page is not repainted.
  const READOUT_MS = 125;
  let lastReadout = 0;
  function readout(f) {
    els.scrub.value = String(f);
    const m = hub.state.motion;
    if (m) els.frameLabel.textContent = `${t("player.frame", { frame: f, last: m.nFrames - 1 })} · ${(f / m.fps).toFixed(2)} s`;
  }

  hub.on("frame", (f) => {
    if (!hub.state.playing) {
      position = f;
      readout(f);
      return;
    }
    const now = performance.now();
    if (now - lastReadout >= READOUT_MS) {
      lastReadout = now;
      readout(f);
    }
  });

  hub.on("motion", (m) => {
    els.scrub.max = String(m.nFrames - 1);
    hub.signals.frame.dispatch(hub.state.frame);
  });

  hub.on("selection", (sel) => {
    els.loopLabel.textContent = sel ? `[${sel.start} – ${sel.end})` : "";
  });
  hub.on("loop", (on) => {
    els.loop.checked = Boolean(on);
  });

  const step = (d) => {
    pause();
    hub.set("frame", stepFrame(hub.state.frame, d, n()));
  };

  els.play.addEventListener("click", () => (hub.state.playing ? pause() : play(1)));
  els.stepBack.addEventListener("click", () => step(-1));
  els.stepFwd.addEventListener("click", () => step(1));
  els.speed.addEventListener("change", () => hub.set("speed", parseFloat(els.speed.value)));
  els.scrub.addEventListener("input", () => {
    pause();
    hub.set("frame", parseInt(els.scrub.value, 10));
  });
  els.loop.addEventListener("change", () => hub.set("loop", els.loop.checked));
  els.loopIn.addEventListener("click", () => {
    const end = hub.state.selection ? hub.state.selection.end : n();
    hub.set("selection", { start: hub.state.frame, end: Math.max(end, hub.state.frame + 1) });
  });
  els.loopOut.addEventListener("click", () => {
    const start = hub.state.selection ? hub.state.selection.start : 0;
    hub.set("selection", { start: Math.min(start, hub.state.frame), end: hub.state.frame + 1 });
  });
  els.loopClear.addEventListener("click", () => hub.set("selection", null));

  const speeds = [0.25, 0.5, 1, 1.5, 2];
  document.addEventListener("keydown", (ev) => {
    const tag = (ev.target && ev.target.tagName) || "";
    if (["INPUT", "SELECT", "TEXTAREA"].includes(tag) && ev.target.type !== "range") return;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    const k = ev.key;
    if (k === " " && tag !== "BUTTON") {
      ev.preventDefault();
      if (hub.state.playing) pause();
      else play(1);
    } else if (k === "ArrowLeft" && tag !== "INPUT") {
      ev.preventDefault();
      step(-1);
    } else if (k === "ArrowRight" && tag !== "INPUT") {
      ev.preventDefault();
      step(1);
    } else if (k === "k" || k === "K") {
      pause();
    } else if (k === "l" || k === "L") {
      if (hub.state.playing && direction > 0) {
        const i = Math.min(speeds.length - 1, speeds.indexOf(hub.state.speed) + 1);
        hub.set("speed", speeds[i]);
        els.speed.value = String(speeds[i]);
      } else play(1);
    } else if (k === "j" || k === "J") {
      play(-1);
    }
  });

  return {
    play,
    pause,
    /** Play frames [start, end) once (a primitive), or looped when Loop is on. */
    playRange(start, end) {
      hub.set("selection", { start, end });
      hub.set("frame", start);
      play(1);
    },
  };
}
