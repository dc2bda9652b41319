/** Archives page model: no DOM, unit-tested in node (test/archives.test.js). */

const FINISHED = ["succeeded", "failed", "canceled"];

export function isFinished(job) {
  return FINISHED.includes(job.status);
}

/** Why the import form cannot be sent yet (a message key), or null. */
export function importProblem(fileName, captureId) {
  if (!fileName) return "archives.noFile";
  if (fileName.toLowerCase().endsWith(".eaf") && !captureId) return "archives.eafNeedsCapture";
  return null;
}

/** The form fields of an import: the file, and the capture only for an ELAN file. */
export function importFields(fileName, captureId) {
  const fields = { file: fileName };
  if (fileName.toLowerCase().endsWith(".eaf") && captureId) fields.capture = captureId;
  return fields;
}

/** A job's progress message: [key, vars] for the status line. */
export function progressMessage(kind, job) {
  const pct = Math.round((job.progress || 0) * 100);
  if (job.status === "queued") return [`archives.${kind}Queued`, {}];
  if (job.status === "running") return [`archives.${kind}Running`, { pct }];
  if (job.status === "failed") return ["archives.failed", { error: job.error || job.status }];
  if (job.status === "canceled") return ["archives.canceled", {}];
  return [null, {}];
}

/** One line of the recent-jobs list: newest first, exports and imports together. */
export function jobRows(exports, imports) {
  const rows = [
    ...exports.map((j) => ({ kind: "export", job: j, href: j.download || null })),
    ...imports.map((j) => ({ kind: "import", job: j, href: null })),
  ];
  rows.sort((a, b) => (a.job.created_at < b.job.created_at ? 1 : a.job.created_at > b.job.created_at ? -1 : 0));
  return rows;
}

/** What an import added, as [key, vars]: from the counts, so it reads in the page's language. */
export function importSummary(summary) {
  const added = (summary && summary.added) || {};
  if (summary && summary.run) return ["archives.addedRun", { run: summary.run }];
  if (!Object.values(added).some((n) => n > 0)) return ["archives.nothingAdded", {}];
  return [
    "archives.added",
    {
      captures: added.captures || 0,
      runs: added.runs || 0,
      primitives: added.primitives || 0,
      symbols: added.symbols || 0,
    },
  ];
}
