import { test } from "node:test";
import assert from "node:assert/strict";

import { importFields, importProblem, isFinished, jobRows, progressMessage } from "../src/model/archives.js";

test("an ELAN file needs its capture, a zip does not", () => {
  assert.equal(importProblem("", ""), "archives.noFile");
  assert.equal(importProblem("take.EAF", ""), "archives.eafNeedsCapture");
  assert.equal(importProblem("take.eaf", "c1"), null);
  assert.equal(importProblem("archive.zip", ""), null);
  assert.deepEqual(importFields("archive.zip", "c1"), { file: "archive.zip" });
  assert.deepEqual(importFields("take.eaf", "c1"), { file: "take.eaf", capture: "c1" });
});

test("progress messages follow the runs' statuses", () => {
  assert.deepEqual(progressMessage("export", { status: "queued" }), ["archives.exportQueued", {}]);
  assert.deepEqual(progressMessage("import", { status: "running", progress: 0.456 }), ["archives.importRunning", { pct: 46 }]);
  assert.deepEqual(progressMessage("import", { status: "failed", error: "manifest.json: bad" }), [
    "archives.failed",
    { error: "manifest.json: bad" },
  ]);
  assert.equal(isFinished({ status: "canceled" }), true);
  assert.equal(isFinished({ status: "running" }), false);
});

test("recent jobs are listed newest first, exports with their download", () => {
  const rows = jobRows(
    [{ id: "e1", created_at: "2026-12-15T07:00:00Z", download: "/api/exports/e1/download/" }],
    [{ id: "i1", created_at: "2026-12-15T08:00:00Z" }],
  );
  assert.deepEqual(
    rows.map((r) => [r.kind, r.job.id, r.href]),
    [
      ["import", "i1", null],
      ["export", "e1", "/api/exports/e1/download/"],
    ],
  );
});

test("an import's summary reads from its counts", async () => {
  const { importSummary } = await import("../src/model/archives.js");
  assert.deepEqual(importSummary({ added: { captures: 0, runs: 0 }, existing: { captures: 2 } }), [
    "archives.nothingAdded",
    {},
  ]);
  assert.deepEqual(importSummary({ added: { captures: 2, runs: 3, primitives: 40, symbols: 1 } }), [
    "archives.added",
    { captures: 2, runs: 3, primitives: 40, symbols: 1 },
  ]);
  assert.deepEqual(importSummary({ added: { runs: 1 }, run: "r1" }), ["archives.addedRun", { run: "r1" }]);
});
