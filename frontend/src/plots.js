/**
 * Plotly plots per part: raw speed, step speed (left axis) and rotation (right axis) of
 * each representative point, boundaries as vertical lines, the shared cursor. Zooming or
 * panning one plot sets the hub's `view`; every plot and the lanes follow it.
 */

import { PARTS, boundaryShapes } from "./model/boundaries.js";
import { partName, t } from "./i18n.js";

const CURSOR_COLOR = "#000000";

function sameView(a, b) {
  return Boolean(a && b) && Math.abs(a[0] - b[0]) < 1e-6 && Math.abs(a[1] - b[1]) < 1e-6;
}

export function createPlots(root, statusEl, hub) {
  const plots = {}; // part -> {el, nShapes}
  let applying = false;

  function Plotly() {
    return window.Plotly;
  }

  function fullView() {
    const cap = hub.state.capture;
    return [0, cap.n_frames / cap.fps];
  }

  function shapesFor(part) {
    const run = hub.state.run;
    const cap = hub.state.capture;
    const pr = run && run.result && run.result.parts[part];
    const edit = hub.state.edit;
    const bounds = edit && edit.boundaries[part] ? edit.boundaries[part] : pr && pr.available ? pr.boundaries : [];
    const cases = edit ? bounds.map(() => []) : pr && pr.available ? pr.cases : [];
    return boundaryShapes(bounds, cases, cap.fps);
  }

  function build() {
    const P = Plotly();
    for (const part of Object.keys(plots)) {
      if (P) P.purge(plots[part].el);
    }
    root.replaceChildren();
    for (const k of Object.keys(plots)) delete plots[k];
    const curves = hub.state.curves;
    if (!curves) {
      statusEl.textContent = hub.state.run ? t("runs.noCurves") : "";
      return;
    }
    if (!P) {
      statusEl.textContent = "Plotly did not load.";
      return;
    }
    statusEl.textContent = "";
    const view = hub.state.view || fullView();
    for (const part of PARTS) {
      const c = curves[part];
      if (!c) continue;
      const fig = document.createElement("div");
      fig.className = "plot";
      fig.dataset.part = part;
      fig.setAttribute("role", "img");
      fig.setAttribute("aria-label", t("plot.aria", { part: partName(part) }));
      root.appendChild(fig);
      const traces = [];
      for (const cv of c.curves) {
        const x = cv.speed.map((_, i) => i / c.curves_fps);
        traces.push({ x, y: cv.speed, name: t("plot.speed", { point: cv.point }), mode: "lines", line: { width: 1, color: "#9aa7b4" } });
        traces.push({ x, y: cv.speed_step, name: t("plot.stepSpeed", { point: cv.point }), mode: "lines", line: { width: 1.5, color: "#1b3a5c" } });
        if (cv.rotation) traces.push({ x, y: cv.rotation, name: t("plot.rotation", { point: cv.point }), yaxis: "y2", mode: "lines", line: { width: 1, color: "#b3261e" } });
      }
      const shapes = shapesFor(part);
      P.newPlot(
        fig,
        traces,
        {
          title: { text: partName(part), font: { size: 13 }, x: 0.01 },
          height: 200,
          margin: { l: 50, r: 50, t: 28, b: 30 },
          xaxis: { range: view, title: { text: "s" } },
          yaxis: { title: { text: "m/s" }, fixedrange: true },
          yaxis2: { overlaying: "y", side: "right", fixedrange: true, showgrid: false },
          showlegend: false,
          shapes,
          dragmode: "zoom",
        },
        { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["select2d", "lasso2d"] },
      );
      // The time cursor is an overlay moved with a transform: a Plotly shape would redraw
      // the whole plot (hundreds of boundary lines) on every frame of playback.
      const cursor = document.createElement("div");
      cursor.className = "plot-cursor";
      cursor.setAttribute("aria-hidden", "true");
      cursor.style.borderLeftColor = CURSOR_COLOR;
      fig.appendChild(cursor);
      plots[part] = { el: fig, nShapes: shapes.length, cursor };
      fig.on("plotly_afterplot", () => placeCursor(plots[part]));
      fig.on("plotly_relayout", (ev) => {
        if (applying) return;
        let next = null;
        if (ev["xaxis.autorange"]) next = fullView();
        else if (ev["xaxis.range[0]"] !== undefined) next = [ev["xaxis.range[0]"], ev["xaxis.range[1]"]];
        else if (Array.isArray(ev["xaxis.range"])) next = [...ev["xaxis.range"]];
        if (next && !sameView(next, hub.state.view)) hub.set("view", next);
      });
      fig.on("plotly_click", (ev) => {
        const p = ev.points && ev.points[0];
        const cap = hub.state.capture;
        if (p) hub.set("frame", Math.min(cap.n_frames - 1, Math.max(0, Math.round(p.x * cap.fps))));
      });
    }
  }

  function applyView(view) {
    const P = Plotly();
    if (!P) return;
    applying = true;
    try {
      for (const p of Object.values(plots)) P.relayout(p.el, { "xaxis.range": view || fullView() });
    } finally {
      applying = false;
    }
  }

  function refreshShapes() {
    const P = Plotly();
    if (!P) return;
    for (const [part, p] of Object.entries(plots)) {
      const shapes = shapesFor(part);
      p.nShapes = shapes.length;
      applying = true;
      try {
        P.relayout(p.el, { shapes });
      } finally {
        applying = false;
      }
    }
  }

  function placeCursor(p) {
    const cap = hub.state.capture;
    const xa = p && p.el._fullLayout && p.el._fullLayout.xaxis;
    if (!cap || !xa || typeof xa.l2p !== "function") {
      if (p) p.cursor.style.display = "none";
      return;
    }
    const x = hub.state.frame / cap.fps;
    const [a, b] = xa.range;
    if (x < a || x > b) {
      p.cursor.style.display = "none";
      return;
    }
    p.cursor.style.display = "";
    p.cursor.style.transform = `translateX(${(xa._offset + xa.l2p(x)).toFixed(1)}px)`;
  }

  function moveCursor() {
    for (const p of Object.values(plots)) placeCursor(p);
  }

  hub.on("curves", build);
  hub.on("edit", refreshShapes);
  hub.on("view", applyView);
  hub.on("frame", moveCursor);
  return { plots };
}
