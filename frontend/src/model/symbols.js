/**
 * Pure parts of the symbol pages: the gallery's clusters while a curator works on them,
 * the primitive library's filters, and the words of a symbol's history. No DOM.
 *
 * A suggestion's result (GET /api/suggestions/{id}/) is what the clustering proposed;
 * nothing is a symbol until a curator confirms it. Until then the gallery holds
 * *drafts*: a draft starts as one suggested cluster and may be split, merged with
 * another draft, given and lose members, and be named. The drafts are the suggestion's
 * working copy, kept on the server (PATCH /api/suggestions/{id}/ with `working`, the
 * `workingFromDrafts` of them; read back as `working`, `draftsOf`), so they survive a
 * reload and reach another browser; the result itself stays the method's. Confirming a
 * draft names it by key (POST /api/suggestions/{id}/confirm/ `{draft}`): the server
 * takes its stored members. A confirmed cluster is a symbol: from then on every change
 * goes to the symbol endpoints.
 */

/** A refusal of a gallery operation: `message` is a key of the message catalogue
 * (backend/web/messages.py), `vars` its placeholders. */
export class ModelError extends Error {
  constructor(key, vars = {}) {
    super(key);
    this.key = key;
    this.vars = vars;
  }
}

/** Drafts from a suggestion's result: one per cluster, in the result's order.
 * @returns {{key: string, cluster: number, members: object[], exemplar: object|null,
 *   symbol: string|null}[]} `symbol`: the confirmed symbol's id, or null */
export function draftsFromResult(result) {
  if (!result || !Array.isArray(result.clusters)) return [];
  const drafts = result.clusters.map((c) => ({
    key: `c${c.index}`,
    cluster: c.index,
    members: [...c.members],
    exemplar: c.exemplar || c.members[0] || null,
    symbol: c.confirmed_symbol || null,
  }));
  // the primitives that joined no cluster: always last, may be empty, never confirmed
  drafts.push({ key: NOISE, cluster: null, members: [...(result.unassigned || [])], exemplar: null, symbol: null, noise: true });
  return drafts;
}

/** Drafts from a suggestion's working copy (`working` of GET /api/suggestions/{id}/):
 * as draftsFromResult, with the names a curator gave before confirming. */
export function draftsFromWorking(working) {
  if (!working || !Array.isArray(working.clusters)) return [];
  const drafts = working.clusters.map((c) => ({
    key: c.key,
    cluster: c.cluster,
    members: [...c.members],
    exemplar: c.exemplar || c.members[0] || null,
    symbol: c.symbol || null,
    code: c.code || "",
    title_ja: c.title_ja || "",
    title_en: c.title_en || "",
  }));
  drafts.push({ key: NOISE, cluster: null, members: [...(working.unassigned || [])], exemplar: null, symbol: null, noise: true });
  return drafts;
}

/** A suggestion's drafts: its working copy if a curator edited it, else its result's. */
export function draftsOf(suggestion) {
  return suggestion.working ? draftsFromWorking(suggestion.working) : draftsFromResult(suggestion.result);
}

/** The working copy to store (PATCH /api/suggestions/{id}/ `working`): ids only; a
 * confirmed draft's members are its symbol's, so none are sent for it. */
export function workingFromDrafts(drafts) {
  const clusters = drafts
    .filter((d) => !isNoise(d))
    .map((d) => ({
      key: d.key,
      cluster: d.cluster,
      members: d.symbol ? [] : d.members.map((p) => p.id),
      exemplar: d.symbol || !d.exemplar ? null : d.exemplar.id,
      symbol: d.symbol || null,
      code: d.code || "",
      title_ja: d.title_ja || "",
      title_en: d.title_en || "",
    }));
  const noise = drafts.find(isNoise);
  return { clusters, unassigned: noise ? noise.members.map((p) => p.id) : [] };
}

/** Name draft `key` before it is confirmed: {code?, title_ja?, title_en?}. */
export function nameDraft(drafts, key, names) {
  const d = find(drafts, key);
  unconfirmed(d);
  const named = {};
  for (const k of ["code", "title_ja", "title_en"]) if (k in names) named[k] = String(names[k] || "").trim();
  return drafts.map((x) => (x.key === key ? { ...x, ...named } : x));
}

/** The key of the draft holding the primitives that join no symbol. */
export const NOISE = "u";

function isNoise(d) {
  return Boolean(d && d.noise);
}

function find(drafts, key) {
  const d = drafts.find((x) => x.key === key);
  if (!d) throw new ModelError("gallery.err.noCluster", { key });
  return d;
}

function unconfirmed(d) {
  if (isNoise(d)) throw new ModelError("gallery.err.noise");
  if (d.symbol) throw new ModelError("gallery.err.confirmed");
}

/** A fresh key for a draft split off `key`. */
function childKey(drafts, key) {
  let i = 1;
  while (drafts.some((d) => d.key === `${key}.${i}`)) i += 1;
  return `${key}.${i}`;
}

/** Split the members `ids` off draft `key` into a new draft placed after it.
 * Both halves must keep at least one member. @returns new drafts (inputs unchanged) */
export function splitDraft(drafts, key, ids) {
  const d = find(drafts, key);
  unconfirmed(d);
  const chosen = new Set(ids);
  const off = d.members.filter((p) => chosen.has(p.id));
  const kept = d.members.filter((p) => !chosen.has(p.id));
  if (!off.length) throw new ModelError("gallery.err.chooseSplit");
  if (!kept.length) throw new ModelError("gallery.err.splitAll");
  const exemplarKept = kept.some((p) => d.exemplar && p.id === d.exemplar.id);
  const left = { ...d, members: kept, exemplar: exemplarKept ? d.exemplar : kept[0] };
  const right = { key: childKey(drafts, key), cluster: d.cluster, members: off, exemplar: off[0], symbol: null, code: "", title_ja: "", title_en: "" };
  const out = [];
  for (const x of drafts) {
    if (x.key === key) out.push(left, right);
    else out.push(x);
  }
  return out;
}

/** Merge draft `other` into draft `key` (`key` keeps its exemplar and place). */
export function mergeDrafts(drafts, key, other) {
  if (key === other) throw new ModelError("gallery.err.mergeSelf");
  const a = find(drafts, key);
  const b = find(drafts, other);
  unconfirmed(a);
  unconfirmed(b);
  const merged = { ...a, members: [...a.members, ...b.members] };
  return drafts.filter((x) => x.key !== other).map((x) => (x.key === key ? merged : x));
}

/** Move members `ids` from draft `from` to draft `to`; a draft left empty goes away. */
export function moveMembers(drafts, from, to, ids) {
  if (from === to) throw new ModelError("gallery.err.moveSelf");
  const a = find(drafts, from);
  const b = find(drafts, to);
  if (!isNoise(a)) unconfirmed(a);
  if (!isNoise(b)) unconfirmed(b);
  const chosen = new Set(ids);
  const moving = a.members.filter((p) => chosen.has(p.id));
  if (!moving.length) throw new ModelError("gallery.err.chooseMove");
  const rest = a.members.filter((p) => !chosen.has(p.id));
  const out = [];
  for (const x of drafts) {
    if (x.key === from) {
      if (rest.length || isNoise(a)) {
        const keep = rest.some((p) => a.exemplar && p.id === a.exemplar.id);
        out.push({ ...a, members: rest, exemplar: keep ? a.exemplar : rest[0] || null });
      }
    } else if (x.key === to) {
      out.push({ ...b, members: [...b.members, ...moving] });
    } else {
      out.push(x);
    }
  }
  return out;
}

/** Remove members `ids` from every draft (they joined a symbol elsewhere); empty drafts go. */
export function withoutMembers(drafts, ids) {
  const gone = new Set(ids);
  const out = [];
  for (const d of drafts) {
    if (d.symbol) {
      out.push(d);
      continue;
    }
    const members = d.members.filter((p) => !gone.has(p.id));
    if (!members.length && !isNoise(d)) continue;
    const keep = members.some((p) => d.exemplar && p.id === d.exemplar.id);
    out.push({ ...d, members, exemplar: keep ? d.exemplar : members[0] || null });
  }
  return out;
}

/** The confirmation of draft `key` (POST /api/suggestions/{id}/confirm/): the draft by
 * its key and the working copy's `revision` it was seen at (the server takes the stored
 * members, exemplar and names; a first half of a suggested cluster is its confirmation,
 * a later half a symbol of the same cluster). Names typed now win over stored ones. */
export function confirmRequest(drafts, key, revision, { code = "", titleJa = "", titleEn = "" } = {}) {
  const draft = find(drafts, key);
  unconfirmed(draft);
  if (!draft.members.length) throw new ModelError("gallery.err.chooseMove");
  const body = { draft: key, revision };
  if (code.trim()) body.code = code.trim();
  if (titleJa.trim()) body.title_ja = titleJa.trim();
  if (titleEn.trim()) body.title_en = titleEn.trim();
  return body;
}

/** Mark draft `key` confirmed as symbol `symbolId`. */
export function markConfirmed(drafts, key, symbolId) {
  return drafts.map((d) => (d.key === key ? { ...d, symbol: symbolId } : d));
}

/** A cluster's number as the curator reads it, counted from 1: "3" for suggested cluster
 * index 2, "3.1" for the first draft split off it. */
export function draftLabel(draft) {
  const [first, ...rest] = draft.key.replace(/^c/, "").split(".");
  return [String(Number(first) + 1), ...rest].join(".");
}

// --- the primitive library's filters (live in the page URL) ---

export const LIBRARY_FILTERS = ["part", "symbol", "genre", "performer", "capture", "min_duration", "max_duration"];

/** URL parameters → {filters, page, q}: unknown keys dropped, empty values left out. */
export function libraryFromParams(search) {
  const params = new URLSearchParams(search);
  const filters = {};
  for (const k of LIBRARY_FILTERS) {
    const v = (params.get(k) || "").trim();
    if (v) filters[k] = v;
  }
  const page = Math.max(1, parseInt(params.get("page") || "1", 10) || 1);
  const q = (params.get("q") || "").trim();
  const primitive = (params.get("primitive") || "").trim();
  return { filters, page, q, primitive };
}

/** {filters, page, q, primitive} → URL parameters (empty ones left out, page 1 omitted). */
export function libraryToParams({ filters = {}, page = 1, q = "", primitive = "" }) {
  const params = new URLSearchParams();
  for (const k of LIBRARY_FILTERS) {
    const v = filters[k] === undefined || filters[k] === null ? "" : String(filters[k]).trim();
    if (v) params.set(k, v);
  }
  if (q && q.trim()) params.set("q", q.trim());
  if (primitive) params.set("primitive", primitive);
  if (page > 1) params.set("page", String(page));
  return params;
}

/** The /api/primitives/ query of the library's filters: the current runs only, a page. */
export function primitiveQuery(filters, page, pageSize) {
  const params = new URLSearchParams();
  for (const k of LIBRARY_FILTERS) if (filters[k]) params.set(k, filters[k]);
  params.set("current", "true");
  params.set("page", String(page));
  params.set("page_size", String(pageSize));
  return params;
}

/** Check a filter set before asking the server: an error {field, key} or null. */
export function checkLibraryFilters(filters) {
  for (const k of ["min_duration", "max_duration"]) {
    if (filters[k] !== undefined && filters[k] !== "" && !(Number(filters[k]) >= 0)) return { field: k, key: "lib.badDuration" };
  }
  if (filters.min_duration && filters.max_duration && Number(filters.min_duration) > Number(filters.max_duration)) {
    return { field: "max_duration", key: "lib.minAboveMax" };
  }
  if (filters.genre && !/^\d+(\.\d+)*$/.test(filters.genre)) return { field: "genre", key: "lib.badGenre" };
  return null;
}

// --- words ---

/** A symbol's title in the page's language, the other language's as a fallback, else its code. */
export function symbolTitle(symbol, lang) {
  const first = lang === "ja" ? symbol.title_ja : symbol.title_en;
  const second = lang === "ja" ? symbol.title_en : symbol.title_ja;
  return (first && first.trim()) || (second && second.trim()) || symbol.code;
}

/** The message key and values of a history entry {kind, actor, at, data} (the data
 * symbols.services records: `members`/`primitives` ids, `changes` {field: [old, new]},
 * `into_code`/`source_code`/`other_code` of the other symbol of a split or merge). */
export function historyMessage(event, fieldName = (k) => k) {
  const d = event.data || {};
  const list = d.primitives || d.members || [];
  const vars = {
    actor: event.actor && typeof event.actor === "object" ? event.actor.username || "" : event.actor || "",
    n: Array.isArray(list) ? list.length : 0,
    changes: changesText(d.changes, fieldName),
    other: d.other_code || d.into_code || d.source_code || d.other || d.into || d.source || "",
    kind: event.kind,
  };
  let key;
  switch (event.kind) {
    case "split":
      key = d.source || d.source_code ? "history.splitFrom" : "history.split";
      break;
    case "merged":
      key = d.into || d.into_code ? "history.mergedInto" : "history.merged";
      break;
    case "member_removed":
      key = d.to ? "history.movedOut" : "history.member_removed";
      break;
    case "created":
    case "confirmed":
    case "renamed":
    case "edited":
    case "member_added":
    case "deleted":
      key = `history.${event.kind}`;
      break;
    default:
      key = "history.other";
  }
  return { key, vars };
}

/** {field: [old, new]} → "title_ja: — → 招き; code: a → b", each field named by
 * `fieldName` (the page gives its words: "Title (Japanese)"). */
export function changesText(changes, fieldName = (k) => k) {
  if (!changes || typeof changes !== "object") return "";
  return Object.entries(changes)
    .map(([k, v]) => (Array.isArray(v) ? `${fieldName(k)}: ${show(v[0])} → ${show(v[1])}` : `${fieldName(k)}: ${show(v)}`))
    .join("; ");
}

function show(v) {
  if (v === null || v === undefined || v === "") return "—";
  return String(v);
}

/** "1.20–2.05 s (0.85 s)" of a primitive. */
export function spanText(p) {
  const a = Number(p.start_s);
  const b = Number(p.end_s);
  return `${a.toFixed(2)}–${b.toFixed(2)} s (${(b - a).toFixed(2)} s)`;
}

/**
 * The history as a curator reads it: a `member_added` that only repeats the members a
 * `created` or `confirmed` event just named (the service records both) is left out; one
 * that moved members from another symbol stays.
 */
export function shownHistory(events) {
  const out = [];
  for (const ev of events) {
    const prev = out[out.length - 1];
    if (ev.kind === "member_added" && prev && (prev.kind === "created" || prev.kind === "confirmed")) {
      const d = ev.data || {};
      const moved = d.moved_from && Object.keys(d.moved_from).length;
      const named = new Set((prev.data && prev.data.members) || []);
      const added = d.primitives || [];
      if (!moved && added.length === named.size && added.every((p) => named.has(p))) continue;
    }
    out.push(ev);
  }
  return out;
}

