import { test } from "node:test";
import assert from "node:assert/strict";
import { setMessages } from "../src/i18n.js";
import { formatParam, paramSummary, runLabel, runMenuLabel, runsSideBySide } from "../src/model/runs.js";

setMessages({ "runs.defaults": "default parameters", "runs.manual": "manual", "source.hand": "by hand", "source.truth": "truth file {name}", "units.share": "share" });

const base = { id: "0123456789ab", kind: "auto", method: "yukawa2004", created_at: "2026-12-15T06:40:12.5Z", label: "" };

test("two runs that differ only in thr_d read differently", () => {
  const a = { ...base, params_changed: {} };
  const b = { ...base, id: "fedcba987654", params_changed: { thr_d_s: 20 / 30 } };
  assert.equal(paramSummary(a), "default parameters");
  assert.equal(paramSummary(b), "thr_d_s = 0.667 s");
  assert.notEqual(runLabel(a).replace(/·[^·]*$/, ""), runLabel(b).replace(/·[^·]*$/, ""));
  assert.equal(runLabel(b), "yukawa2004 [thr_d_s = 0.667 s] · 12-15 06:40 · fedcba");
});

test("a menu's label leads with what tells runs apart in a narrow box: the name, then the time", () => {
  const b = { ...base, id: "fedcba987654", params_changed: { thr_d_s: 20 / 30 } };
  assert.equal(runMenuLabel(b), "12-15 06:40 · yukawa2004 [thr_d_s = 0.667 s] · fedcba");
  assert.equal(runMenuLabel({ ...b, label: "slow" }), "slow · 12-15 06:40 · yukawa2004 [thr_d_s = 0.667 s] · fedcba");
  const later = { ...b, id: "aaaaaa", created_at: "2026-12-15T07:02:00Z" };
  assert.notEqual(runMenuLabel(b).slice(0, 12), runMenuLabel(later).slice(0, 12));
});

test("a curator's name leads the label; a manual run says so in the catalogue's words", () => {
  assert.match(runLabel({ ...base, label: "fast passages", params_changed: {} }), /^fast passages · yukawa2004 \[default parameters\]/);
  assert.match(runLabel({ ...base, kind: "manual", method: "manual", source: "" }), /^manual \(by hand\) · /);
  assert.match(runLabel({ ...base, kind: "manual", method: "manual", source: "hand" }), /^manual \(by hand\) · /);
  assert.match(runLabel({ ...base, kind: "manual", method: "manual", source: "truth file x.json" }), /^manual \(truth file x.json\) · /);
});

test("parameters are shown with their units", () => {
  assert.equal(formatParam("thr_d_s", 0.5), "0.5 s");
  assert.equal(formatParam("thr_v", 0.03), "0.03 (share)");
  assert.equal(formatParam("analysis_fps", 0), "0 fps");
  assert.equal(formatParam("localise", "speed"), "speed");
});

test("side by side: changed parameters and counts per part, differences flagged", () => {
  const parts = (n) => ({ available: true, boundaries: [], primitives: Array.from({ length: n }, (_, i) => [i, i + 1]) });
  const a = { ...base, params: { thr_d_s: 1 / 3, thr_v: 0.02 }, params_changed: {}, result: { parts: { RAM: parts(4), LAM: { available: false } } } };
  const b = { ...base, label: "B", params: { thr_d_s: 2 / 3, thr_v: 0.02 }, params_changed: { thr_d_s: 2 / 3 }, result: { parts: { RAM: parts(3), LAM: { available: false } } } };
  const rows = runsSideBySide(a, b, ["HD", "RAM", "LAM"]);
  const byKey = Object.fromEntries(rows.map((r) => [r.key, r]));
  assert.equal(byKey.label.differs, true);
  assert.equal(byKey.method.differs, false);
  assert.deepEqual([byKey.thr_d_s.a, byKey.thr_d_s.b, byKey.thr_d_s.unit, byKey.thr_d_s.differs], ["0.333 s", "0.667 s", "s", true]);
  assert.equal(byKey.thr_v, undefined); // the same default in both: not a row
  assert.deepEqual([byKey.RAM.a, byKey.RAM.b, byKey.RAM.differs], [4, 3, true]);
  assert.deepEqual([byKey.LAM.a, byKey.LAM.b, byKey.LAM.differs], [null, null, false]);
  assert.equal(byKey.HD, undefined); // in neither run
});
