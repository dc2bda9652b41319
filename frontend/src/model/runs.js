/** Runs: the parameters panel's request body, labels and small queries on run lists. */

import { framesAt30ToSeconds } from "./time.js";
import { t } from "../i18n.js";

export const METHODS = ["yukawa2004", "speedvalley2026"];
export const LOCALISE = ["curve", "speed", "printed"];
export const FINISHED = ["succeeded", "failed", "canceled"];

function num(v) {
  const x = typeof v === "number" ? v : parseFloat(String(v));
  return Number.isFinite(x) ? x : undefined;
}

/**
 * The POST body for a new automatic run from the form's values. yukawa2004's thr_d is
 * entered in frames at 30 fps (as in the paper) and sent as seconds (params.thr_d_s).
 */
export function runRequest(method, values) {
  if (!METHODS.includes(method)) throw new Error(`unknown method ${method}`);
  const params = {};
  const put = (key, v) => {
    const x = num(v);
    if (x !== undefined) params[key] = x;
  };
  if (method === "yukawa2004") {
    const d = num(values.thr_d);
    if (d !== undefined) params.thr_d_s = framesAt30ToSeconds(d);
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

/** What a run is: its method, or "manual (by hand)" for a manual run. */
export function runWhat(run) {
  return run.kind === "manual" ? `${t("runs.manual")} (${sourceName(run.source)})` : run.method;
}

export function runLabel(run) {
  const when = (run.created_at || "").replace("T", " ").slice(0, 19);
  return t("runs.label", { what: runWhat(run), when, id: String(run.id).slice(0, 8) });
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
