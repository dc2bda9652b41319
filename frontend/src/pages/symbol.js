/**
 * A symbol's page: its code, titles and descriptions in both languages, its part and
 * exemplar, its members playing one after another (clip.js), the member list (each one
 * playable alone), and its history (who did what, when). The owner may edit it.
 */

import * as api from "../api.js";
import { playPrimitive, playSequence } from "../clip.js";
import { partName, t } from "../i18n.js";
import { historyMessage, shownHistory, spanText, symbolTitle } from "../model/symbols.js";
import { button, el, when } from "../symbols/dom.js";

const $ = (id) => document.getElementById(id);
const root = $("symbol");
const id = root.dataset.symbolId;
const lang = document.documentElement.lang === "ja" ? "ja" : "en";
let clip = null;
let members = [];

function showError(message, withLogin) {
  const e = $("y-error");
  e.hidden = false;
  e.textContent = message + " ";
  if (withLogin) {
    const a = el("a", "", t("capture.signIn"));
    a.href = `/accounts/login/?next=${encodeURIComponent(location.pathname)}`;
    e.appendChild(a);
  }
}

function nowPlaying(i, p) {
  $("y-now").textContent = t("symbol.nowPlaying", { i: i + 1, n: members.length, what: `${p.capture_title || ""} · ${spanText(p)}` });
  for (const tr of $("y-members").querySelectorAll("tr")) tr.classList.toggle("playing", tr.dataset.primitive === p.id);
}

function playAll() {
  if (clip) clip.destroy();
  if (!members.length) {
    $("y-now").textContent = t("symbol.noMembers");
    return;
  }
  clip = playSequence($("y-player"), members, { onItem: nowPlaying });
  $("y-toggle").textContent = t("player.pause");
}

function playOne(p) {
  if (clip) clip.destroy();
  clip = playPrimitive($("y-player"), p);
  $("y-now").textContent = t("symbol.playingOne", { what: `${p.capture_title || ""} · ${spanText(p)}` });
  $("y-toggle").textContent = t("player.pause");
}

$("y-all").addEventListener("click", playAll);
$("y-toggle").addEventListener("click", () => {
  if (!clip) return;
  $("y-toggle").textContent = clip.toggle() ? t("player.pause") : t("player.play");
});

const baseTitle = document.title;

function about(sym) {
  // the title is the heading; the code (long: genre-who-when-what-show-times) under it,
  // once (a symbol without a title is headed by its code)
  const title = symbolTitle(sym, lang);
  $("y-title").textContent = title;
  $("y-code").textContent = title === sym.code ? "" : `${sym.code} ·`;
  document.title = `${title} · ${baseTitle}`; // once: about() runs again after each edit
  $("y-meta").textContent = t("symbol.meta", { part: partName(sym.part), n: sym.n_members, owner: sym.owner || "", visibility: t(`visibility.${sym.visibility}`) });
  const rows = [
    [t("symbol.code"), sym.code, "mono"],
    [t("symbol.part"), partName(sym.part)],
    [t("gallery.titleJa"), sym.title_ja || "—", "", "ja"],
    [t("gallery.titleEn"), sym.title_en || "—", "", "en"],
    [t("symbol.descriptionJa"), sym.description_ja || "—", "", "ja"],
    [t("symbol.descriptionEn"), sym.description_en || "—", "", "en"],
    [t("symbol.exemplar"), sym.exemplar ? `${sym.exemplar.capture_title || ""} · ${spanText(sym.exemplar)}` : "—"],
    [t("symbol.updated"), when(sym.updated_at)],
  ];
  const dl = $("y-about");
  dl.replaceChildren();
  for (const [k, v, cls, l] of rows) {
    const dd = el("dd", cls || "", v);
    if (l) dd.lang = l;
    dl.append(el("dt", "", k), dd);
  }
  const user = document.body.dataset.user;
  const form = $("y-edit");
  $("y-edit-box").hidden = !user || user !== sym.owner;
  for (const k of ["code", "title_ja", "title_en", "description_ja", "description_en"]) form.elements[k].value = sym[k] || "";
}

$("y-edit").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const f = ev.target.elements;
  const body = {};
  for (const k of ["code", "title_ja", "title_en", "description_ja", "description_en"]) body[k] = f[k].value.trim();
  $("y-edit-status").textContent = t("gallery.working");
  try {
    const sym = await api.updateSymbol(id, body);
    about(sym);
    $("y-edit-status").textContent = t("symbol.saved");
    renderHistory(await api.symbolHistory(id));
  } catch (err) {
    $("y-edit-status").textContent = err.message;
  }
});

function renderMembers() {
  const body = $("y-members");
  body.replaceChildren();
  members.forEach((p, i) => {
    const tr = el("tr");
    tr.dataset.primitive = p.id;
    const a = el("a", "", p.capture_title || String(p.capture).slice(0, 8));
    a.href = `/captures/${p.capture}/`;
    const td = el("td");
    td.appendChild(a);
    const actions = el("td");
    const b = button(t("clip.playAlone"), () => playOne(p));
    b.setAttribute("aria-label", t("symbol.playMember", { n: i + 1 }));
    const lib = el("a", "", t("symbol.similar"));
    lib.href = `/primitives/?primitive=${p.id}`;
    actions.append(b, " ", lib);
    tr.append(el("td", "mono", String(i + 1)), td, el("td", "mono", spanText(p)), actions);
    body.appendChild(tr);
  });
}

// a history entry names the fields in the page's words (it said "title_en: …")
const FIELD_WORDS = {
  code: "symbol.code",
  title_ja: "gallery.titleJa",
  title_en: "gallery.titleEn",
  description_ja: "symbol.descriptionJa",
  description_en: "symbol.descriptionEn",
  exemplar: "symbol.exemplar",
  visibility: "symbol.visibility",
};
function fieldName(k) {
  return FIELD_WORDS[k] ? t(FIELD_WORDS[k]) : k;
}

function renderHistory(events) {
  const body = $("y-history");
  body.replaceChildren();
  for (const ev of shownHistory(events)) {
    const { key, vars } = historyMessage(ev, fieldName);
    const tr = el("tr");
    tr.dataset.kind = ev.kind;
    tr.append(el("td", "mono", when(ev.at)), el("td", "", vars.actor || "—"), el("td", "", t(key, vars)));
    body.appendChild(tr);
  }
  if (!events.length) body.appendChild(el("tr")).appendChild(el("td", "meta", t("symbol.noHistory")));
}

(async () => {
  try {
    const [sym, mem, events] = await Promise.all([api.getSymbol(id), api.symbolMembers(id), api.symbolHistory(id)]);
    members = mem;
    about(sym);
    renderMembers();
    renderHistory(events);
    playAll();
    root.dataset.ready = "true";
  } catch (err) {
    if (err.status === 404) showError(t("symbol.notFound"), !document.body.dataset.user);
    else showError(t("symbol.loadError", { error: err.message }));
    root.dataset.ready = "error";
  }
})();
