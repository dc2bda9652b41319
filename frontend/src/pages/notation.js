/**
 * The notation (舞踊譜) editor: the symbol library, one lane per part, the generated
 * motion in the capture page's player with the lanes under it, BVH export. Wires the
 * hub, the api and the panels; panels never call each other.
 */

import * as api from "../api.js";
import { createHub } from "../hub.js";
import { decodeMotion } from "../model/motion.js";
import { createHistory, fromDetail, remove, spanValues, symbolName, toPayload } from "../model/notation.js";
import { t } from "../i18n.js";
import { createPlayer } from "../player.js";
import { SYMBOL_TYPE, createLanes } from "../notation-lanes.js";

const $ = (id) => document.getElementById(id);
const root = $("notation");
const notationId = root.dataset.notationId;
const hub = createHub();
const history = createHistory([]);
let saved = null; // the payload last saved, to know whether there are changes
let canEdit = false;
window.buyofu = { hub, history };

function showError(message, withLogin = false) {
  const el = $("n-error");
  el.hidden = false;
  el.textContent = message + " ";
  if (withLogin) {
    const a = document.createElement("a");
    a.href = `/accounts/login/?next=${encodeURIComponent(location.pathname)}`;
    a.textContent = t("capture.signIn");
    el.appendChild(a);
  }
}

const player = createPlayer(
  {
    play: $("play"),
    stepBack: $("step-back"),
    stepFwd: $("step-fwd"),
    speed: $("speed"),
    scrub: $("scrub"),
    frameLabel: $("frame-label"),
    loop: $("loop"),
    loopIn: $("loop-in"),
    loopOut: $("loop-out"),
    loopClear: $("loop-clear"),
    loopLabel: $("loop-label"),
  },
  hub,
);

/** Unsaved changes: to the items, or to the title or the visibility as typed. */
function dirty() {
  if (JSON.stringify(toPayload(history.present)) !== saved) return true;
  const n = hub.state.notation;
  if (!n) return false;
  const title = $("n-title").value.trim();
  return (title !== "" && title !== n.title) || $("n-visibility").value !== n.visibility;
}

function refreshButtons() {
  $("n-undo").disabled = !canEdit || !history.canUndo;
  $("n-redo").disabled = !canEdit || !history.canRedo;
  $("n-delete").disabled = !canEdit || !(hub.state.lanes && hub.state.lanes.selected);
  $("n-save").disabled = !canEdit || !dirty();
  $("n-status").textContent = canEdit && dirty() ? t("notation.unsaved") : "";
}

function show(items, selected = hub.state.lanes ? hub.state.lanes.selected : null) {
  const keep = items.some((i) => i.key === selected) ? selected : null;
  hub.set("lanes", { items, selected: keep });
  describe(items.find((i) => i.key === keep));
  refreshButtons();
}

/** The selected item in words (nothing selected, or it was deleted: no words). */
function describe(item) {
  $("n-item-info").textContent = item
    ? `${item.part} · ${item.symbol ? symbolName(item.symbol, document.body.dataset.lang) : t("notation.unknown")} · ${t(
        "notation.itemSpan",
        spanValues(item, hub.state.notation.fps),
      )}`
    : "";
}

const lanes = createLanes($("n-lanes"), $("n-item-info"), hub, {
  edit(items) {
    if (!canEdit) return;
    if (history.push(items)) show(items);
  },
  select(key) {
    show(history.present, key);
  },
});

function undo() {
  show(history.undo());
}
function redo() {
  show(history.redo());
}
function deleteSelected() {
  const sel = hub.state.lanes && hub.state.lanes.selected;
  if (!sel || !canEdit) return;
  history.push(remove(history.present, sel));
  show(history.present, null);
}

$("n-undo").addEventListener("click", undo);
$("n-redo").addEventListener("click", redo);
$("n-delete").addEventListener("click", deleteSelected);
document.addEventListener("keydown", (ev) => {
  const tag = (ev.target && ev.target.tagName) || "";
  if (["INPUT", "SELECT", "TEXTAREA"].includes(tag)) return;
  if ((ev.ctrlKey || ev.metaKey) && (ev.key === "z" || ev.key === "Z") && !ev.shiftKey) {
    ev.preventDefault();
    undo();
  } else if ((ev.ctrlKey || ev.metaKey) && (ev.key === "y" || ((ev.key === "z" || ev.key === "Z") && ev.shiftKey))) {
    ev.preventDefault();
    redo();
  } else if (ev.key === "Delete" || ev.key === "Backspace") {
    if (hub.state.lanes && hub.state.lanes.selected) {
      ev.preventDefault();
      deleteSelected();
    }
  }
});
$("n-zoom").addEventListener("input", () => lanes.setScale(parseFloat($("n-zoom").value)));

async function save() {
  // the lanes as sent: an edit made while the request is on its way stays unsaved
  const sent = toPayload(history.present);
  const body = { items: sent };
  const title = $("n-title").value.trim();
  if (title && title !== hub.state.notation.title) body.title = title;
  if ($("n-visibility").value !== hub.state.notation.visibility) body.visibility = $("n-visibility").value;
  const detail = await api.updateNotation(notationId, body);
  hub.set("notation", detail);
  saved = JSON.stringify(sent);
  showMeta(detail);
  refreshButtons();
  return detail;
}

$("n-save").addEventListener("click", () => {
  $("n-status").textContent = t("notation.saving");
  save()
    .then(() => {
      $("n-status").textContent = t("notation.saved");
    })
    .catch((err) => {
      $("n-status").textContent = err.message;
    });
});
for (const id of ["n-title", "n-visibility"]) {
  $(id).addEventListener("input", refreshButtons);
  $(id).addEventListener("change", refreshButtons);
}
// leaving the page (a link, a reload, closing the tab) with unsaved changes: the
// browser asks first (it lost them without a word)
window.addEventListener("beforeunload", (ev) => {
  if (canEdit && dirty()) {
    ev.preventDefault();
    ev.returnValue = "";
  }
});

/** The line under the title: owner, rate, visibility (as saved), draft, read-only. */
function showMeta(detail) {
  const shown = [...$("n-visibility").options].find((o) => o.value === detail.visibility);
  const meta = [t("notation.by", { owner: detail.owner }), `${detail.fps} fps`, shown ? shown.textContent : detail.visibility];
  if (detail.source_capture) meta.push(t("notation.draftOf", { n: detail.transcription.placed || 0, unknown: detail.transcription.unknown || 0 }));
  if (!canEdit) meta.push(t("notation.readOnly"));
  $("n-meta").textContent = meta.join(" · ");
}

async function loadViewer() {
  try {
    const { createViewer } = await import("../viewer.js");
    const viewer = createViewer($("viewport"), hub);
    if (!viewer.ok) throw viewer.error;
    return viewer;
  } catch (err) {
    $("viewport").textContent = `${t("player.noWebgl")} (${err.message})`;
    return null;
  }
}

/** Why there is nothing to play: no item at all, or only unknown ones (a draft whose
 * primitives no symbol matched: it said "place a symbol" over lanes full of blocks). */
function nothingToPlay() {
  const unknown = history.present.filter((i) => i.unknown).length;
  const all = unknown > 0 && unknown === history.present.length;
  return all ? t("notation.onlyUnknown", { n: unknown }) : t("notation.nothingToPlay");
}

let viewerStarted = null;
async function generateAndPlay(autoplay = true) {
  const status = $("gen-status");
  status.textContent = t("notation.generating");
  try {
    if (canEdit && dirty()) await save();
    const detail = hub.state.notation;
    if (!detail.skeleton) throw new Error(nothingToPlay());
    // the viewer draws bones from the capture's skeleton: the notation's
    hub.set("capture", { skeleton: detail.skeleton, fps: detail.fps, n_frames: 0 });
    if (!viewerStarted) viewerStarted = loadViewer();
    await viewerStarted;
    const m = await api.getNotationMotion(notationId);
    hub.set("frame", 0);
    hub.set("motion", decodeMotion(m.buffer, m.nFrames, m.nPoints, m.fps));
    // the frames numbered as the player numbers them (its label says "frame 82 / 82")
    status.textContent = t("notation.generated", { frames: m.nFrames, last: m.nFrames - 1, seconds: (m.nFrames / m.fps).toFixed(2) });
    root.dataset.generated = String(Number(root.dataset.generated || 0) + 1);
    if (autoplay) player.play(1);
  } catch (err) {
    status.textContent = err.message;
  }
}
$("n-generate").addEventListener("click", () => generateAndPlay(true));

/** The BVH download: fetched first, so a refusal (nothing placed) is said on the page
 * instead of the browser saving the server's JSON message as a file; unsaved edits are
 * saved first, as for "Generate and play". */
async function exportBvh(ev) {
  ev.preventDefault();
  const status = $("gen-status");
  if (!history.present.some((i) => i.symbol || i.primitive)) {
    status.textContent = nothingToPlay();
    return;
  }
  try {
    if (canEdit && dirty()) await save();
    const { blob, filename } = await api.getNotationBvh(notationId);
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = filename;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
    status.textContent = "";
  } catch (err) {
    status.textContent = err.message;
  }
}

// --- the symbol library ----------------------------------------------------------

function chip(sym) {
  const li = document.createElement("li");
  li.className = `n-chip part-${sym.part}${sym.usable ? "" : " refused"}`;
  li.dataset.symbol = sym.id;
  li.dataset.code = sym.code;
  li.draggable = canEdit;
  const code = document.createElement("span");
  code.className = "code";
  code.textContent = sym.code;
  const title = document.createElement("span");
  title.className = "title";
  const lang = document.body.dataset.lang;
  const named = symbolName(sym, lang);
  title.textContent = named !== sym.code ? named : t(`part.${sym.part}`);
  const len = document.createElement("span");
  len.className = "len";
  len.textContent = sym.length ? `${(sym.length / 30).toFixed(2)} s` : "";
  li.append(code, title, len);
  li.title = sym.code;
  if (!sym.usable) {
    const why = document.createElement("span");
    why.className = "why";
    why.textContent = t("notation.noRotations");
    li.title = sym.refusal ? `${sym.code}: ${sym.refusal}` : sym.code;
    li.appendChild(why);
  }
  li.addEventListener("dragstart", (ev) => {
    ev.dataTransfer.setData(SYMBOL_TYPE, JSON.stringify(sym));
    ev.dataTransfer.setData("text/plain", sym.code);
    ev.dataTransfer.effectAllowed = "copy";
  });
  return li;
}

let paletteTimer = 0;
async function loadPalette() {
  const params = new URLSearchParams();
  if ($("pal-part").value) params.set("part", $("pal-part").value);
  if ($("pal-q").value.trim()) params.set("q", $("pal-q").value.trim());
  try {
    const symbols = await api.notationPalette(params);
    hub.set("palette", symbols);
    $("palette").replaceChildren(...symbols.map(chip));
    $("palette-status").textContent = symbols.length ? t("notation.symbolCount", { n: symbols.length }) : t("notation.noSymbols");
  } catch (err) {
    $("palette-status").textContent = err.message;
  }
}
$("pal-part").addEventListener("change", loadPalette);
$("pal-q").addEventListener("input", () => {
  clearTimeout(paletteTimer);
  paletteTimer = setTimeout(loadPalette, 250);
});

// --- start -------------------------------------------------------------------------

async function main() {
  let detail;
  try {
    detail = await api.getNotation(notationId);
  } catch (err) {
    if (err.status === 404) showError(t("notation.notFound"), !document.body.dataset.user);
    else showError(t("notation.loadError", { error: err.message }));
    // nothing to compose or play: only the message stays
    for (const el of $("notation").children) if (el.id !== "n-error") el.style.display = "none";
    return;
  }
  canEdit = Boolean(document.body.dataset.user) && document.body.dataset.user === detail.owner;
  hub.set("notation", detail);
  document.title = `${detail.title} · ${document.title.split(" · ").pop()}`;
  $("n-title").value = detail.title;
  $("n-title").disabled = !canEdit;
  $("n-visibility").value = detail.visibility;
  $("n-visibility").disabled = !canEdit;
  showMeta(detail);
  const bvh = $("n-bvh");
  bvh.href = api.notationBvhUrl(notationId);
  bvh.addEventListener("click", exportBvh);
  const items = fromDetail(detail);
  history.reset(items);
  saved = JSON.stringify(toPayload(items));
  show(items, null);
  await loadPalette();
  if (detail.skeleton) await generateAndPlay(false);
  root.dataset.ready = "true";
}

main().catch((err) => showError(t("notation.loadError", { error: err.message })));
