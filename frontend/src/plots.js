/**
 * Plotly plots per part: raw speed, step speed (left axis) and rotation (right axis) of
 * each representative point, boundaries as vertical lines, the shared cursor. The x axis
 * is the page's one time axis: its range is the hub's `view` (set by the ruler), and its
 * plot area is the lanes' track, pixel for pixel (`geometry` measures the track and gives
 * Plotly the same left and right margins), so every boundary line is under its tick.
 */

import { PARTS, caseColor } from "./model/boundaries.js";
import { boundaryLines } from "./model/timeaxis.js";
import { partName, t } from "./i18n.js";

const CURSOR_COLOR = "#000000";

function sameView(a, b) {
  return Boolean(a && b) && Math.abs(a[0] - b[0]) < 1e-6 && Math.abs(a[1] - b[1]) < 1e-6;
}

export function createPlots(root, statusEl, hub, trackOf = () => null) {
  const plots = {}; // part -> {el, nShapes}
  let pending = 0; // one relayout per animation frame however fast the view changes

  /** The plot's width and margins: the plot area is where the lanes' track is. */
  function geometry() {
    const width = root.clientWidth || 800;
    const track = trackOf();
    if (!track) return { width, l: 136, r: 8 };
    const rr = root.getBoundingClientRect();
    const tr = track.getBoundingClientRect();
    const l = tr.left + track.clientLeft - rr.left;
    const r = width - l - track.clientWidth;
    return { width, l, r };
  }

  function Plotly() {
    return window.Plotly;
  }

  function fullView() {
    const cap = hub.state.capture;
    return [0, cap.n_frames / cap.fps];
  }

  /** The part's boundaries as line traces on a hidden [0, 1] axis (model/timeaxis.js). */
  function boundaryTraces(part) {
    const run = hub.state.run;
    const cap = hub.state.capture;
    const pr = run && run.result && run.result.parts[part];
    const edit = hub.state.edit;
    const bounds = edit && edit.boundaries[part] ? edit.boundaries[part] : pr && pr.available ? pr.boundaries : [];
    const cases = edit ? bounds.map(() => []) : pr && pr.available ? pr.cases : [];
    return boundaryLines(bounds, cases, cap.fps, caseColor).map((g) => ({
      x: g.x,
      y: g.y,
      yaxis: "y3",
      mode: "lines",
      line: { width: 1, color: g.color },
      hoverinfo: "skip",
      showlegend: false,
      meta: { boundaries: g.frames },
      name: "boundaries",
    }));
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
      statusEl.textContent = t("plot.noPlotly");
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
      const lines = boundaryTraces(part);
      const g = geometry();
      P.newPlot(
        fig,
        [...lines, ...traces],
        {
          title: { text: partName(part), font: { size: 12 }, x: 0, xref: "container", xanchor: "left", y: 0.97, yref: "container" },
          width: g.width,
          height: 150,
          margin: { l: g.l, r: g.r, t: 20, b: 24, pad: 0, autoexpand: false },
          xaxis: { range: view, fixedrange: true, automargin: false, ticks: "outside", ticklen: 3 },
          yaxis: { title: { text: "m/s", standoff: 4 }, fixedrange: true, automargin: false },
          // the rotation's scale (Qw = cos of half the angle turned since the first frame,
          // no unit), in red, left of the speed's: the right margin is the lanes' (the
          // plots' time axis is theirs), too narrow for labels, and labels inside the plot
          // lay over the curves; the left margin holds the lanes' labels, wide enough
          yaxis2: {
            overlaying: "y",
            side: "left",
            anchor: "free",
            position: 0,
            shift: -50, // clear of the speed's labels and "m/s" title (up to "12.5")
            fixedrange: true,
            showgrid: false,
            showticklabels: true,
            ticks: "outside",
            ticklen: 2,
            nticks: 3,
            tickfont: { size: 9, color: "#b3261e" },
            title: { text: "Qw", font: { size: 11, color: "#b3261e" }, standoff: 2 },
            linecolor: "#b3261e",
            showline: true,
            automargin: false,
          },
          yaxis3: { overlaying: "y", range: [0, 1], visible: false, fixedrange: true },
          showlegend: false,
          dragmode: false,
          hovermode: "x",
        },
        { displaylogo: false, responsive: false, displayModeBar: false },
      );
      // The time cursor is an overlay moved with a transform: a Plotly shape would redraw
      // the whole plot (hundreds of boundary lines) on every frame of playback.
      const cursor = document.createElement("div");
      cursor.className = "plot-cursor";
      cursor.setAttribute("aria-hidden", "true");
      cursor.style.borderLeftColor = CURSOR_COLOR;
      fig.appendChild(cursor);
      plots[part] = { el: fig, nLines: lines.length, curves: traces, cursor };
      fig.on("plotly_afterplot", () => placeCursor(plots[part]));
      fig.on("plotly_click", (ev) => {
        const p = ev.points && ev.points[0];
        const cap = hub.state.capture;
        if (p) hub.set("frame", Math.min(cap.n_frames - 1, Math.max(0, Math.round(p.x * cap.fps))));
      });
    }
  }

  function applyView() {
    if (pending) return;
    pending = requestAnimationFrame(() => {
      pending = 0;
      const P = Plotly();
      if (!P) return;
      const view = hub.state.view || fullView();
      for (const p of Object.values(plots)) {
        const r = p.el._fullLayout && p.el._fullLayout.xaxis && p.el._fullLayout.xaxis.range;
        if (!r || !sameView(r, view)) P.relayout(p.el, { "xaxis.range": [...view] });
      }
    });
  }

  /** The lanes were laid out anew (a resize): the plots take their width and margins again. */
  function fit() {
    const P = Plotly();
    if (!P || !Object.keys(plots).length) return;
    const g = geometry();
    for (const p of Object.values(plots)) {
      const L = p.el._fullLayout;
      if (L && L.width === g.width && Math.abs(L.margin.l - g.l) < 0.01 && Math.abs(L.margin.r - g.r) < 0.01) continue;
      P.relayout(p.el, { width: g.width, "margin.l": g.l, "margin.r": g.r });
    }
  }
  new ResizeObserver(() => fit()).observe(root);

  /** A correction changed the boundaries: the boundary traces anew, the curves kept. */
  function refreshLines() {
    const P = Plotly();
    if (!P) return;
    for (const [part, p] of Object.entries(plots)) {
      const lines = boundaryTraces(part);
      p.nLines = lines.length;
      P.react(p.el, [...lines, ...p.curves], p.el.layout);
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
  hub.on("edit", refreshLines);
  hub.on("view", applyView);
  hub.on("frame", moveCursor);
  return { plots, fit };
}
