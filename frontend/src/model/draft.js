/**
 * An unsaved correction kept in the browser's storage (localStorage), one per capture:
 * the pure part (the key, the document and its checks); editor.js does the storing.
 */

import { isValidBoundaries } from "./boundaries.js";

export const DRAFT_VERSION = 1;

/** One draft per signed-in user and capture ("-": anonymous), so that people sharing a
 * lab machine's browser do not get each other's corrections back. */
export function draftKey(captureId, user = "") {
  return `buyofu.draft.${user || "-"}.${captureId}`;
}

/** The stored text of a correction of `captureId`, started from run `baseRun`. */
export function encodeDraft(captureId, baseRun, boundaries, savedAt = new Date()) {
  return JSON.stringify({ version: DRAFT_VERSION, capture: captureId, base: baseRun, savedAt: savedAt.toISOString(), boundaries });
}

/**
 * The stored correction, or null when there is none or it does not fit this capture
 * (another capture, another version, a boundary outside 1 .. nFrames-1, unsorted).
 */
export function decodeDraft(text, captureId, nFrames) {
  if (!text) return null;
  let doc;
  try {
    doc = JSON.parse(text);
  } catch {
    return null;
  }
  if (!doc || doc.version !== DRAFT_VERSION || doc.capture !== captureId) return null;
  if (!doc.boundaries || typeof doc.boundaries !== "object" || Array.isArray(doc.boundaries)) return null;
  for (const list of Object.values(doc.boundaries)) {
    if (!Array.isArray(list) || !list.every(Number.isInteger) || !isValidBoundaries(list, nFrames)) return null;
  }
  return { base: doc.base || null, savedAt: doc.savedAt || "", boundaries: doc.boundaries };
}
