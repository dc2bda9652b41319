/** Archives: export selected captures as one zip (progress, then the download link);
 * import a zip or an ELAN file (upload progress, then the import's); recent jobs. */

import * as api from "../api.js";
import { importFields, importProblem, importSummary, jobRows, progressMessage } from "../model/archives.js";
import { formatBytes } from "../model/query.js";
import { serverText, t } from "../i18n.js";
import { initFilePicks } from "../filepick.js";

const $ = (id) => document.getElementById(id);
initFilePicks();

function line(el, [key, vars]) {
  if (key) el.textContent = t(key, vars);
}

async function fillCaptures() {
  const list = $("export-captures");
  const select = $("import-capture");
  const page = await api.listCaptures(new URLSearchParams({ page_size: "200", ordering: "-created_at" }));
  list.replaceChildren();
  select.replaceChildren(select.options[0]);
  if (!page.results.length) {
    const li = document.createElement("li");
    li.textContent = t("archives.noCaptures");
    list.appendChild(li);
  }
  for (const c of page.results) {
    const li = document.createElement("li");
    const box = document.createElement("input");
    box.type = "checkbox";
    box.value = c.id;
    box.id = `x-${c.id}`;
    const label = document.createElement("label");
    label.htmlFor = box.id;
    label.textContent = `${c.title || c.original_name} (${c.original_name}, ${c.owner})`;
    li.append(box, label);
    list.appendChild(li);
    if (c.owner === document.body.dataset.user) {
      const o = document.createElement("option");
      o.value = c.id;
      o.textContent = `${c.title || c.original_name} (${c.original_name})`;
      select.appendChild(o);
    }
  }
}

async function showJobs() {
  const ul = $("jobs");
  const { exports, imports } = await api.listArchiveJobs();
  ul.replaceChildren();
  const rows = jobRows(exports, imports);
  if (!rows.length) {
    const li = document.createElement("li");
    li.textContent = t("archives.none");
    ul.appendChild(li);
  }
  for (const { kind, job, href } of rows) {
    const li = document.createElement("li");
    const what = kind === "export" ? t("archives.export") : t("archives.import", { name: job.original_name });
    const when = new Date(job.created_at).toLocaleString(document.documentElement.lang || undefined);
    li.textContent = t("archives.job", { kind: what, when, status: t(`status.${job.status}`) });
    if (job.error) li.textContent += ` — ${job.error}`;
    else if (kind === "import" && job.status === "succeeded") {
      const [key, vars] = importSummary(job.summary);
      li.textContent += ` — ${t(key, vars)}`;
      for (const w of job.summary.warnings || []) li.textContent += ` ⚠ ${serverText(w)}`;
    }
    if (href) {
      const a = document.createElement("a");
      a.href = href;
      a.textContent = t("archives.download");
      li.append(" ", a);
    }
    ul.appendChild(li);
  }
}

$("export-all").addEventListener("click", () => {
  for (const box of $("export-captures").querySelectorAll("input[type=checkbox]")) box.checked = true;
});

$("export-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const status = $("export-status");
  const error = $("export-error");
  const link = $("export-link");
  error.textContent = "";
  link.hidden = true;
  const ids = [...$("export-captures").querySelectorAll("input:checked")].map((b) => b.value);
  if (!ids.length) {
    error.textContent = t("archives.pickFirst");
    return;
  }
  $("export-send").disabled = true;
  $("export-progress").value = 0;
  try {
    const started = await api.startExport(ids);
    const job = await api.waitForJob(api.getExport, started.id, (j) => {
      $("export-progress").value = j.progress || 0;
      line(status, progressMessage("export", j));
    });
    if (job.status === "succeeded") {
      const s = job.summary;
      status.textContent = t("archives.exportDone", {
        size: formatBytes(job.size_bytes),
        captures: s.captures,
        runs: s.runs,
        primitives: s.primitives,
        symbols: s.symbols,
      });
      link.href = job.download;
      link.hidden = false;
    } else {
      status.textContent = "";
      line(error, progressMessage("export", job));
    }
    $("export-form").dataset.done = job.status;
    await showJobs();
  } catch (err) {
    error.textContent = err.message;
  } finally {
    $("export-send").disabled = false;
  }
});

/** What the import warns of (an ELAN file that links another take's media), listed. */
function showImportWarnings(summary) {
  const warnings = (summary && summary.warnings) || [];
  const ul = $("import-warnings");
  ul.hidden = warnings.length === 0;
  ul.replaceChildren(
    ...warnings.map((w) => {
      const li = document.createElement("li");
      li.className = "warning";
      li.textContent = serverText(w);
      return li;
    }),
  );
}

$("import-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const status = $("import-status");
  const error = $("import-error");
  error.textContent = "";
  showImportWarnings(null);
  const file = $("import-file").files[0] || null;
  const capture = $("import-capture").value;
  const problem = importProblem(file ? file.name : "", capture);
  if (problem) {
    error.textContent = t(problem);
    return;
  }
  const data = new FormData();
  data.append("file", file, file.name);
  if (importFields(file.name, capture).capture) data.append("capture", capture);
  $("import-send").disabled = true;
  $("import-upload-progress").value = 0;
  $("import-progress").value = 0;
  try {
    const started = await api.uploadImport(data, (share) => {
      $("import-upload-progress").value = share;
      status.textContent = t("archives.sending", { pct: Math.round(share * 100) });
    });
    $("import-upload-progress").value = 1;
    const job = await api.waitForJob(api.getImport, started.id, (j) => {
      $("import-progress").value = j.progress || 0;
      line(status, progressMessage("import", j));
    });
    if (job.status === "succeeded") {
      $("import-progress").value = 1;
      const [key, vars] = importSummary(job.summary);
      status.textContent = t(key, vars);
      showImportWarnings(job.summary);
    } else {
      status.textContent = "";
      line(error, progressMessage("import", job));
    }
    $("import-form").dataset.done = job.status;
    await Promise.all([showJobs(), fillCaptures()]);
  } catch (err) {
    error.textContent = err.message;
    status.textContent = "";
  } finally {
    $("import-send").disabled = false;
  }
});

Promise.all([fillCaptures(), showJobs()]).catch((err) => {
  $("export-error").textContent = err.message;
});
