/**
 * The notation editor's model, without the DOM: lanes of placed items, the edits the
 * editor makes (place, move, stretch, delete) and their undo/redo history.
 *
 * An item is {key, part, start, length, symbol: {id, code, ...} | null, primitive: id | null,
 * unknown}. `start` and `length` are frames at the notation's rate. Items on one lane
 * never overlap: an edit that would make them overlap is clamped against the neighbours,
 * or refused (returns the same state).
 */

export const PARTS = ["HD", "BD", "RAM", "LAM", "LG"];
export const MIN_LENGTH = 1;

let nextKey = 1;
export function newKey() {
  nextKey += 1;
  return `k${nextKey}`;
}

/** Items from the API's notation detail. */
export function fromDetail(detail) {
  return (detail.items || []).map((i) => ({
    key: i.id || newKey(),
    part: i.part,
    start: i.start,
    length: i.length,
    symbol: i.symbol,
    primitive: i.primitive,
    unknown: Boolean(i.unknown),
    distance: typeof i.distance === "number" ? i.distance : null,
  }));
}

/** The body of a PATCH: what the server stores. */
export function toPayload(items) {
  return items.map((i) => {
    const out = { part: i.part, start: i.start, length: i.length };
    if (i.symbol) out.symbol = i.symbol.id;
    if (i.primitive) out.primitive = i.primitive;
    if (i.unknown) out.unknown = true;
    if (typeof i.distance === "number") out.distance = i.distance; // a draft's, kept
    return out;
  });
}

export function lane(items, part, exceptKey = null) {
  return items.filter((i) => i.part === part && i.key !== exceptKey).sort((a, b) => a.start - b.start);
}

export function end(items) {
  return items.reduce((m, i) => Math.max(m, i.start + i.length), 0);
}

/** The free span [lo, hi) around frame `at` on a lane (hi: Infinity past the last item). */
export function freeSpan(items, part, at, exceptKey = null) {
  let lo = 0;
  let hi = Infinity;
  for (const i of lane(items, part, exceptKey)) {
    if (i.start + i.length <= at) lo = Math.max(lo, i.start + i.length);
    else if (i.start > at) hi = Math.min(hi, i.start);
    else return null; // `at` is inside another item
  }
  return [lo, hi];
}

/** Place a new item at `start` (clamped into the free span there; shortened to fit).
 * Within `snap` frames of the previous item's end it starts right there (a join). */
export function place(items, part, start, length, fields, snap = 0) {
  let at = Math.max(0, Math.round(start));
  const span = freeSpan(items, part, at);
  if (!span) return items;
  if (at - span[0] <= snap) at = span[0];
  const len = Math.max(MIN_LENGTH, Math.min(Math.round(length), span[1] - at));
  return [...items, { key: newKey(), part, start: at, length: len, unknown: false, ...fields }];
}

/** Move an item to start at `start`, kept between its neighbours on the lane. */
export function move(items, key, start) {
  const item = items.find((i) => i.key === key);
  if (!item) return items;
  const others = lane(items, item.part, key);
  let s = Math.max(0, Math.round(start));
  // the free gap nearest the wanted start that holds the item
  const gaps = [];
  let lo = 0;
  for (const o of others) {
    gaps.push([lo, o.start]);
    lo = o.start + o.length;
  }
  gaps.push([lo, Infinity]);
  let best = null;
  for (const [a, b] of gaps) {
    if (b - a < item.length) continue;
    const c = Math.min(Math.max(s, a), b - item.length);
    if (best === null || Math.abs(c - s) < Math.abs(best - s)) best = c;
  }
  if (best === null || best === item.start) return items;
  s = best;
  return items.map((i) => (i.key === key ? { ...i, start: s } : i));
}

/** Stretch an item to `length` frames, up to the next item on its lane. */
export function stretch(items, key, length) {
  const item = items.find((i) => i.key === key);
  if (!item) return items;
  const next = lane(items, item.part, key).find((o) => o.start >= item.start);
  const max = next ? next.start - item.start : Infinity;
  const len = Math.max(MIN_LENGTH, Math.min(Math.round(length), max));
  if (len === item.length) return items;
  return items.map((i) => (i.key === key ? { ...i, length: len } : i));
}

export function remove(items, key) {
  const out = items.filter((i) => i.key !== key);
  return out.length === items.length ? items : out;
}

/** Undo/redo over immutable item lists. */
export function createHistory(initial) {
  const past = [];
  const future = [];
  let present = initial;
  return {
    get present() {
      return present;
    },
    get canUndo() {
      return past.length > 0;
    },
    get canRedo() {
      return future.length > 0;
    },
    /** Record a new state (no-op when it is the same list). */
    push(next) {
      if (next === present) return false;
      past.push(present);
      future.length = 0;
      present = next;
      return true;
    },
    undo() {
      if (!past.length) return present;
      future.push(present);
      present = past.pop();
      return present;
    },
    redo() {
      if (!future.length) return present;
      past.push(present);
      present = future.pop();
      return present;
    },
    reset(items) {
      past.length = 0;
      future.length = 0;
      present = items;
    },
  };
}

/** Frames ↔ pixels on the lanes (`scale` pixels per frame). */
export function frameAt(px, scale) {
  return Math.max(0, Math.round(px / scale));
}

/**
 * What a block or a chip shows for a symbol: its title in the page's language (the other
 * language's when that one is empty), else its code; `lang` is "ja" or "en".
 */
export function symbolName(sym, lang) {
  if (!sym) return "";
  const title = lang === "ja" ? sym.title_ja || sym.title_en : sym.title_en || sym.title_ja;
  return title || sym.code;
}

/** The span of an item in words' values: first and last frame, length, seconds. */
export function spanValues(item, fps) {
  return { start: item.start, end: item.start + item.length - 1, length: item.length, seconds: (item.length / fps).toFixed(2) };
}
