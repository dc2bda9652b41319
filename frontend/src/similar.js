/**
 * "Similar primitives": the nearest primitives of one (GET /api/primitives/{id}/similar/),
 * each playable. Two ways to use it:
 *
 * - mountSimilar(container, {onPlay}) → {show(primitive), clear()}: the list for a given
 *   primitive; `onPlay(primitive)` plays one (default: a small looped clip in the panel).
 * - mountSimilarPanel(container, hub): for the capture page. It follows the hub's `run`
 *   and `selection` (a clicked block in the lanes) and lists the primitives similar to
 *   the primitive of that range, in the part chosen in the panel.
 */

import * as api from "./api.js";
import { playPrimitive } from "./clip.js";
import { partName, t } from "./i18n.js";
import { spanText } from "./model/symbols.js";

const PARTS = ["HD", "BD", "RAM", "LAM", "LG"];

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

/** A short line naming a primitive: capture title, part, span. */
export function primitiveCaption(p) {
  const title = p.capture_title || String(p.capture).slice(0, 8);
  return `${title} · ${p.part} · ${spanText(p)}`;
}

export function mountSimilar(container, { onPlay = null, k = 20, heading = true } = {}) {
  container.classList.add("similar");
  const h = el("h3", "", t("similar.heading"));
  const status = el("p", "meta", "");
  status.setAttribute("role", "status");
  status.setAttribute("aria-live", "polite");
  const list = el("ol", "similar-list");
  const own = el("div", "clip-small similar-clip");
  own.hidden = true;
  container.replaceChildren(...(heading ? [h] : []), status, own, list);
  let clip = null;
  let token = 0;

  function play(p) {
    if (onPlay) return onPlay(p);
    own.hidden = false;
    if (clip) clip.destroy();
    clip = playPrimitive(own, p);
    return clip;
  }

  async function show(primitive) {
    const mine = (token += 1);
    list.replaceChildren();
    status.textContent = t("similar.loading");
    container.dataset.primitive = primitive.id;
    delete container.dataset.loaded;
    try {
      const rows = await api.similarPrimitives(primitive.id, k);
      if (mine !== token) return;
      const what = primitive.start_s === undefined ? t("similar.thisOne") : primitiveCaption(primitive);
      status.textContent = rows.length ? t("similar.of", { what }) : t("similar.none");
      for (const [i, row] of rows.entries()) {
        const li = el("li", "similar-item");
        li.dataset.primitive = row.primitive.id;
        const text = el("span", "", primitiveCaption(row.primitive));
        const dist = el("span", "mono meta", t("similar.distance", { d: Number(row.distance).toFixed(3) }));
        const sym = row.primitive.symbol ? el("a", "mono code", row.primitive.symbol.code) : null;
        if (sym) sym.href = `/symbols/${row.primitive.symbol.id}/`;
        const btn = el("button", "", t("clip.play"));
        btn.type = "button";
        btn.setAttribute("aria-label", t("similar.playOne", { n: i + 1 }));
        btn.addEventListener("click", () => play(row.primitive));
        li.append(btn, " ", text, " ", dist);
        if (sym) li.append(" ", sym);
        list.appendChild(li);
      }
      container.dataset.loaded = String(rows.length);
    } catch (err) {
      if (mine !== token) return;
      status.textContent = t("similar.error", { error: err.message });
      container.dataset.loaded = "error";
    }
  }

  function clear() {
    token += 1;
    list.replaceChildren();
    status.textContent = t("similar.pick");
    own.hidden = true;
    if (clip) clip.destroy();
    clip = null;
  }

  clear();
  return { show, clear };
}

/** The capture page's panel: the primitive of the hub's selection in the chosen part. */
export function mountSimilarPanel(container, hub) {
  const head = el("h2", "", t("similar.heading"));
  const row = el("div", "controls");
  const label = el("label", "", t("similar.part"));
  const select = el("select");
  select.id = "similar-part";
  label.htmlFor = select.id;
  for (const p of PARTS) {
    const o = el("option", "", partName(p));
    o.value = p;
    select.appendChild(o);
  }
  select.value = "RAM";
  row.append(label, select);
  const body = el("div");
  container.replaceChildren(head, row, body);
  const panel = mountSimilar(body, { heading: false });

  async function update() {
    const run = hub.state.run;
    const sel = hub.state.selection;
    if (!run || !sel) return panel.clear();
    // the block clicked may be in any lane: the chosen part first, then the others
    const order = [select.value, ...PARTS.filter((p) => p !== select.value)];
    try {
      for (const part of order) {
        const q = new URLSearchParams({ run: run.id, part, page_size: "200" });
        const page = await api.listPrimitives(q);
        const found = page.results.find((p) => p.start_frame === sel.start && p.end_frame === sel.end);
        if (found) {
          select.value = part;
          return panel.show(found);
        }
      }
      panel.clear();
    } catch {
      panel.clear();
    }
  }
  hub.on("selection", update);
  hub.on("run", update);
  select.addEventListener("change", update);
  return { update };
}
