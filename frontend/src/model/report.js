/**
 * What the reader found in a capture's file (its ingest report, `capture.ingest`, and
 * the part map it chose, `capture.part_map`) as rows for the capture page; no DOM.
 * `t` is the message lookup (i18n.t); `text` turns a server text into the page's
 * language (i18n.serverText).
 */

import { PART_ROLES } from "./markers.js";

export const PART_ORDER = ["HD", "BD", "RAM", "LAM", "LG"];

const FORMAT_NAMES = { bvh: "BVH", asf_amc: "ASF/AMC", c3d: "C3D", sensor_csv: "CSV" };

/** A capture's format as the pages name it ("asf_amc" is "ASF/AMC" everywhere). */
export function formatName(format) {
  return FORMAT_NAMES[format] || (format || "").toUpperCase();
}

/** A number as the page shows it: up to 4 significant digits, no trailing zeros. */
function num(x) {
  return Number.isFinite(x) ? String(Number(x.toPrecision(4))) : "?";
}

/** The distinct rotation orders of the report, in file order. */
export function rotationOrders(ingest) {
  const given = ingest?.extra?.distinct_rotation_orders;
  if (Array.isArray(given) && given.length) return given;
  return [...new Set(Object.values(ingest?.rotation_orders || {}))];
}

/**
 * `{rows: [[label, value]...], parts: [[part, value]...], notes: [[kind, text]...]}`:
 * the file's format, frames and rate, units, up axis, rotation orders and points; which
 * joints or markers feed each part (and the waist they are taken from); then each
 * warning and assumption of the reader, warnings first.
 */
export function reportRows(ingest, partMap, t, text = (s) => s) {
  const r = ingest || {};
  const rows = [];
  rows.push([t("report.format"), FORMAT_NAMES[r.format] || r.format || "?"]);
  let frames = t("report.framesValue", { frames: r.n_frames ?? "?", fps: num(r.fps) });
  const fileFps = r.extra?.file_fps;
  if (Number.isFinite(fileFps) && Number.isFinite(r.fps) && Math.abs(fileFps - r.fps) > 1e-9) {
    frames += ` ${t("report.fileFps", { fps: num(fileFps) })}`;
  }
  rows.push([t("report.frames"), frames]);
  if (r.source_units) {
    // an ASF's ":units length 0.45" is stored as "in/0.45": a value is 1/0.45 inch
    const acclaim = /^in\/([0-9.eE+-]+)$/.exec(r.source_units);
    const units = acclaim ? t("report.unitsAcclaim", { length: acclaim[1] }) : r.source_units;
    rows.push([t("report.units"), t("report.unitsValue", { units, scale: num(r.scale_to_metres) })]);
  }
  if (r.up_axis) {
    const source = r.up_axis_source ? t(`report.upSource.${r.up_axis_source}`) : "";
    rows.push([t("report.up"), source ? `${r.up_axis} (${source})` : r.up_axis]);
  }
  const orders = rotationOrders(r);
  if (orders.length) {
    rows.push([t("report.rotations"), orders.join(", ") + (r.mixed_rotation_orders ? ` (${t("report.mixed")})` : "")]);
  }
  rows.push([t("report.points"), String(r.n_points ?? "?")]);

  const parts = [];
  const roles = partMap?.roles || {};
  if (partMap) {
    parts.push([t("role.root"), roles.root || t("report.unmapped")]);
    for (const part of PART_ORDER) {
      const names = PART_ROLES[part].map((role) => [role, roles[role]]).filter(([, name]) => name);
      let value = t("report.unmapped");
      if (names.length === 1 && PART_ROLES[part].length === 1) value = names[0][1];
      else if (names.length) value = names.map(([role, name]) => `${t(`role.${role}`)}: ${name}`).join(", ");
      parts.push([part, value]);
    }
  }
  const missing = Object.entries(r.missing_share || {})
    .filter(([, share]) => share > 0)
    .sort((a, b) => b[1] - a[1]);
  if (missing.length) {
    const shown = missing.slice(0, 5).map(([name, share]) => `${name} ${num(share * 100)} %`);
    if (missing.length > 5) shown.push(t("report.more", { n: missing.length - 5 }));
    rows.push([t("report.missing"), shown.join(", ")]);
  }
  const notes = [
    ...(r.warnings || []).map((s) => ["warning", text(s)]),
    ...(r.assumptions || []).map((s) => ["assumption", text(s)]),
  ];
  return { rows, parts, notes };
}

/**
 * A run's notes, `[[parts, text]...]`: for a part the method could not segment, why
 * (`result.parts[part].reason`, through `unavailable`: the lane shows it too, cut to the
 * lane's width), then what the method says of each part (gaps bridged or not, pieces
 * between long gaps, the body frame used, a take too short for boundaries), as the run's
 * JSON has them in `result.parts[part].notes`. A text several parts share is listed once
 * with all of them (`parts` in part order), where it first comes.
 */
export function runNotes(result, text = (s) => s, unavailable = (reason) => reason) {
  const byText = new Map();
  const parts = result?.parts || {};
  const add = (part, said) => {
    if (!byText.has(said)) byText.set(said, []);
    const list = byText.get(said);
    if (!list.includes(part)) list.push(part);
  };
  for (const part of PART_ORDER) {
    const pr = parts[part];
    if (!pr) continue;
    if (pr.available === false && pr.reason) add(part, unavailable(text(pr.reason)));
    for (const note of pr.notes || []) add(part, text(note));
  }
  return [...byText].map(([said, list]) => [list, said]);
}
