import { test } from "node:test";
import assert from "node:assert/strict";
import { formatName, reportRows, rotationOrders, runNotes } from "../src/model/report.js";

// the message lookup as the page has it: the key with its values, so the test sees both
const t = (key, vars = {}) => (Object.keys(vars).length ? `${key}${JSON.stringify(vars)}` : key);

// the report of CMU 86_01.bvh as the reader writes it (abridged)
const BVH = {
  format: "bvh",
  fps: 120,
  n_frames: 4579,
  n_points: 38,
  source_units: "cm",
  scale_to_metres: 0.01,
  up_axis: "Y",
  up_axis_source: "format",
  rotation_orders: { root: "ZYX", lfemur: "ZYX" },
  mixed_rotation_orders: false,
  missing_share: {},
  assumptions: ["BVH has no unit; the rest pose's largest extent, 169 along X, read as cm"],
  warnings: ["the file holds 2 more frames after the 4579 that 'Frames:' declares; they were not read"],
  extra: { file_fps: 120, distinct_rotation_orders: ["ZYX"] },
};
const PART_MAP = {
  roles: { root: "root", head: "head", chest: "thorax", right_hand: "rhand", left_hand: "lhand", right_foot: "rfoot" },
};

test("the report names the format, frames, units, up axis, rotation orders and points", () => {
  const { rows } = reportRows(BVH, PART_MAP, t);
  const byLabel = Object.fromEntries(rows);
  assert.equal(byLabel["report.format"], "BVH");
  assert.equal(byLabel["report.frames"], 'report.framesValue{"frames":4579,"fps":"120"}');
  assert.equal(byLabel["report.units"], 'report.unitsValue{"units":"cm","scale":"0.01"}');
  assert.equal(byLabel["report.up"], "Y (report.upSource.format)");
  assert.equal(byLabel["report.rotations"], "ZYX");
  assert.equal(byLabel["report.points"], "38");
  assert.ok(!("report.missing" in byLabel), "nothing missing: no row");
});

test("an ASF's length multiplier is said in words, not as 'in/0.45'", () => {
  const { rows } = reportRows({ ...BVH, format: "asf_amc", source_units: "in/0.45", scale_to_metres: 0.0254 / 0.45 }, PART_MAP, t);
  assert.equal(Object.fromEntries(rows)["report.units"], 'report.unitsValue{"units":"report.unitsAcclaim{\\"length\\":\\"0.45\\"}","scale":"0.05644"}');
});

test("a rate given at upload is shown beside the file's own", () => {
  const { rows } = reportRows({ ...BVH, fps: 60 }, PART_MAP, t);
  const frames = Object.fromEntries(rows)["report.frames"];
  assert.match(frames, /"fps":"60"/);
  assert.match(frames, /report\.fileFps\{"fps":"120"\}/);
});

test("each part names the points that feed it, and says when none does", () => {
  const { parts } = reportRows(BVH, PART_MAP, t);
  assert.deepEqual(parts, [
    ["role.root", "root"],
    ["HD", "head"],
    ["BD", "thorax"],
    ["RAM", "rhand"],
    ["LAM", "lhand"],
    ["LG", "role.right_foot: rfoot"],
  ]);
  const none = reportRows(BVH, { roles: { root: "root" } }, t).parts;
  assert.deepEqual(none.slice(1).map(([, v]) => v), Array(5).fill("report.unmapped"));
});

test("warnings come before assumptions, each through the server-text translation", () => {
  const { notes } = reportRows(BVH, PART_MAP, t, (s) => `<${s.slice(0, 8)}>`);
  assert.deepEqual(notes, [
    ["warning", "<the file>"],
    ["assumption", "<BVH has >"],
  ]);
});

test("mixed rotation orders are listed and marked; missing samples are listed, largest first", () => {
  const mixed = { ...BVH, rotation_orders: { a: "ZYX", b: "XYZ" }, mixed_rotation_orders: true, extra: {} };
  assert.deepEqual(rotationOrders(mixed), ["ZYX", "XYZ"]);
  assert.equal(Object.fromEntries(reportRows(mixed, null, t).rows)["report.rotations"], "ZYX, XYZ (report.mixed)");
  const share = Object.fromEntries([...Array(7)].map((_, i) => [`m${i}`, (i + 1) / 100]));
  const missing = Object.fromEntries(reportRows({ ...BVH, missing_share: share }, null, t).rows)["report.missing"];
  assert.equal(missing, 'm6 7 %, m5 6 %, m4 5 %, m3 4 %, m2 3 %, report.more{"n":2}');
});

test("a C3D report without rotations or units still reads", () => {
  const c3d = { format: "c3d", fps: 60, n_frames: 10, n_points: 5, up_axis: "Z", up_axis_source: "assumed" };
  const { rows, parts, notes } = reportRows(c3d, undefined, t);
  const byLabel = Object.fromEntries(rows);
  assert.equal(byLabel["report.format"], "C3D");
  assert.equal(byLabel["report.up"], "Z (report.upSource.assumed)");
  assert.ok(!("report.rotations" in byLabel) && !("report.units" in byLabel));
  assert.deepEqual(parts, []);
  assert.deepEqual(notes, []);
});

test("a run's notes are listed in part order, once for the parts that share one", () => {
  const result = {
    parts: {
      LG: { available: true, notes: ["the take is 0.10 s long, under 0.5 s: too short"] },
      HD: { available: false, reason: "no head point", notes: [] },
      RAM: {
        available: true,
        notes: ["rhand: 2 gap(s) in its position of at most 0.5 s bridged", "the take is 0.10 s long, under 0.5 s: too short"],
      },
      LAM: { available: true },
    },
  };
  const upper = (s) => s.toUpperCase();
  assert.deepEqual(runNotes(result, upper, (r) => `n/a: ${r}`), [
    [["HD"], "n/a: NO HEAD POINT"], // the lane cuts it to its width; here it is whole
    [["RAM"], "RHAND: 2 GAP(S) IN ITS POSITION OF AT MOST 0.5 S BRIDGED"],
    [["RAM", "LG"], "THE TAKE IS 0.10 S LONG, UNDER 0.5 S: TOO SHORT"],
  ]);
  assert.deepEqual(runNotes(null), []);
  assert.deepEqual(runNotes({ boundaries: {} }), []); // a manual run has no parts' notes
});

test("a format is named the same way on every page", () => {
  assert.equal(formatName("asf_amc"), "ASF/AMC"); // the header and the library said ASF_AMC
  assert.equal(formatName("sensor_csv"), "CSV");
  assert.equal(formatName("bvh"), "BVH");
  assert.equal(formatName("fbx"), "FBX");
  assert.equal(formatName(undefined), "");
});
