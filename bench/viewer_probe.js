// Installed by bench/bench_viewer.py with page.add_init_script, so it runs before the
// page's own scripts: read-only timing of the capture page, no change to the front end.
//
// - window.buyofu is caught with a setter: capture.js assigns it right after creating
//   the hub and before any panel uses it, so hub.set is wrapped for every caller.
//   hub.set("motion") returns after every listener ran: the viewer's listener builds the
//   line and point buffers, computes the bounds and draws frame 0 (renderer.render is
//   synchronous), so its return is "motion decoded, scene built, first frame drawn".
// - Response.prototype.arrayBuffer is wrapped to note when the motion bytes are in hand
//   (decodeMotion starts in the next microtask).
// - The page's own data-ready attribute (#capture) is timestamped as well.
// - Long tasks (>= 50 ms on the main thread) are kept for the profile.
// Times are performance.now() values: milliseconds since the navigation started.
(() => {
  const B = {
    t: {},
    frameSets: 0,
    frameSetMs: 0,
    frameSetMaxMs: 0,
    longTasks: [],
  };
  window.__bench = B;
  const mark = (name, start) => {
    B.t[name] = start;
    try {
      performance.mark(`bench:${name}`, { startTime: start });
    } catch {
      /* marks are a courtesy for DevTools traces */
    }
  };

  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) B.longTasks.push([e.startTime, e.duration]);
    }).observe({ type: "longtask", buffered: true });
  } catch {
    /* no long-task timing in this browser */
  }

  const arrayBuffer = Response.prototype.arrayBuffer;
  Response.prototype.arrayBuffer = function () {
    const isMotion = /\/api\/captures\/[^/]+\/motion\/$/.test(new URL(this.url, location.href).pathname);
    if (isMotion) mark("motionBodyStart", performance.now());
    const p = arrayBuffer.call(this);
    if (!isMotion) return p;
    return p.then((buf) => {
      mark("motionBody", performance.now());
      B.motionBytes = buf.byteLength;
      return buf;
    });
  };

  function wrap(hub) {
    const set = hub.set;
    hub.set = function (name, value) {
      const t0 = performance.now();
      const out = set.call(this, name, value);
      const t1 = performance.now();
      if (name === "frame") {
        B.frameSets += 1;
        B.frameSetMs += t1 - t0;
        if (t1 - t0 > B.frameSetMaxMs) B.frameSetMaxMs = t1 - t0;
      } else if (name === "capture" && B.t.captureSet === undefined) {
        mark("captureSet", t1);
      } else if (name === "motion" && value && B.t.motionSet === undefined) {
        mark("motionSetStart", t0);
        mark("motionSet", t1);
        // the first rAF begins the frame that paints the draw; the second one begins
        // the frame after it, when the first skeleton frame has been presented
        requestAnimationFrame(() => {
          mark("firstRaf", performance.now());
          requestAnimationFrame(() => mark("secondRaf", performance.now()));
        });
      }
      return out;
    };
  }

  // the page's own "everything loaded" signal (motion, runs, the shown run's curves)
  document.addEventListener("DOMContentLoaded", () => {
    const root = document.getElementById("capture");
    if (!root) return;
    new MutationObserver(() => {
      if (root.dataset.ready === "true" && B.t.dataReady === undefined) mark("dataReady", performance.now());
    }).observe(root, { attributes: true, attributeFilter: ["data-ready"] });
  });

  let box;
  Object.defineProperty(window, "buyofu", {
    configurable: true,
    enumerable: true,
    get() {
      return box;
    },
    set(v) {
      box = v;
      if (v && v.hub && typeof v.hub.set === "function") wrap(v.hub);
    },
  });
})();
