/** Runs: the parameters panel's request body, labels and small queries on run lists. */

import { t } from "../i18n.js";

export const METHODS = ["yukawa2004", "speedvalley2026"];
export const LOCALISE = ["curve", "speed", "printed"];
export const FINISHED = ["succeeded", "failed", "canceled"];

/**
 * The unit of each method parameter, as the page shows it: "s" seconds, "share" a share
 * of a curve's range (0..1), "fps" frames per second, "×" a multiple, "" a choice.
 * Times are seconds everywhere in the page and the API (the `_s` names).
 */
export const PARAM_UNITS = {
  thr_d_s: "s",
  thr_v: "share",
  thr_r: "share",
  step_mode: "",
  step_block_s: "s",
  shrink_coarsest_s: "s",
  shrink_scale: "×",
  speed_range: "",
  analysis_fps: "fps",
  body_frame: "",
  localise: "",
  smooth_s: "s",
  move_prom: "share",
  rest_level: "share",
  edge_share: "share",
  min_rest_s: "s",
  noise_k: "×",
  max_gap_s: "s",
};

function num(v) {
  if (typeof v === "string" && v.trim() === "") return undefined;
  const x = typeof v === "number" ? v : parseFloat(String(v));
  return Number.isFinite(x) ? x : undefined;
}

/**
 * The POST body for a new automatic run from the form's values. Every time is entered in
 * seconds, as the API takes it (yukawa2004's thr_d_s: 1/3 s = the paper's 10 frames at
 * 30 fps).
 */
export function runRequest(method, values) {
  if (!METHODS.includes(method)) throw new Error(`unknown method ${method}`);
  const params = {};
  const put = (key, v) => {
    const x = num(v);
    if (x !== undefined) params[key] = x;
  };
  if (method === "yukawa2004") {
    put("thr_d_s", values.thr_d_s);
    put("thr_v", values.thr_v);
    put("thr_r", values.thr_r);
    if (LOCALISE.includes(values.localise)) params.localise = values.localise;
  } else {
    put("move_prom", values.move_prom);
    put("rest_level", values.rest_level);
    put("min_rest_s", values.min_rest_s);
  }
  return { method, params };
}

export function isFinished(run) {
  return FINISHED.includes(run.status);
}

/** Where a manual run's boundaries came from, in the active language: "hand" or "truth file NAME". */
export function sourceName(source) {
  const s = source || "hand";
  if (s === "hand") return t("source.hand");
  const m = /^truth file ?(.*)$/.exec(s);
  return m ? t("source.truth", { name: m[1] }).trim() : s;
}

/** A parameter's value with its unit: "0.667 s", "0.03 (share)", "speed". */
export function formatParam(name, value) {
  const unit = PARAM_UNITS[name];
  if (typeof value !== "number") return String(value);
  const text = Number.isInteger(value) ? String(value) : String(Number(value.toFixed(3)));
  if (unit === "s") return `${text} s`;
  if (unit === "fps") return `${text} fps`;
  if (unit === "share") return `${text} (${t("units.share")})`;
  if (unit === "×") return `${text}×`;
  return text;
}

/** "thr_d_s = 0.667 s, localise = speed", or the word for "defaults" (a manual run: ""). */
export function paramSummary(run) {
  if (!run || run.kind === "manual") return "";
  const changed = run.params_changed || {};
  const names = Object.keys(changed);
  if (!names.length) return t("runs.defaults");
  return names.map((n) => `${n} = ${formatParam(n, changed[n])}`).join(", ");
}

/** What made the run: its method, or "manual (source)". */
export function runWhat(run) {
  if (run.kind !== "manual") return run.method;
  return `${t("runs.manual")} (${sourceName(run.source)})`;
}

/**
 * One line that tells runs apart (the compare and score menus): the curator's name if
 * any, what made it, the parameters that differ from the defaults, when (minute) and the
 * id's first six characters.
 */
export function runLabel(run) {
  const { when, what } = labelParts(run);
  const head = run.label ? `${run.label} · ${what}` : what;
  return `${head} · ${when} · ${String(run.id).slice(0, 6)}`;
}

/**
 * The same line for a menu in the narrow side column, whose closed box shows its first
 * 30 characters or so: the curator's name if any and the time lead, so two runs of one
 * method read apart before the box cuts the line (the whole line is the option's title).
 */
export function runMenuLabel(run) {
  const { when, what } = labelParts(run);
  const head = run.label ? `${run.label} · ${when}` : when;
  return `${head} · ${what} · ${String(run.id).slice(0, 6)}`;
}

function labelParts(run) {
  const when = (run.created_at || "").replace("T", " ").slice(5, 16);
  const params = paramSummary(run);
  return { when, what: params ? `${runWhat(run)} [${params}]` : runWhat(run) };
}

export function manualRuns(runs) {
  return runs.filter((r) => r.kind === "manual" && r.status === "succeeded");
}

/** The run to show first: the newest succeeded automatic run, else the newest run. */
export function defaultRun(runs) {
  return runs.find((r) => r.kind === "auto" && r.status === "succeeded") || runs[0] || null;
}

export function primitiveCount(run, part) {
  const pr = run && run.result && run.result.parts && run.result.parts[part];
  return pr && pr.available ? pr.primitives.length : 0;
}

/**
 * The rows of a side-by-side table of two runs (RunDetail records): their name, what
 * made them, every parameter that differs from the defaults in either run or between the
 * two, and per part the count of primitives (null: the part is unavailable in that run).
 * `differs` is true where A and B disagree.
 */
export function runsSideBySide(a, b, parts) {
  const rows = [];
  const pa = (a && a.params) || {};
  const pb = (b && b.params) || {};
  const ca = (a && a.params_changed) || {};
  const cb = (b && b.params_changed) || {};
  rows.push({ key: "label", kind: "meta", a: a.label || "", b: b.label || "", differs: (a.label || "") !== (b.label || "") });
  rows.push({ key: "method", kind: "meta", a: runWhat(a), b: runWhat(b), differs: runWhat(a) !== runWhat(b) });
  const names = [...new Set([...Object.keys(ca), ...Object.keys(cb), ...Object.keys(pa).filter((n) => n in pb && pa[n] !== pb[n])])];
  names.sort();
  for (const n of names) {
    const va = n in pa ? pa[n] : undefined;
    const vb = n in pb ? pb[n] : undefined;
    rows.push({
      key: n,
      kind: "param",
      unit: PARAM_UNITS[n] ?? "",
      a: va === undefined ? null : formatParam(n, va),
      b: vb === undefined ? null : formatParam(n, vb),
      differs: va !== vb,
    });
  }
  const count = (run, part) => {
    const pr = run && run.result && run.result.parts && run.result.parts[part];
    return pr && pr.available ? pr.primitives.length : null;
  };
  for (const part of parts) {
    const x = count(a, part);
    const y = count(b, part);
    if (x === null && y === null && !((a.result && a.result.parts && part in a.result.parts) || (b.result && b.result.parts && part in b.result.parts))) continue;
    rows.push({ key: part, kind: "count", a: x, b: y, differs: x !== y });
  }
  return rows;
}
