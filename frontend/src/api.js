/**
 * The only module that talks to the server (fetch and, for upload progress, one
 * XMLHttpRequest). Session auth: unsafe methods send the csrftoken cookie as X-CSRFToken.
 * Every failure is an ApiError whose message is the server's own `detail` text.
 */

import { serverText } from "./i18n.js";

export class ApiError extends Error {
  constructor(message, status, body) {
    super(message);
    this.status = status;
    this.body = body;
  }
}

export function csrfToken(cookie = typeof document !== "undefined" ? document.cookie : "") {
  for (const part of cookie.split(";")) {
    const [k, ...v] = part.trim().split("=");
    if (k === "csrftoken") return decodeURIComponent(v.join("="));
  }
  return "";
}

/** The server's message from an error body: DRF's {detail} or a field → [messages] map. */
export function errorMessage(body, status) {
  if (body && typeof body === "object") {
    if (typeof body.detail === "string") return body.detail;
    const parts = [];
    for (const [k, v] of Object.entries(body)) parts.push(`${k}: ${Array.isArray(v) ? v.join(" ") : v}`);
    if (parts.length) return parts.join("; ");
  }
  if (typeof body === "string" && body.trim()) return body.trim().slice(0, 500);
  return status ? `HTTP ${status}` : "network error";
}

async function request(method, url, { json, headers = {} } = {}) {
  const h = { Accept: "application/json", ...headers };
  const init = { method, headers: h, credentials: "same-origin" };
  if (method !== "GET" && method !== "HEAD") h["X-CSRFToken"] = csrfToken();
  if (json !== undefined) {
    h["Content-Type"] = "application/json";
    init.body = JSON.stringify(json);
  }
  let resp;
  try {
    resp = await fetch(url, init);
  } catch (err) {
    throw new ApiError(serverText(`network error: ${err.message}`), 0, null);
  }
  return resp;
}

async function json(method, url, opts) {
  const resp = await request(method, url, opts);
  const text = await resp.text();
  let body = null;
  try {
    body = text ? JSON.parse(text) : null;
  } catch {
    body = text;
  }
  if (!resp.ok) throw new ApiError(serverText(errorMessage(body, resp.status)), resp.status, body);
  return body;
}

export function listCaptures(params) {
  return json("GET", `/api/captures/?${params.toString()}`);
}

export function getCapture(id) {
  return json("GET", `/api/captures/${id}/`);
}

/** A GET whose answer is bytes with headers (motion, markers); an error answer is JSON. */
async function binaryGet(path) {
  const resp = await request("GET", path, { headers: { Accept: "*/*" } });
  if (!resp.ok) {
    let body = null;
    try {
      body = await resp.json();
    } catch {
      body = null;
    }
    throw new ApiError(serverText(errorMessage(body, resp.status)), resp.status, body);
  }
  return resp;
}

/** Positions for the viewer: {nFrames, nPoints, fps, buffer}. */
export async function getMotion(id) {
  const resp = await binaryGet(`/api/captures/${id}/motion/`);
  return {
    nFrames: parseInt(resp.headers.get("X-Buyofu-Frames"), 10),
    nPoints: parseInt(resp.headers.get("X-Buyofu-Points"), 10),
    fps: parseFloat(resp.headers.get("X-Buyofu-Fps")),
    buffer: await resp.arrayBuffer(),
  };
}

/** The raw markers of a C3D capture: {nFrames, nMarkers, fps, labels, buffer}. */
export async function getMarkers(id) {
  const resp = await binaryGet(`/api/captures/${id}/markers/`);
  return {
    nFrames: parseInt(resp.headers.get("X-Buyofu-Frames"), 10),
    nMarkers: parseInt(resp.headers.get("X-Buyofu-Markers"), 10),
    fps: parseFloat(resp.headers.get("X-Buyofu-Fps")),
    labels: JSON.parse(decodeURIComponent(resp.headers.get("X-Buyofu-Labels") || "[]")),
    buffer: await resp.arrayBuffer(),
  };
}

/** A new marker map for a capture; a run starts with it. `saveAs`: also a named map. */
export function applyMarkerMap(captureId, doc, saveAs = null) {
  const body = { marker_map: doc };
  if (saveAs) body.save_as = { name: saveAs };
  return json("POST", `/api/captures/${captureId}/marker-map/`, { json: body });
}

/** Keep a marker map document as a named map of the lab's. */
export function createMarkerMap(doc, visibility = "internal") {
  return json("POST", "/api/marker-maps/", { json: { ...doc, visibility } });
}

/** The named marker maps the user may use (first 200). */
export async function listMarkerMaps() {
  return (await json("GET", "/api/marker-maps/?page_size=200")).results;
}

/** Every run of a capture, newest first (follows the pages). */
export async function listRuns(captureId) {
  let url = `/api/captures/${captureId}/runs/?page_size=200`;
  const out = [];
  while (url) {
    const page = await json("GET", url);
    out.push(...page.results);
    url = page.next;
  }
  return out;
}

export function getRun(id) {
  return json("GET", `/api/runs/${id}/`);
}

/** Name a run (the capture's owner); "" removes the name. */
export function renameRun(id, label) {
  return json("PATCH", `/api/runs/${id}/`, { json: { label } });
}

export function getCurves(id) {
  return json("GET", `/api/runs/${id}/curves/`);
}

export function startRun(captureId, body) {
  return json("POST", `/api/captures/${captureId}/runs/`, { json: body });
}

export function saveManualRun(captureId, body) {
  return json("POST", `/api/captures/${captureId}/runs/`, { json: body });
}

export function getScore(runId, againstId, tolerance) {
  const q = new URLSearchParams({ against: againstId, tolerance: String(tolerance) });
  return json("GET", `/api/runs/${runId}/score/?${q}`);
}

/** Poll a run until it is finished; onProgress(run) after every answer. */
export function waitForRun(id, onProgress, intervalMs = 500) {
  return waitForJob(getRun, id, onProgress, intervalMs);
}

/**
 * POST a multipart form with upload progress. XMLHttpRequest, because fetch has no
 * upload progress: onProgress(share 0..1) while the bytes go out. Resolves with the
 * server's body.
 */
function uploadForm(url, formData, onProgress) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", url);
    xhr.setRequestHeader("X-CSRFToken", csrfToken());
    xhr.setRequestHeader("Accept", "application/json");
    xhr.upload.addEventListener("progress", (ev) => {
      if (ev.lengthComputable && onProgress) onProgress(ev.loaded / ev.total);
    });
    xhr.addEventListener("load", () => {
      let body = null;
      try {
        body = JSON.parse(xhr.responseText);
      } catch {
        body = xhr.responseText;
      }
      if (xhr.status >= 200 && xhr.status < 300) resolve(body);
      else reject(new ApiError(serverText(errorMessage(body, xhr.status)), xhr.status, body));
    });
    xhr.addEventListener("error", () => reject(new ApiError(serverText("network error"), 0, null)));
    xhr.send(formData);
  });
}

/** Upload a take (multipart, with upload progress). Resolves with the server's 201 body. */
export function uploadCapture(formData, onProgress) {
  return uploadForm("/api/captures/", formData, onProgress);
}

// --- archives (docs/archives.md) -----------------------------------------------------

/** Start an export of captures: {id, status}. */
export function startExport(captureIds) {
  return json("POST", "/api/exports/", { json: { captures: captureIds } });
}

export function getExport(id) {
  return json("GET", `/api/exports/${id}/`);
}

export function getImport(id) {
  return json("GET", `/api/imports/${id}/`);
}

/** Your newest exports and imports (first page of each). */
export async function listArchiveJobs() {
  const [exports, imports] = await Promise.all([
    json("GET", "/api/exports/?page_size=10"),
    json("GET", "/api/imports/?page_size=10"),
  ]);
  return { exports: exports.results, imports: imports.results };
}

/** Poll a run, an export or an import (`get`: getRun, getExport, getImport) until it is
 * finished; onProgress(job) after every answer. */
export async function waitForJob(get, id, onProgress, intervalMs = 500) {
  for (;;) {
    const job = await get(id);
    if (onProgress) onProgress(job);
    if (["succeeded", "failed", "canceled"].includes(job.status)) return job;
    await new Promise((r) => setTimeout(r, intervalMs));
  }
}

/** Upload an archive or ELAN file to import (multipart, with upload progress): {id, status}. */
export function uploadImport(formData, onProgress) {
  return uploadForm("/api/imports/", formData, onProgress);
}

// --- notations (舞踊譜) ----------------------------------------------------------

export function listNotations(params = new URLSearchParams()) {
  return json("GET", `/api/notations/?${params}`);
}

export function getNotation(id) {
  return json("GET", `/api/notations/${id}/`);
}

export function createNotation(body) {
  return json("POST", "/api/notations/", { json: body });
}

export function updateNotation(id, body) {
  return json("PATCH", `/api/notations/${id}/`, { json: body });
}

/** The symbols one may place: [{id, code, part, titles, example, length, usable, refusal}]. */
export function notationPalette(params = new URLSearchParams()) {
  return json("GET", `/api/notations/palette/?${params}`);
}

/** The generated motion, in the capture motion endpoint's format. */
export async function getNotationMotion(id) {
  const resp = await binaryGet(`/api/notations/${id}/motion/`);
  return {
    nFrames: parseInt(resp.headers.get("X-Buyofu-Frames"), 10),
    nPoints: parseInt(resp.headers.get("X-Buyofu-Points"), 10),
    fps: parseFloat(resp.headers.get("X-Buyofu-Fps")),
    buffer: await resp.arrayBuffer(),
  };
}

/** Where the browser downloads the BVH of a notation's generated motion. */
export function notationBvhUrl(id) {
  return `/api/notations/${id}/bvh/`;
}

/** The BVH of a notation's generated motion: {blob, filename}; a refusal is an ApiError. */
export async function getNotationBvh(id) {
  const resp = await binaryGet(notationBvhUrl(id));
  const disposition = resp.headers.get("Content-Disposition") || "";
  const m = /filename="?([^";]+)"?/.exec(disposition);
  return { blob: await resp.blob(), filename: m ? m[1] : `notation-${id}.bvh` };
}

export function transcribeCapture(body) {
  return json("POST", "/api/notations/transcribe/", { json: body });
}

// --- Buyo-fu symbols, suggestions, the primitive library (SYMBOLS-CONTRACT.md, "API") ---

/** Every page of a paginated list (follows `next`), or the list itself when unpaginated. */
async function allPages(url) {
  const out = [];
  while (url) {
    const page = await json("GET", url);
    if (Array.isArray(page)) return page;
    out.push(...page.results);
    url = page.next;
  }
  return out;
}

/** Primitives (one page): part, capture, run, symbol, genre, performer, min/max duration, current. */
export function listPrimitives(params) {
  return json("GET", `/api/primitives/?${params.toString()}`);
}

/** The most similar primitives of one: [{primitive, distance}], nearest first. */
export function similarPrimitives(id, k = 20) {
  return json("GET", `/api/primitives/${id}/similar/?k=${encodeURIComponent(k)}`);
}

/** Symbols (one page): part, q (code or title), genre, performer, capture, ordering. */
export function listSymbols(params) {
  return json("GET", `/api/symbols/?${params.toString()}`);
}

export function getSymbol(id) {
  return json("GET", `/api/symbols/${id}/`);
}

/** A symbol by hand (confirmed): {part, members, exemplar?, code?, title_ja?, ...}. */
export function createSymbol(body) {
  return json("POST", "/api/symbols/", { json: body });
}

/** Change code, titles, descriptions, exemplar or visibility. */
export function updateSymbol(id, body) {
  return json("PATCH", `/api/symbols/${id}/`, { json: body });
}

export function deleteSymbol(id) {
  return json("DELETE", `/api/symbols/${id}/`);
}

/** The members a reader may see (all pages). */
export function symbolMembers(id) {
  return allPages(`/api/symbols/${id}/members/`);
}

/** Add and remove members; adding a member of another symbol moves it. */
export function changeMembers(id, { add = [], remove = [] }) {
  return json("POST", `/api/symbols/${id}/members/`, { json: { add, remove } });
}

/** A new symbol of some of the members: 201 the new symbol. */
export function splitSymbol(id, body) {
  return json("POST", `/api/symbols/${id}/split/`, { json: body });
}

/** Move the other symbol's members into this one (the other is deleted): the kept one. */
export function mergeSymbols(id, otherId) {
  return json("POST", `/api/symbols/${id}/merge/`, { json: { other: otherId } });
}

export function symbolHistory(id) {
  return allPages(`/api/symbols/${id}/history/`);
}

/** Start clustering: {part, captures, runs?, method?, n_symbols?} → 202 {id, status}. */
export function startSuggestion(body) {
  return json("POST", "/api/suggestions/", { json: body });
}

/** The user's own suggestions, newest first (first page). */
export async function listSuggestions() {
  const body = await json("GET", "/api/suggestions/");
  return Array.isArray(body) ? body : body.results;
}

export function getSuggestion(id) {
  return json("GET", `/api/suggestions/${id}/`);
}

export function cancelSuggestion(id) {
  return json("POST", `/api/suggestions/${id}/cancel/`, { json: {} });
}

/** Store the gallery's working copy of the clusters ({clusters, unassigned}, ids), or
 * null to go back to the method's suggestion; `revision`: the working_revision it was
 * made on (409 if another browser saved since). The suggestion as stored. */
export function saveWorking(id, working, revision) {
  return json("PATCH", `/api/suggestions/${id}/`, { json: { working, revision } });
}

/** Confirm a cluster as a symbol: {draft, revision?} (a draft of the working copy) or
 * {cluster, members?}, with code?, title_ja?, title_en?. */
export function confirmCluster(id, body) {
  return json("POST", `/api/suggestions/${id}/confirm/`, { json: body });
}

/** Poll a suggestion until it is finished; onProgress(suggestion) after every answer. */
export async function waitForSuggestion(id, onProgress, intervalMs = 700, isStopped = () => false) {
  for (;;) {
    const s = await getSuggestion(id);
    if (onProgress) onProgress(s);
    if (["succeeded", "failed", "canceled"].includes(s.status) || isStopped()) return s;
    await new Promise((r) => setTimeout(r, intervalMs));
  }
}

/** Captures the user may see (all pages, 200 a page): for choosing what to cluster. */
export function allCaptures(params = new URLSearchParams()) {
  const q = new URLSearchParams(params);
  q.set("page_size", "200");
  return allPages(`/api/captures/?${q}`);
}

/** Change a capture's metadata (PATCH); answers the capture. */
export function updateCapture(id, fields) {
  return json("PATCH", `/api/captures/${id}/`, { json: fields });
}

/** Delete a capture with its files and runs. */
export async function deleteCapture(id) {
  const resp = await request("DELETE", `/api/captures/${id}/`);
  if (!resp.ok) {
    let body = null;
    try {
      body = await resp.json();
    } catch {
      body = null;
    }
    throw new ApiError(serverText(errorMessage(body, resp.status)), resp.status, body);
  }
}

/** The URL of a run's boundaries or primitives as a file: what = "boundaries" | "primitives", as = "csv" | "json". */
export function downloadUrl(runId, what, as) {
  return `/api/runs/${runId}/${what}/?as=${as}`;
}

/** The capture's whole ingest report, as JSON (a link for the page). */
export function reportUrl(captureId) {
  return `/api/captures/${captureId}/report/`;
}

/** The URL of a capture's original file. */
export function originalFileUrl(captureId) {
  return `/api/captures/${captureId}/file/`;
}

/** A few front-view poses across the take, for a thumbnail. */
export function getPoses(captureId, n = 5) {
  return json("GET", `/api/captures/${captureId}/poses/?n=${n}`);
}

/** The pose strips of several captures in one request: {capture id: strip}. */
export async function getPoseStrips(captureIds, n = 5) {
  if (!captureIds.length) return {};
  const q = new URLSearchParams({ n: String(n) });
  for (const id of captureIds) q.append("capture", id);
  return (await json("GET", `/api/captures/pose-strips/?${q}`)).results;
}
