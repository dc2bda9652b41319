/**
 * The notation editor's lanes: one per body part, placed items as blocks on a time axis.
 * Reads `hub.state.lanes` ({items, selected}) and `frame`; every edit goes out through
 * `actions.edit(items)` (the page records it for undo) and a selection through
 * `actions.select(key)`. Symbols arrive by HTML drag and drop from the symbol library
 * (data type SYMBOL_TYPE, the palette item as JSON).
 */

import { PARTS, frameAt, move, place, spanValues, stretch, symbolName } from "./model/notation.js";
import { t } from "./i18n.js";

export const SYMBOL_TYPE = "application/x-buyofu-symbol";

export function createLanes(root, info, hub, actions) {
  let scale = 4; // pixels per frame
  let drag = null; // {key, mode: "move" | "stretch", x0, start0, length0, items0}
  const tracks = {};
  const fps = () => (hub.state.notation ? hub.state.notation.fps : 30);

  const ruler = document.createElement("div");
  ruler.className = "n-ruler";
  const rulerRow = document.createElement("div");
  rulerRow.className = "n-ruler-row";
  rulerRow.append(document.createElement("span"), ruler);
  const scroller = document.createElement("div");
  scroller.className = "n-scroll";
  const inner = document.createElement("div");
  inner.style.position = "relative";
  scroller.appendChild(inner);
  const playhead = document.createElement("div");
  playhead.className = "n-playhead";

  // one grid: labels left, the scrolling tracks right (the ruler scrolls with them)
  const labels = document.createElement("div");
  const body = document.createElement("div");
  body.className = "n-lane";
  body.style.alignItems = "start";
  body.append(labels, scroller);
  inner.appendChild(ruler);
  for (const part of PARTS) {
    const label = document.createElement("div");
    label.className = "n-lane-label";
    label.style.height = "37px";
    label.style.lineHeight = "37px";
    const b = document.createElement("b");
    b.textContent = part;
    label.append(b, document.createTextNode(t(`part.${part}`)));
    labels.appendChild(label);
    const track = document.createElement("div");
    track.className = `n-track part-${part}`;
    track.dataset.part = part;
    track.setAttribute("aria-label", t("notation.laneOf", { part: t(`part.${part}`) }));
    inner.appendChild(track);
    tracks[part] = track;
    wireDrop(track, part);
  }
  const rulerLabel = document.createElement("div");
  rulerLabel.className = "n-lane-label";
  rulerLabel.style.height = "18px";
  labels.prepend(rulerLabel);
  inner.appendChild(playhead);
  root.replaceChildren(body);

  function width() {
    const items = hub.state.lanes ? hub.state.lanes.items : [];
    const last = items.reduce((m, i) => Math.max(m, i.start + i.length), 0);
    const m = hub.state.motion ? hub.state.motion.nFrames : 0;
    return Math.max(scroller.clientWidth || 600, (Math.max(last, m) + fps() * 4) * scale);
  }

  function render() {
    const st = hub.state.lanes || { items: [], selected: null };
    const w = width();
    inner.style.width = `${w}px`;
    const sec = fps() * scale;
    ruler.replaceChildren();
    const every = sec < 40 ? 5 : sec < 80 ? 2 : 1;
    for (let s = 0; s * sec < w; s += every) {
      const span = document.createElement("span");
      span.style.left = `${s * sec}px`;
      span.textContent = `${s} s`;
      ruler.appendChild(span);
    }
    for (const part of PARTS) {
      const track = tracks[part];
      track.style.setProperty("--sec", `${sec}px`);
      track.replaceChildren();
      for (const item of st.items.filter((i) => i.part === part)) track.appendChild(block(item, st.selected));
    }
    drawPlayhead(hub.state.frame);
  }

  function block(item, selected) {
    const el = document.createElement("div");
    el.className = `n-item${item.unknown ? " unknown" : ""}${item.key === selected ? " selected" : ""}`;
    el.dataset.key = item.key;
    el.style.left = `${item.start * scale}px`;
    el.style.width = `${Math.max(6, item.length * scale)}px`;
    const name = item.symbol ? symbolName(item.symbol, document.body.dataset.lang) : item.unknown ? t("notation.unknown") : t("notation.primitive");
    el.textContent = name;
    const code = item.symbol && item.symbol.code !== name ? ` (${item.symbol.code})` : "";
    el.title = `${name}${code} · ${t("notation.itemSpan", spanValues(item, fps()))}`;
    el.setAttribute("role", "button");
    el.setAttribute("aria-pressed", item.key === selected ? "true" : "false");
    const grip = document.createElement("span");
    grip.className = "grip";
    grip.setAttribute("aria-label", t("notation.stretch"));
    el.appendChild(grip);
    el.addEventListener("pointerdown", (ev) => {
      ev.preventDefault();
      ev.stopPropagation();
      actions.select(item.key);
      const items0 = hub.state.lanes.items;
      drag = { key: item.key, mode: ev.target === grip ? "stretch" : "move", x0: ev.clientX, start0: item.start, length0: item.length, items0, items: items0 };
      window.addEventListener("pointermove", onMove);
      window.addEventListener("pointerup", onUp, { once: true });
    });
    return el;
  }

  function onMove(ev) {
    if (!drag) return;
    const d = (ev.clientX - drag.x0) / scale;
    drag.items = drag.mode === "move" ? move(drag.items0, drag.key, drag.start0 + d) : stretch(drag.items0, drag.key, drag.length0 + d);
    const item = drag.items.find((i) => i.key === drag.key);
    const el = root.querySelector(`.n-item[data-key="${drag.key}"]`);
    if (el && item) {
      el.style.left = `${item.start * scale}px`;
      el.style.width = `${Math.max(6, item.length * scale)}px`;
      info.textContent = t("notation.itemSpan", spanValues(item, fps()));
    }
  }

  function onUp() {
    window.removeEventListener("pointermove", onMove);
    const d = drag;
    drag = null;
    if (d && d.items !== d.items0) actions.edit(d.items);
  }

  function wireDrop(track, part) {
    track.addEventListener("dragover", (ev) => {
      if (!ev.dataTransfer.types.includes(SYMBOL_TYPE)) return;
      ev.preventDefault();
      ev.dataTransfer.dropEffect = "copy";
      track.classList.add("over");
    });
    track.addEventListener("dragleave", () => track.classList.remove("over"));
    track.addEventListener("drop", (ev) => {
      track.classList.remove("over");
      const raw = ev.dataTransfer.getData(SYMBOL_TYPE);
      if (!raw) return;
      ev.preventDefault();
      const sym = JSON.parse(raw);
      if (!sym.usable) {
        info.textContent = t("notation.refused", { code: sym.code, why: sym.refusal || "" });
        return;
      }
      if (sym.part !== part) {
        info.textContent = t("notation.wrongLane", { code: sym.code, part: t(`part.${sym.part}`) });
        return;
      }
      const x = ev.clientX - track.getBoundingClientRect().left;
      const items = hub.state.lanes.items;
      const next = place(items, part, frameAt(x, scale), sym.length || fps(), {
        symbol: { id: sym.id, code: sym.code, title_en: sym.title_en, title_ja: sym.title_ja },
        primitive: null,
      }, Math.round(10 / scale));
      if (next === items) info.textContent = t("notation.occupied");
      else actions.edit(next);
    });
    track.addEventListener("pointerdown", (ev) => {
      if (ev.target !== track) return;
      actions.select(null);
      const x = ev.clientX - track.getBoundingClientRect().left;
      const m = hub.state.motion;
      if (m) hub.set("frame", Math.min(m.nFrames - 1, frameAt(x, scale)));
    });
  }

  function drawPlayhead(f) {
    playhead.style.left = `${(f || 0) * scale}px`;
  }

  hub.on("lanes", render);
  hub.on("notation", render);
  hub.on("motion", render);
  hub.on("frame", (f) => {
    drawPlayhead(f);
    if (hub.state.playing) {
      const x = f * scale;
      if (x < scroller.scrollLeft || x > scroller.scrollLeft + scroller.clientWidth - 20) scroller.scrollLeft = Math.max(0, x - 40);
    }
  });
  window.addEventListener("resize", render);
  return {
    setScale(s) {
      scale = s;
      render();
    },
    render,
  };
}
