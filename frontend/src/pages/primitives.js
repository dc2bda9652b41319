/**
 * The primitive library: every primitive of the captures' current runs, filtered by
 * part, symbol, genre, performer, capture and duration (filters in the page URL);
 * symbols found by code or title. The player plays one primitive alone (looped) or a
 * symbol's members one after another; "Similar" lists a primitive's nearest ones
 * (similar.js), each playable in the same player.
 */

import * as api from "../api.js";
import { playPrimitive, playSequence } from "../clip.js";
import { partName, t } from "../i18n.js";
import { pageCount } from "../model/query.js";
import {
  LIBRARY_FILTERS,
  checkLibraryFilters,
  libraryFromParams,
  libraryToParams,
  primitiveQuery,
  spanText,
  symbolTitle,
} from "../model/symbols.js";
import { mountSimilar } from "../similar.js";
import { button, el } from "../symbols/dom.js";

const $ = (id) => document.getElementById(id);
const PARTS = ["HD", "BD", "RAM", "LAM", "LG"];
const PAGE_SIZE = 20;
const lang = document.documentElement.lang === "ja" ? "ja" : "en";
const form = $("lib-filters");
let view = libraryFromParams(location.search);
let clip = null;

for (const p of PARTS) {
  const o = el("option", "", partName(p));
  o.value = p;
  $("l-part").appendChild(o);
}

const similar = mountSimilar($("l-similar"), { onPlay: (p) => playOne(p) });

function caption(p) {
  return `${p.capture_title || String(p.capture).slice(0, 8)} · ${p.part} · ${spanText(p)}`;
}

// what the player holds, said as playing or as paused (it said "Playing" while paused)
let now = null; // {kind: "one" | "symbol", vars}
let playing = false;
function sayNow(next = now) {
  now = next;
  if (!now) return;
  const key = now.kind === "one" ? (playing ? "lib.playingOne" : "lib.pausedOne") : playing ? "lib.playingSymbol" : "lib.pausedSymbol";
  $("l-now").textContent = t(key, now.vars);
  $("l-now").dataset.state = playing ? "playing" : "paused";
}

function setPlayer(c, next) {
  if (clip) clip.destroy();
  clip = c;
  playing = true;
  $("l-toggle").disabled = false;
  $("l-toggle").hidden = false; // shown once there is something to pause
  $("l-toggle").textContent = t("player.pause");
  sayNow(next);
}

function playOne(p) {
  setPlayer(playPrimitive($("l-clip"), p), { kind: "one", vars: { what: caption(p) } });
  $("l-clip").dataset.primitive = p.id;
  delete $("l-clip").dataset.symbol;
}

async function playSymbol(sym) {
  $("l-now").textContent = t("similar.loading");
  try {
    const members = await api.symbolMembers(sym.id);
    if (!members.length) {
      $("l-now").textContent = t("symbol.noMembers");
      return;
    }
    const title = `${sym.code} ${symbolTitle(sym, lang)}`;
    const vars = (i, p) => ({ title, i: i + 1, n: members.length, what: caption(p) });
    const c = playSequence($("l-clip"), members, {
      onItem: (i, p) => sayNow({ kind: "symbol", vars: vars(i, p) }),
    });
    setPlayer(c, { kind: "symbol", vars: vars(0, members[0]) });
    $("l-clip").dataset.symbol = sym.id;
    $("l-clip").dataset.members = String(members.length);
    delete $("l-clip").dataset.primitive;
  } catch (err) {
    $("l-now").textContent = err.message;
  }
}

$("l-toggle").addEventListener("click", () => {
  if (!clip) return;
  playing = clip.toggle();
  $("l-toggle").textContent = playing ? t("player.pause") : t("player.play");
  sayNow();
});

// --- symbols: search by code or title ---

function symbolCard(sym) {
  const li = el("li", "symbol-card");
  li.dataset.symbol = sym.id;
  const h = el("h3");
  const a = el("a", "mono code", sym.code);
  a.href = `/symbols/${sym.id}/`;
  h.append(a);
  const named = symbolTitle(sym, lang);
  const title = named === sym.code ? el("p", "untitled", t("lib.noTitle")) : el("p", "", named);
  const meta = el("p", "meta", t("lib.symbolMeta", { part: partName(sym.part), n: sym.n_members }));
  const play = button(t("lib.playMembers"), () => playSymbol(sym));
  play.dataset.action = "play-members";
  const show = button(t("lib.showPrimitives"), () => {
    view = { ...view, filters: { ...view.filters, symbol: sym.id, part: sym.part }, page: 1 };
    fillForm();
    loadPrimitives();
  });
  li.append(h, title, meta, el("div", "controls"));
  li.lastChild.append(play, show);
  return li;
}

// a later request wins: an answer to an earlier one that comes late is dropped
let symbolsAsked = 0;
let primitivesAsked = 0;

async function loadSymbols() {
  const mine = (symbolsAsked += 1);
  const q = new URLSearchParams({ page_size: "12" });
  if (view.q) q.set("q", view.q);
  if (view.filters.part) q.set("part", view.filters.part);
  const status = $("symbols-status");
  try {
    const body = await api.listSymbols(q);
    if (mine !== symbolsAsked) return;
    $("symbols").replaceChildren(...body.results.map(symbolCard));
    status.textContent = body.count
      ? t("lib.symbolsCount", { n: body.count, shown: body.results.length })
      : view.q
        ? t("lib.noSymbolsFound", { q: view.q })
        : t("lib.noSymbols");
    document.body.dataset.symbols = String(body.results.length);
  } catch (err) {
    if (mine === symbolsAsked) status.textContent = err.message;
  }
}

// symbols of the filter's select: the first 200 the reader may see, by code
async function fillSymbolSelect() {
  try {
    const body = await api.listSymbols(new URLSearchParams({ page_size: "200", ordering: "code" }));
    const sel = $("l-symbol");
    for (const s of body.results) {
      const o = el("option", "", `${s.code} ${symbolTitle(s, lang)}`);
      o.value = s.id;
      sel.appendChild(o);
    }
    if (view.filters.symbol) sel.value = view.filters.symbol;
  } catch {
    // the list still works without the select
  }
}

async function fillCaptureSelect() {
  try {
    const caps = await api.allCaptures();
    const sel = $("l-capture");
    for (const c of caps) {
      const o = el("option", "", c.title || c.original_name || t("library.untitled"));
      o.value = c.id;
      sel.appendChild(o);
    }
    if (view.filters.capture) sel.value = view.filters.capture;
  } catch {
    // as above
  }
}

// --- primitives ---

function fillForm() {
  for (const k of LIBRARY_FILTERS) if (form.elements[k]) form.elements[k].value = view.filters[k] || "";
  $("q").value = view.q || "";
}

function row(p) {
  const tr = el("tr");
  tr.dataset.primitive = p.id;
  const cap = el("a", "", p.capture_title || String(p.capture).slice(0, 8));
  cap.href = `/captures/${p.capture}/`;
  const capTd = el("td");
  capTd.appendChild(cap);
  const symTd = el("td", "code-cell");
  if (p.symbol) {
    const a = el("a", "mono code", p.symbol.code);
    a.title = p.symbol.code;
    a.href = `/symbols/${p.symbol.id}/`;
    symTd.appendChild(a);
  } else {
    symTd.appendChild(el("span", "meta", "—"));
  }
  const actions = el("td", "actions");
  const play = button(t("clip.play"), () => playOne(p));
  play.dataset.action = "play";
  const sim = button(t("lib.similar"), () => {
    similar.show(p);
    view = { ...view, primitive: p.id };
    history.replaceState(null, "", `?${libraryToParams(view)}`);
  });
  sim.dataset.action = "similar";
  actions.append(play, " ", sim);
  tr.append(el("td", "", partName(p.part)), capTd, el("td", "mono", spanText(p)), symTd, actions);
  return tr;
}

async function loadPrimitives() {
  history.replaceState(null, "", libraryToParams(view).toString() ? `?${libraryToParams(view)}` : location.pathname);
  const status = $("l-status");
  const bad = checkLibraryFilters(view.filters);
  if (bad) {
    status.textContent = t(bad.key);
    form.elements[bad.field].focus();
    return;
  }
  const mine = (primitivesAsked += 1);
  try {
    const body = await api.listPrimitives(primitiveQuery(view.filters, view.page, PAGE_SIZE));
    if (mine !== primitivesAsked) return;
    $("l-rows").replaceChildren(...body.results.map(row));
    const pages = pageCount(body.count, PAGE_SIZE);
    status.textContent = body.count ? t("lib.count", { n: body.count }) : t("lib.empty");
    $("l-page").textContent = t("library.page", { page: view.page, pages });
    $("l-prev").disabled = view.page <= 1;
    $("l-next").disabled = view.page >= pages;
    document.body.dataset.loaded = "true";
  } catch (err) {
    if (mine !== primitivesAsked) return;
    status.textContent = err.message;
    if (err.status === 404 && view.page > 1) {
      view.page = 1;
      loadPrimitives();
    }
  }
}

form.addEventListener("submit", (ev) => {
  ev.preventDefault();
  const filters = {};
  for (const [k, v] of new FormData(form).entries()) if (String(v).trim()) filters[k] = String(v).trim();
  view = { ...view, filters, page: 1 };
  loadPrimitives();
  loadSymbols();
});
form.addEventListener("reset", () => {
  setTimeout(() => {
    view = { ...view, filters: {}, page: 1 };
    loadPrimitives();
    loadSymbols();
  });
});
$("sym-search").addEventListener("submit", (ev) => {
  ev.preventDefault();
  view = { ...view, q: $("q").value.trim() };
  history.replaceState(null, "", `?${libraryToParams(view)}`);
  loadSymbols();
});
$("l-prev").addEventListener("click", () => {
  view.page -= 1;
  loadPrimitives();
});
$("l-next").addEventListener("click", () => {
  view.page += 1;
  loadPrimitives();
});

fillForm();
fillSymbolSelect();
fillCaptureSelect();
loadSymbols();
loadPrimitives();
// from a symbol's page: the similar list of one primitive (the list API has no single item)
if (view.primitive) similar.show({ id: view.primitive });
window.buyofu = { playOne, playSymbol };
