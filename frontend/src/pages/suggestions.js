/**
 * The suggestion gallery: ask for suggested symbols (a part, some captures), watch the
 * clustering's progress, cancel; then each suggested cluster as a gallery of its
 * primitives playing side by side (clip.js). A curator confirms a cluster as a symbol,
 * renames it (Japanese and English titles), splits it, merges two, or moves members.
 * Before a confirmation those edits are drafts (model/symbols.js) stored with the
 * suggestion as its working copy (PATCH after every edit, one at a time, at the revision
 * last read), so a reload or another browser shows them; a reset goes back to the
 * method's suggestion. After a confirmation edits go to the symbol endpoints and into
 * the symbol's history.
 */

import * as api from "../api.js";
import { playPrimitive } from "../clip.js";
import { partName, serverText, t } from "../i18n.js";
import {
  confirmRequest,
  draftLabel,
  draftsOf,
  mergeDrafts,
  moveMembers,
  nameDraft,
  spanText,
  splitDraft,
  symbolTitle,
  withoutMembers,
  workingFromDrafts,
} from "../model/symbols.js";
import { button, el, errorText, field, when } from "../symbols/dom.js";

const $ = (id) => document.getElementById(id);
const PARTS = ["HD", "BD", "RAM", "LAM", "LG"];
const SHOWN = 12; // clips shown per cluster before "show all"
const lang = document.documentElement.lang === "ja" ? "ja" : "en";

const state = {
  captures: [],
  suggestion: null,
  drafts: [],
  revision: 0, // the working copy's revision the drafts were read or saved at
  saving: Promise.resolve(), // the saves, one after another
  symbols: {}, // id → symbol record
  members: {}, // symbol id → its members (the server's)
  showAll: new Set(), // draft keys showing every clip
  clips: [],
  polling: null,
};
window.buyofu = { state };

// --- asking for suggestions ---

for (const p of PARTS) {
  const o = el("option", "", partName(p));
  o.value = p;
  $("s-part").appendChild(o);
}
$("s-part").value = "RAM";

function renderCaptures() {
  const needle = $("s-filter").value.trim().toLowerCase();
  const list = $("s-captures");
  const checked = new Set([...list.querySelectorAll("input:checked")].map((i) => i.value));
  list.replaceChildren();
  for (const c of state.captures) {
    const title = c.title || c.original_name || t("library.untitled");
    const li = el("li");
    li.hidden = Boolean(needle) && !title.toLowerCase().includes(needle);
    const input = el("input");
    input.type = "checkbox";
    input.value = c.id;
    input.id = `cap-${c.id}`;
    input.checked = checked.has(c.id);
    const label = el("label", "", title);
    label.htmlFor = input.id;
    const meta = el("span", "meta", ` ${c.performer_name || c.performer_romanized || ""} ${c.genre || ""}`);
    li.append(input, label, meta);
    list.appendChild(li);
  }
  countChosen();
}

function chosenCaptures() {
  return [...$("s-captures").querySelectorAll("input:checked")].map((i) => i.value);
}

function countChosen() {
  $("s-count").textContent = t("suggest.chosen", { n: chosenCaptures().length, total: state.captures.length });
}

$("s-captures").addEventListener("change", countChosen);
$("s-filter").addEventListener("input", renderCaptures);
$("s-all").addEventListener("click", () => {
  for (const i of $("s-captures").querySelectorAll("li:not([hidden]) input")) i.checked = true;
  countChosen();
});
$("s-none").addEventListener("click", () => {
  for (const i of $("s-captures").querySelectorAll("input")) i.checked = false;
  countChosen();
});

$("suggest-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const captures = chosenCaptures();
  if (!captures.length) {
    $("s-status").textContent = t("suggest.noCaptures");
    return;
  }
  const body = { part: $("s-part").value, captures };
  const n = $("s-n").value.trim();
  if (n) body.n_symbols = Number(n);
  $("s-start").disabled = true;
  try {
    const started = await api.startSuggestion(body);
    openSuggestion(started.id).catch((err) => ($("s-status").textContent = err.message));
    loadEarlier();
  } catch (err) {
    $("s-status").textContent = t("suggest.refused", { error: err.message });
    $("s-start").disabled = false;
  }
});

$("s-cancel").addEventListener("click", async () => {
  if (!state.suggestion) return;
  $("s-cancel").disabled = true;
  try {
    await api.cancelSuggestion(state.suggestion.id);
    $("s-status").textContent = t("suggest.canceling");
  } catch (err) {
    $("s-status").textContent = err.message;
    $("s-cancel").disabled = false;
  }
});

function showProgress(s) {
  state.suggestion = s;
  const running = s.status === "queued" || s.status === "running";
  const bar = $("s-progress");
  bar.hidden = !running && s.status !== "succeeded";
  bar.value = s.status === "succeeded" ? 1 : Number(s.progress) || 0;
  $("s-cancel").hidden = !running;
  $("s-cancel").disabled = false;
  $("s-start").disabled = running;
  const pct = Math.round((Number(s.progress) || 0) * 100);
  let text;
  if (running) text = t("suggest.progress", { status: t(`status.${s.status}`), pct });
  else if (s.status === "succeeded") text = t("suggest.done", { n: s.result ? s.result.n_symbols : 0 });
  else if (s.status === "failed") text = t("suggest.failed", { error: s.error || "" });
  else text = t("suggest.canceled");
  $("s-status").textContent = text;
  document.body.dataset.suggestion = s.status;
}

/** Show a suggestion: poll it while it runs, then its gallery. */
async function openSuggestion(id) {
  const stamp = (state.polling = Symbol("poll"));
  history.replaceState(null, "", `?suggestion=${id}`);
  $("gallery-section").hidden = true;
  destroyClips();
  let watched = false; // seen queued or running: the earlier list's line is out of date
  const s = await api.waitForSuggestion(
    id,
    (x) => {
      if (stamp !== state.polling) return;
      watched = watched || x.status === "queued" || x.status === "running";
      showProgress(x);
    },
    700,
    () => stamp !== state.polling,
  );
  if (stamp !== state.polling) return;
  showProgress(s);
  if (watched) loadEarlier();
  if (s.status === "succeeded") {
    $("ask").open = false; // the galleries get the screen; the form is one click away
    await startGallery(s);
  }
}

// --- earlier suggestions ---

async function loadEarlier() {
  const list = $("s-earlier");
  try {
    const rows = await api.listSuggestions();
    list.replaceChildren();
    if (!rows.length) list.appendChild(el("li", "meta", t("suggest.noneYet")));
    for (const s of rows) {
      const li = el("li");
      const n = s.result ? s.result.n_symbols : s.n_symbols;
      const vars = { part: partName(s.part), when: when(s.created_at), status: t(`status.${s.status}`), n };
      const b = button(
        n === null || n === undefined ? t("suggest.earlierItemNoN", vars) : t("suggest.earlierItem", vars),
        () => openSuggestion(s.id).catch((err) => ($("s-status").textContent = err.message)),
        "link",
      );
      b.dataset.suggestion = s.id;
      li.appendChild(b);
      list.appendChild(li);
    }
  } catch (err) {
    list.replaceChildren(el("li", "error", err.message));
  }
}

// --- the gallery ---

async function startGallery(s) {
  state.suggestion = s;
  state.drafts = draftsOf(s);
  state.revision = s.working_revision || 0;
  state.symbols = {};
  state.members = {};
  const gone = [];
  await Promise.all(
    state.drafts
      .filter((d) => d.symbol)
      .map((d) =>
        refreshSymbol(d.symbol).catch((err) => {
          // merged into another symbol (or deleted) since: its members are there now
          if (err.status === 404) gone.push(d.key);
          else throw err;
        }),
      ),
  );
  state.drafts = state.drafts.filter((d) => !gone.includes(d.key));
  $("gallery-section").hidden = false;
  showSaved(s);
  render();
}

/** "Your edits, saved …" or "the method's suggestion as it came"; the reset button. */
function showSaved(s) {
  const edited = Boolean(s.working);
  $("g-saved").textContent = edited
    ? t("gallery.saved", { when: when(s.working.edited_at), who: s.working.edited_by || "" })
    : t("gallery.unedited");
  $("g-reset").hidden = !edited;
  document.body.dataset.saved = String(state.revision);
}

/** Store the drafts as the suggestion's working copy, after the saves before it. A save
 * refused because another browser saved first (409) reads the server's copy instead. */
function save() {
  const id = state.suggestion.id;
  const run = state.saving.then(async () => {
    try {
      const s = await api.saveWorking(id, workingFromDrafts(state.drafts), state.revision);
      state.revision = s.working_revision;
      state.suggestion = s;
      showSaved(s);
    } catch (err) {
      if (err.status !== 409) throw err;
      await startGallery(await api.getSuggestion(id));
      throw Object.assign(new Error(""), { key: "gallery.err.changedElsewhere" });
    }
  });
  state.saving = run.catch(() => {});
  return run;
}

/** Read the suggestion again (after a confirm, the server changed its working copy). */
async function reread() {
  const s = await api.getSuggestion(state.suggestion.id);
  state.suggestion = s;
  const known = state.symbols;
  const members = state.members;
  state.drafts = draftsOf(s);
  state.revision = s.working_revision || 0;
  state.symbols = known;
  state.members = members;
  showSaved(s);
}

$("g-reset").addEventListener("click", () => {
  if (!window.confirm(t("gallery.resetAsk"))) return;
  act(async () => {
    await state.saving;
    const s = await api.saveWorking(state.suggestion.id, null, state.revision);
    await startGallery(s);
  }, t("gallery.resetDone"));
});

/** The server's word on a confirmed symbol (its record and members). */
async function refreshSymbol(id) {
  const [sym, members] = await Promise.all([api.getSymbol(id), api.symbolMembers(id)]);
  state.symbols[id] = sym;
  state.members[id] = members;
}

function destroyClips() {
  for (const c of state.clips) c.destroy();
  state.clips = [];
}

function membersOf(d) {
  return d.symbol ? state.members[d.symbol] || [] : d.members;
}

function cardTitle(d) {
  if (d.noise) return t("gallery.noise");
  if (d.symbol && state.symbols[d.symbol]) return symbolTitle(state.symbols[d.symbol], lang);
  return t("gallery.cluster", { n: draftLabel(d) });
}

function say(text) {
  $("g-status").textContent = text;
}

/** The server's reason for refusing the working copy's field `path`
 * (`working.clusters.3.code`), translated; null when it refused something else. */
function fieldRefusal(err, path) {
  const field = err && err.body && err.body.field;
  if (field !== path) return null;
  const said = err.body.errors && err.body.errors[field];
  return serverText(Array.isArray(said) ? said.join(" ") : String(said || err.message));
}

function showFieldError(input, text) {
  const p = el("p", "error field-error", text);
  p.id = `${input.id}-error`;
  p.setAttribute("role", "alert");
  input.setAttribute("aria-invalid", "true");
  input.setAttribute("aria-describedby", p.id);
  input.after(p);
  input.scrollIntoView({ block: "center" });
}

/** Run an operation, show its refusal, re-render. */
async function act(fn, done) {
  say(t("gallery.working"));
  try {
    await fn();
    say(done || "");
  } catch (err) {
    say(errorText(err));
  }
  render();
}

function ticked(card) {
  return [...card.querySelectorAll(".member input:checked")].map((i) => i.value);
}

function memberTile(d, p, exemplarId) {
  const li = el("li", "member");
  li.dataset.primitive = p.id;
  const box = el("div", "clip-small");
  box.setAttribute("aria-label", t("clip.label", { what: `${p.capture_title || ""} ${spanText(p)}` }));
  const input = el("input");
  input.type = "checkbox";
  input.value = p.id;
  input.id = `m-${d.key}-${p.id}`;
  const label = el("label", "", `${p.capture_title || String(p.capture).slice(0, 8)} · ${spanText(p)}`);
  label.htmlFor = input.id;
  const cap = el("div", "member-caption");
  cap.append(input, label);
  if (exemplarId === p.id) cap.appendChild(el("span", "badge", t("gallery.exemplar")));
  li.append(box, cap);
  state.clips.push(playPrimitive(box, p));
  return li;
}

/** A select of the other cards an operation may target. */
function targetSelect(id, d, filter) {
  const sel = el("select");
  sel.id = id;
  for (const x of state.drafts) {
    if (x.key === d.key || !filter(x)) continue;
    const o = el("option", "", x.symbol && state.symbols[x.symbol] ? `${state.symbols[x.symbol].code} ${cardTitle(x)}` : cardTitle(x));
    o.value = x.key;
    sel.appendChild(o);
  }
  return sel;
}

function draftOf(key) {
  return state.drafts.find((x) => x.key === key);
}

function actionsFor(d, card) {
  const box = el("div", "cluster-actions");
  const k = d.key.replace(/\W/g, "_");
  if (d.noise) {
    const sel = targetSelect(`mv-${k}`, d, (x) => !x.noise);
    const [l] = [el("label", "", t("gallery.moveTo"))];
    l.htmlFor = sel.id;
    box.append(el("div", "controls", ""));
    box.lastChild.append(l, sel, button(t("gallery.move"), () => moveTo(d, card, sel.value)));
    return box;
  }
  if (!d.symbol) {
    const form = el("form", "confirm-form");
    const [lc, code] = field(`cc-${k}`, t("gallery.code"), { placeholder: t("gallery.codeAuto"), class: "mono" });
    const [lj, ja] = field(`cj-${k}`, t("gallery.titleJa"), { lang: "ja" });
    const [le, en] = field(`ce-${k}`, t("gallery.titleEn"), { lang: "en" });
    code.value = d.code || "";
    ja.value = d.title_ja || "";
    en.value = d.title_en || "";
    // names given before the confirmation are kept with the working copy; a name
    // refused is said under its field (the status line is at the top of the gallery,
    // out of sight), in the page's language, without the working copy's field path
    for (const [input, name] of [[code, "code"], [ja, "title_ja"], [en, "title_en"]]) {
      input.addEventListener("change", () => {
        const before = (state.drafts.find((x) => x.key === d.key) || {})[name] || "";
        state.drafts = nameDraft(state.drafts, d.key, { [name]: input.value });
        // where the server names this card's field in the working copy it is sent
        const at = workingFromDrafts(state.drafts).clusters.findIndex((c) => c.key === d.key);
        say(t("gallery.working"));
        save().then(
          () => say(t("gallery.namesSaved")),
          (err) => {
            const refused = fieldRefusal(err, `working.clusters.${at}.${name}`);
            if (refused) {
              // the refused name leaves the working copy (every later save would fail
              // on it); the field shows it again with the reason under it
              state.drafts = nameDraft(state.drafts, d.key, { [name]: before });
            }
            say(refused ? t("gallery.nameRefused") : errorText(err));
            render();
            const again = refused && document.getElementById(input.id);
            if (again) {
              again.value = input.value;
              showFieldError(again, refused);
            }
          },
        );
      });
    }
    const submit = el("button", "primary", t("gallery.confirm"));
    submit.type = "submit";
    submit.dataset.action = "confirm";
    for (const [a, b] of [[lc, code], [lj, ja], [le, en]]) {
      const w = el("div");
      w.append(a, b);
      form.appendChild(w);
    }
    form.appendChild(submit);
    form.addEventListener("submit", (ev) => {
      ev.preventDefault();
      act(async () => {
        await state.saving; // the server confirms the draft as it stored it
        const body = confirmRequest(state.drafts, d.key, state.revision, { code: code.value, titleJa: ja.value, titleEn: en.value });
        const sym = await api.confirmCluster(state.suggestion.id, body);
        await reread();
        await refreshSymbol(sym.id);
        state.drafts = state.drafts.filter((x) => !x.symbol || state.symbols[x.symbol]); // deleted since
      }, t("gallery.confirmed"));
    });
    box.appendChild(form);
  } else {
    const sym = state.symbols[d.symbol] || {};
    const form = el("form", "rename-form");
    const [lj, ja] = field(`rj-${k}`, t("gallery.titleJa"), { lang: "ja" });
    const [le, en] = field(`re-${k}`, t("gallery.titleEn"), { lang: "en" });
    ja.value = sym.title_ja || "";
    en.value = sym.title_en || "";
    const submit = el("button", "", t("gallery.rename"));
    submit.type = "submit";
    submit.dataset.action = "rename";
    for (const [a, b] of [[lj, ja], [le, en]]) {
      const w = el("div");
      w.append(a, b);
      form.appendChild(w);
    }
    form.appendChild(submit);
    form.addEventListener("submit", (ev) => {
      ev.preventDefault();
      act(async () => {
        state.symbols[d.symbol] = await api.updateSymbol(d.symbol, { title_ja: ja.value.trim(), title_en: en.value.trim() });
      }, t("gallery.renamed"));
    });
    box.appendChild(form);
  }

  const row = el("div", "controls");
  const split = button(t(d.symbol ? "gallery.splitSymbol" : "gallery.split"), () => splitOff(d, card));
  split.dataset.action = "split";
  row.appendChild(split);
  const same = (x) => !x.noise && Boolean(x.symbol) === Boolean(d.symbol);
  const mergeSel = targetSelect(`mg-${k}`, d, same);
  if (mergeSel.options.length) {
    const l = el("label", "", t("gallery.mergeWith"));
    l.htmlFor = mergeSel.id;
    const b = button(t("gallery.merge"), () => mergeWith(d, mergeSel.value));
    b.dataset.action = "merge";
    row.append(l, mergeSel, b);
  }
  // a draft's members may go to another draft, to "no cluster" or into a symbol;
  // a symbol's members only into another symbol
  const moveSel = targetSelect(`mv-${k}`, d, d.symbol ? (x) => Boolean(x.symbol) : () => true);
  if (moveSel.options.length) {
    const l = el("label", "", t("gallery.moveTo"));
    l.htmlFor = moveSel.id;
    const b = button(t("gallery.move"), () => moveTo(d, card, moveSel.value));
    b.dataset.action = "move";
    row.append(l, moveSel, b);
  }
  box.appendChild(row);
  return box;
}

function splitOff(d, card) {
  const ids = ticked(card);
  act(async () => {
    if (!d.symbol) {
      state.drafts = splitDraft(state.drafts, d.key, ids);
      await save();
      return;
    }
    if (!ids.length) throw Object.assign(new Error(""), { key: "gallery.err.chooseSplit" });
    const made = await api.splitSymbol(d.symbol, { members: ids });
    const i = state.drafts.findIndex((x) => x.key === d.key);
    let n = 1;
    while (draftOf(`${d.key}.${n}`)) n += 1;
    const child = { key: `${d.key}.${n}`, cluster: d.cluster, members: [], exemplar: null, symbol: made.id };
    state.drafts = [...state.drafts.slice(0, i + 1), child, ...state.drafts.slice(i + 1)];
    await Promise.all([refreshSymbol(d.symbol), refreshSymbol(made.id), save()]);
  }, t("gallery.splitDone"));
}

function mergeWith(d, otherKey) {
  const other = draftOf(otherKey);
  act(async () => {
    if (!d.symbol) {
      state.drafts = mergeDrafts(state.drafts, d.key, otherKey);
      await save();
      return;
    }
    await api.mergeSymbols(d.symbol, other.symbol);
    delete state.symbols[other.symbol];
    delete state.members[other.symbol];
    state.drafts = state.drafts.filter((x) => x.key !== otherKey);
    await Promise.all([refreshSymbol(d.symbol), save()]);
  }, t("gallery.mergeDone"));
}

function moveTo(d, card, targetKey) {
  const ids = ticked(card);
  const target = draftOf(targetKey);
  act(async () => {
    if (!ids.length) throw Object.assign(new Error(""), { key: "gallery.err.chooseMove" });
    if (target.symbol) {
      // into a symbol: the server moves them (out of another symbol too, with history)
      await api.changeMembers(target.symbol, { add: ids });
      if (d.symbol) await refreshSymbol(d.symbol);
      else state.drafts = withoutMembers(state.drafts, ids);
      await Promise.all([refreshSymbol(target.symbol), d.symbol ? null : save()]);
    } else {
      state.drafts = moveMembers(state.drafts, d.key, targetKey, ids);
      await save();
    }
  }, t("gallery.moveDone"));
}

function render() {
  destroyClips();
  const gallery = $("gallery");
  gallery.replaceChildren();
  const s = state.suggestion;
  const confirmed = state.drafts.filter((d) => d.symbol).length;
  const clusters = state.drafts.filter((d) => !d.noise).length;
  $("g-summary").title = `${s.method} ${s.method_version || ""}`.trim();
  $("g-summary").textContent = t("gallery.summary", {
    part: partName(s.part),
    // the method in words (its name and version, for a report, in the line's tooltip)
    method: t(`clusterMethod.${s.method}`) === `clusterMethod.${s.method}` ? s.method : t(`clusterMethod.${s.method}`),
    n: s.result.n_symbols,
    chosen: s.n_symbols ? t("gallery.byCurator") : t("gallery.byMethod"),
    clusters,
    confirmed,
  });
  for (const d of state.drafts) {
    const members = membersOf(d);
    if (d.noise && !members.length) continue;
    const card = el("section", `cluster${d.symbol ? " is-symbol" : ""}${d.noise ? " is-noise" : ""}`);
    card.dataset.key = d.key;
    if (d.symbol) card.dataset.symbol = d.symbol;
    const head = el("header", "cluster-head");
    const h = el("h3");
    if (d.symbol && state.symbols[d.symbol]) {
      const a = el("a", "mono code", state.symbols[d.symbol].code);
      a.href = `/symbols/${d.symbol}/`;
      h.append(a, " ", el("span", "", cardTitle(d)));
    } else {
      h.textContent = cardTitle(d);
    }
    head.append(h, el("span", "meta", t("gallery.count", { n: members.length })));
    if (d.symbol) head.appendChild(el("span", "badge ok", t("gallery.isSymbol")));
    card.appendChild(head);
    const grid = el("ul", "clip-grid");
    const exemplarId = d.symbol ? state.symbols[d.symbol]?.exemplar?.id : d.exemplar?.id;
    const all = state.showAll.has(d.key);
    for (const p of all ? members : members.slice(0, SHOWN)) grid.appendChild(memberTile(d, p, exemplarId));
    card.appendChild(grid);
    if (members.length > SHOWN) {
      card.appendChild(
        button(all ? t("gallery.showFewer") : t("gallery.showAll", { n: members.length }), () => {
          if (all) state.showAll.delete(d.key);
          else state.showAll.add(d.key);
          render();
        }),
      );
    }
    card.appendChild(actionsFor(d, card));
    gallery.appendChild(card);
  }
  document.body.dataset.gallery = String(clusters);
}

// --- start ---

(async () => {
  try {
    state.captures = await api.allCaptures();
    renderCaptures();
  } catch (err) {
    $("s-status").textContent = err.message;
  }
  loadEarlier();
  const id = new URLSearchParams(location.search).get("suggestion");
  if (id) openSuggestion(id).catch((err) => ($("s-status").textContent = err.message));
  document.body.dataset.loaded = "true";
})();
