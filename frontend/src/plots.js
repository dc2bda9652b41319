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
  let cursorTimer = 0;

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
    const t0 = hub.state.frame / cap.fps;
    return [
      ...boundaryShapes(bounds, cases, cap.fps),
      { type: "line", xref: "x", yref: "paper", x0: t0, x1: t0, y0: 0, y1: 1, line: { color: CURSOR_COLOR, width: 2, dash: "dot" } },
    ];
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
      fig.setAttribute("aria-label", `${partName(part)}: speed, step speed, rotation`);
      root.appendChild(fig);
      const traces = [];
      for (const cv of c.curves) {
        const x = cv.speed.map((_, i) => i / c.curves_fps);
        traces.push({ x, y: cv.speed, name: `${cv.point} speed`, mode: "lines", line: { width: 1, color: "#9aa7b4" } });
        traces.push({ x, y: cv.speed_step, name: `${cv.point} step speed`, mode: "lines", line: { width: 1.5, color: "#1b3a5c" } });
        if (cv.rotation) traces.push({ x, y: cv.rotation, name: `${cv.point} rotation`, yaxis: "y2", mode: "lines", line: { width: 1, color: "#b3261e" } });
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
      plots[part] = { el: fig, nShapes: shapes.length };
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

  function moveCursor() {
    // at most ~8 redraws a second: the lanes' cursor is the precise one
    if (cursorTimer) return;
    cursorTimer = setTimeout(() => {
      cursorTimer = 0;
      const P = Plotly();
      const cap = hub.state.capture;
      if (!P || !cap) return;
      const x = hub.state.frame / cap.fps;
      applying = true;
      try {
        for (const p of Object.values(plots)) {
          const i = p.nShapes - 1;
          P.relayout(p.el, { [`shapes[${i}].x0`]: x, [`shapes[${i}].x1`]: x });
        }
      } finally {
        applying = false;
      }
    }, 120);
  }

  hub.on("curves", build);
  hub.on("edit", refreshShapes);
  hub.on("view", applyView);
  hub.on("frame", moveCursor);
  return { plots };
}
