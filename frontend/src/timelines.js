/**
 * One lane per part under the player: primitives as blocks, boundaries as ticks coloured
 * by case, the shared time cursor. Click a block: play that primitive; hover or focus a
 * block: its start, end and duration. In correction mode ticks can be dragged (snapping to
 * the cursor, the loop's ends and the other parts' boundaries; Shift drags freely),
 * selected and deleted, and a double-click adds a boundary (the edits go through the
 * hub's `edit`).
 *
 * The time axis: each lane's track is a window on the hub's `view`; its content is laid
 * out once over the whole take (percentages of the take) and moved and stretched as a
 * whole when the view changes, so a zoom or a pan costs two style changes per lane.
 */

import { CASE_COLORS, PARTS, laneOf, primitivesFrom } from "./model/boundaries.js";
import { PART_COLORS } from "./model/parts.js";
import { snapFrame } from "./model/timeaxis.js";
import { nearestFrame } from "./model/time.js";
import { partName, serverText, t } from "./i18n.js";

const CMP_GLYPHS = { added: "▲", removed: "▽", shifted: "◆" };

const SNAP_PX = 6;

function pct(x, view) {
  return (((x - view[0]) / (view[1] - view[0] || 1)) * 100).toFixed(4) + "%";
}

export function createTimelines(root, infoEl, legendEl, hub, actions) {
  const lanes = {};
  for (const part of PARTS) {
    const lane = document.createElement("div");
    lane.className = "lane";
    lane.dataset.part = part;
    // The label: the part's code (untranslated, in the part's colour) as its own element,
    // then its name; a click selects the part ([ and ] jump between its boundaries).
    const label = document.createElement("div");
    label.className = "lane-label";
    label.id = `lane-label-${part}`;
    label.title = t("lane.select");
    const code = document.createElement("span");
    code.className = "part-code";
    code.textContent = part;
    code.style.background = PART_COLORS[part];
    const name = document.createElement("span");
    name.className = "part-name";
    name.textContent = partName(part).slice(part.length + 1);
    label.append(code, document.createTextNode(" "), name);
    label.addEventListener("click", () => hub.set("part", part));
    const track = document.createElement("div");
    track.className = "lane-track";
    track.setAttribute("role", "group");
    track.setAttribute("aria-labelledby", label.id);
    const content = document.createElement("div");
    content.className = "lane-content";
    const shade = document.createElement("div");
    shade.className = "loop-shade";
    shade.hidden = true;
    const cursor = document.createElement("div");
    cursor.className = "cursor";
    cursor.setAttribute("aria-hidden", "true");
    track.append(content, shade, cursor);
    lane.append(label, track);
    root.appendChild(lane);
    lanes[part] = { lane, track, content, shade, cursor, blocks: [], ticks: [] };
    track.addEventListener("dblclick", (ev) => {
      if (!hub.state.edit || ev.target.classList.contains("tick")) return;
      actions.addBoundary(part, frameAtPointer(track, ev.clientX));
    });
  }

  for (const c of [1, 2, 3, 4, 5, 6, 7, 0]) {
    const item = document.createElement("span");
    item.className = "legend-item";
    const sw = document.createElement("span");
    sw.className = "swatch";
    sw.style.background = CASE_COLORS[c];
    item.append(sw, document.createTextNode(t(`case.${c}`)));
    legendEl.appendChild(item);
  }
  {
    const item = document.createElement("span");
    item.className = "legend-item";
    const sw = document.createElement("span");
    sw.className = "swatch filled";
    item.append(sw, document.createTextNode(t("legend.filled")));
    item.title = t("lane.filled");
    legendEl.appendChild(item);
  }

  function fullView() {
    const cap = hub.state.capture;
    return [0, cap ? cap.n_frames / cap.fps : 1];
  }

  function view() {
    return hub.state.view || fullView();
  }

  /** The content over the whole take, placed so that the track shows the view. */
  function placeContent() {
    const v = view();
    const D = fullView()[1];
    const span = v[1] - v[0] || 1;
    for (const part of PARTS) {
      const c = lanes[part].content;
      c.style.left = `${((-v[0] / span) * 100).toFixed(6)}%`;
      c.style.width = `${((D / span) * 100).toFixed(6)}%`;
    }
    placeShade(hub.state.selection);
    moveCursor(hub.state.frame);
  }

  function placeShade(sel) {
    const cap = hub.state.capture;
    for (const part of PARTS) {
      const sh = lanes[part].shade;
      sh.hidden = !(cap && sel);
      if (sh.hidden) continue;
      const v = view();
      sh.style.left = pct(sel.start / cap.fps, v);
      sh.style.width = pct(v[0] + (sel.end - sel.start) / cap.fps, v);
    }
  }

  function frameAtPointer(track, clientX) {
    const r = track.getBoundingClientRect();
    const v = view();
    const time = v[0] + ((clientX - r.left) / (r.width || 1)) * (v[1] - v[0]);
    const cap = hub.state.capture;
    return nearestFrame(time, cap.fps, cap.n_frames);
  }

  function showInfo(text) {
    infoEl.textContent = text;
  }

  function laneData(part) {
    const run = hub.state.run;
    const cap = hub.state.capture;
    const pr = run && run.result && run.result.parts ? run.result.parts[part] : undefined;
    const edit = hub.state.edit;
    if (edit && edit.boundaries[part]) {
      const caseOf = new Map();
      if (pr && pr.available) pr.boundaries.forEach((b, i) => caseOf.set(b, pr.cases[i] || []));
      const bounds = edit.boundaries[part];
      return laneOf(
        { available: true, boundaries: bounds, cases: bounds.map((b) => caseOf.get(b) || []), primitives: primitivesFrom(bounds, cap.n_frames) },
        cap.fps,
        cap.n_frames,
      );
    }
    return laneOf(pr, cap.fps, cap.n_frames);
  }

  let trackWidth = 0; // cached: reading it during playback would force a layout

  function build() {
    trackWidth = 0;
    const cap = hub.state.capture;
    if (!cap) return;
    const v = fullView(); // the content spans the take; placeContent() shows the view
    const edit = hub.state.edit;
    const had = document.activeElement && document.activeElement.classList.contains("tick");
    for (const part of PARTS) {
      const L = lanes[part];
      L.content.replaceChildren();
      const data = hub.state.run ? laneData(part) : { available: false, reason: "", blocks: [], ticks: [] };
      L.lane.classList.toggle("unavailable", !data.available);
      for (const old of L.track.querySelectorAll(".lane-note")) old.remove();
      if (!data.available) {
        if (hub.state.run) {
          const p = document.createElement("span");
          p.className = "lane-note";
          p.textContent = t("lane.unavailable", { reason: serverText(data.reason) || "–" });
          p.title = p.textContent;
          L.track.insertBefore(p, L.shade);
        }
        continue;
      }
      L.blocks = data.blocks.map((b) => {
        const el = document.createElement("button");
        el.type = "button";
        el.className = "block" + (b.index % 2 ? " odd" : "");
        el.dataset.part = part;
        el.dataset.index = String(b.index);
        el.dataset.start = String(b.start);
        el.dataset.end = String(b.end);
        el.style.left = pct(b.startS, v);
        el.style.width = pct(v[0] + b.durationS, v);
        const text = t("lane.block", {
          part: partName(part),
          index: b.index + 1,
          start: b.startS.toFixed(2),
          end: b.endS.toFixed(2),
          duration: b.durationS.toFixed(2),
        });
        el.setAttribute("aria-label", text);
        el.title = text;
        el.addEventListener("mouseenter", () => showInfo(text));
        el.addEventListener("focus", () => showInfo(text));
        el.addEventListener("click", () => {
          hub.set("part", part);
          if (!hub.state.edit) actions.playPrimitive(b.start, b.end);
          else hub.set("frame", b.start);
        });
        L.content.appendChild(el);
        return el;
      });
      L.ticks = data.ticks.map((tk) => {
        const el = document.createElement(edit ? "button" : "div");
        el.className = tk.filled ? "tick filled" : "tick";
        el.dataset.part = part;
        el.dataset.frame = String(tk.frame);
        el.style.left = pct(tk.t, v);
        el.style.backgroundColor = tk.color; // a filled tick is hatched over it (CSS)
        const text =
          t("lane.tick", {
            time: tk.t.toFixed(2),
            frame: tk.frame,
            cases: tk.cases.length ? tk.cases.map((c) => t(`case.${c}`)).join(", ") : t("case.0"),
          }) + (tk.filled ? `; ${t("lane.filled")}` : "");
        el.title = text;
        if (edit) {
          el.type = "button";
          el.setAttribute("aria-label", text);
          const sel = edit.selected;
          if (sel && sel.part === part && sel.frame === tk.frame) el.classList.add("selected");
          attachDrag(el, L.track, part, tk.frame);
        } else {
          el.setAttribute("aria-hidden", "true");
        }
        el.addEventListener("mouseenter", () => showInfo(text));
        L.content.appendChild(el);
        return el;
      });
    }
    drawCompare();
    placeContent();
    // keyboard editing keeps its place: the selected tick, rebuilt, gets the focus back
    const sel = edit && edit.selected;
    if (had && sel) {
      const el = lanes[sel.part] && lanes[sel.part].content.querySelector(`button.tick[data-frame="${sel.frame}"]`);
      if (el) el.focus({ preventScroll: true });
    }
  }

  /** Where a dragged tick of `part` snaps: the cursor, the loop's ends, the other parts' boundaries. */
  function snapCandidates(part) {
    const out = [hub.state.frame];
    const sel = hub.state.selection;
    if (sel) out.push(sel.start, sel.end);
    for (const other of PARTS) {
      if (other === part || !hub.state.run) continue;
      for (const tk of laneData(other).ticks) out.push(tk.frame);
    }
    return out;
  }

  function attachDrag(el, track, part, frame) {
    el.addEventListener("pointerdown", (ev) => {
      ev.preventDefault();
      ev.stopPropagation();
      hub.set("part", part);
      actions.selectBoundary(part, frame);
      const startX = ev.clientX;
      let moved = false;
      let target = frame;
      const candidates = snapCandidates(part);
      const onMove = (e) => {
        if (Math.abs(e.clientX - startX) > 2) moved = true;
        if (!moved) return;
        const cap = hub.state.capture;
        const raw = frameAtPointer(track, e.clientX);
        const v = view();
        const tol = ((SNAP_PX / (track.clientWidth || 1)) * (v[1] - v[0]) * cap.fps);
        const s = e.shiftKey ? { frame: raw, snapped: null } : snapFrame(raw, candidates, tol, frame);
        target = s.frame;
        // selecting rebuilt the lane: the tick under the pointer is the new one
        const live = el.isConnected ? el : lanes[part].content.querySelector(`button.tick[data-frame="${frame}"]`);
        if (live) {
          live.classList.toggle("snapped", s.snapped !== null);
          live.style.left = pct(target / cap.fps, fullView());
        }
      };
      const onUp = () => {
        window.removeEventListener("pointermove", onMove);
        window.removeEventListener("pointerup", onUp);
        if (moved && target !== frame) actions.moveBoundary(part, frame, target);
      };
      window.addEventListener("pointermove", onMove);
      window.addEventListener("pointerup", onUp);
    });
    el.addEventListener("keydown", (ev) => {
      if (ev.key === "Delete" || ev.key === "Backspace") {
        ev.preventDefault();
        actions.deleteBoundary(part, frame);
      } else if (ev.key === "ArrowLeft" || ev.key === "ArrowRight") {
        ev.preventDefault();
        ev.stopPropagation();
        actions.moveBoundary(part, frame, frame + (ev.key === "ArrowLeft" ? -1 : 1));
      }
    });
  }

  // The cursor moves with a transform (compositing only): changing `left` would lay out
  // the whole track, thousands of blocks, on every frame of playback.
  // The comparison of two runs drawn over the lanes: where run B adds, removes or shifts
  // a boundary of run A (model/diff.js), a coloured mark in the upper half of the lane;
  // only while the lanes show run A or run B (over a third run the marks would mean
  // nothing there).
  function drawCompare() {
    const cap = hub.state.capture;
    const c = hub.state.compare;
    const shown = hub.state.run;
    const related = Boolean(c && shown && (c.a.id === shown.id || c.b.id === shown.id));
    const v = fullView();
    for (const part of PARTS) {
      const L = lanes[part];
      for (const old of L.content.querySelectorAll(".cmp")) old.remove();
      const d = related && cap && c.diff && c.diff[part];
      if (!d) continue;
      const s = (f) => `${(f / cap.fps).toFixed(2)} s`;
      const marks = [
        ...(d.added || []).map((f) => ["added", f, `+ ${s(f)}`]),
        ...(d.removed || []).map((f) => ["removed", f, `− ${s(f)}`]),
        ...(d.shifted || []).map((x) => ["shifted", x.to, `${s(x.from)} → ${s(x.to)}`]),
      ];
      for (const [kind, frame, label] of marks) {
        const el = document.createElement("div");
        el.className = `cmp ${kind}`;
        el.textContent = CMP_GLYPHS[kind]; // shape as well as colour (runs.css)
        el.dataset.frame = String(frame);
        el.style.left = pct(frame / cap.fps, v);
        el.title = `${t(`compare.${kind}`)}: ${label}`;
        el.setAttribute("aria-hidden", "true");
        L.content.appendChild(el);
      }
    }
  }

  function moveCursor(frame) {
    const cap = hub.state.capture;
    if (!cap) return;
    const v = view();
    if (!trackWidth) trackWidth = lanes[PARTS[0]].track.clientWidth;
    const share = (frame / cap.fps - v[0]) / (v[1] - v[0]);
    const shown = share >= 0 && share <= 1;
    const transform = `translateX(${(share * trackWidth).toFixed(1)}px)`;
    for (const part of PARTS) {
      const c = lanes[part].cursor;
      c.style.display = shown ? "" : "none";
      c.style.transform = transform;
    }
  }
  new ResizeObserver(() => {
    trackWidth = 0;
    moveCursor(hub.state.frame);
  }).observe(lanes[PARTS[0]].track);

  function markPart(part) {
    for (const p of PARTS) lanes[p].lane.classList.toggle("current", p === part);
  }

  hub.on("run", build);
  hub.on("edit", build);
  hub.on("view", placeContent);
  hub.on("selection", placeShade);
  hub.on("part", markPart);
  hub.on("capture", build);
  hub.on("frame", moveCursor);
  hub.on("compare", drawCompare);
  return { lanes, build };
}
