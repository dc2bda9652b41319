/**
 * Upload: drag and drop or choose one or several takes, metadata, upload progress, then
 * each first run's. Several files go one after another with the same metadata (a title
 * given applies to the first; the others are named by their file), the .asf and marker map
 * with each take that needs them.
 */

import * as api from "../api.js";
import { formatBytes } from "../model/query.js";
import { serverText, t } from "../i18n.js";
import { initFilePicks, showPicked } from "../filepick.js";

const $ = (id) => document.getElementById(id);
const form = $("upload-form");
const drop = $("drop");
const fileInput = $("file");
const status = $("upload-status");
const error = $("upload-error");
let dropped = null;

function chosen() {
  if (dropped) return dropped;
  return fileInput.files ? [...fileInput.files] : [];
}

initFilePicks();

function showChosen() {
  const files = chosen();
  if (files.length === 1) $("chosen").textContent = t("upload.chosen", { name: files[0].name, size: formatBytes(files[0].size) });
  else if (files.length > 1) $("chosen").textContent = `${t("upload.files", { n: files.length })}: ${files.map((f) => f.name).join(", ")}`;
  else $("chosen").textContent = "";
}

fileInput.addEventListener("change", () => {
  dropped = null;
  showChosen();
});
for (const ev of ["dragenter", "dragover"]) {
  drop.addEventListener(ev, (e) => {
    e.preventDefault();
    drop.classList.add("over");
  });
}
for (const ev of ["dragleave", "drop"]) drop.addEventListener(ev, () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault();
  const files = [...(e.dataTransfer ? e.dataTransfer.files : [])];
  const takes = [];
  for (const f of files) {
    const ext = f.name.toLowerCase().split(".").pop();
    if (ext === "asf") setFile($("asf"), f);
    else if (ext === "json") setFile($("markers"), f);
    else takes.push(f);
  }
  if (takes.length) dropped = takes;
  showChosen();
});
drop.addEventListener("keydown", (e) => {
  if (e.key === "Enter" || e.key === " ") {
    e.preventDefault();
    fileInput.click();
  }
});

async function fillMarkerMaps() {
  const select = $("marker-map");
  if (!select) return;
  try {
    for (const m of await api.listMarkerMaps()) {
      const o = document.createElement("option");
      o.value = m.id;
      o.textContent = `${m.name} (${m.owner})`;
      select.appendChild(o);
    }
  } catch {
    // no maps to offer (not signed in, or the list failed): the field stays at "none"
  }
}
fillMarkerMaps();

function setFile(input, f) {
  const dt = new DataTransfer();
  dt.items.add(f);
  input.files = dt.files;
  showPicked(input);
}

/** The form's fields for one take: the extra files only where the format uses them. */
function formFor(f, first) {
  const ext = f.name.toLowerCase().split(".").pop();
  const data = new FormData();
  data.append("file", f, f.name);
  for (const el of form.elements) {
    if (!el.name || el.name === "file") continue;
    if (el.name === "title" && !first) continue;
    if (el.type === "file") {
      const uses = (el.name === "asf" && ext === "amc") || (el.name === "markers" && ext === "c3d");
      if (uses && el.files && el.files[0]) data.append(el.name, el.files[0], el.files[0].name);
    } else if (el.name === "marker_map" && ext !== "c3d") {
      continue;
    } else if (el.value.trim()) {
      data.append(el.name, el.value.trim());
    }
  }
  return data;
}

/** Upload one take and follow its first run; answers the run's final status. */
/** What the reader found: frames, rate, points, units and up axis, then each of its
 * assumptions and warnings (a warning marked as one), so nothing it guessed is hidden. */
function showSummary(s) {
  $("upload-summary").textContent = t("upload.summary", {
    frames: s.n_frames,
    fps: s.fps,
    points: s.n_points,
    units: s.source_units || "?",
    up: s.up_axis || "?",
  });
  const notes = [
    ...s.warnings.map((text) => ["warning", text]),
    ...s.assumptions.map((text) => ["assumption", text]),
  ];
  $("upload-notes").replaceChildren(
    ...notes.map(([kind, text]) => {
      const li = document.createElement("li");
      li.className = kind;
      li.textContent = `${t(`upload.${kind}`)}: ${serverText(text)}`;
      return li;
    }),
  );
}

async function uploadOne(f, first, item) {
  $("upload-progress").value = 0;
  $("run-progress").value = 0;
  const body = await api.uploadCapture(formFor(f, first), (share) => {
    $("upload-progress").value = share;
    status.textContent = share < 1 ? t("upload.sending", { pct: Math.round(share * 100) }) : t("upload.reading");
  });
  $("upload-progress").value = 1;
  showSummary(body.summary);
  const link = $("capture-link");
  link.href = `/captures/${body.capture.id}/`;
  link.hidden = false;
  if (item) {
    const a = document.createElement("a");
    a.href = link.href;
    a.textContent = f.name;
    item.replaceChildren(a, document.createTextNode(`: ${t("status.queued")}`));
  }
  status.textContent = t("upload.queued");
  const run = await api.waitForRun(body.first_run.id, (r) => {
    $("run-progress").value = r.progress || 0;
    status.textContent = r.status === "queued" ? t("upload.queued") : t("upload.running", { pct: Math.round((r.progress || 0) * 100) });
  });
  $("run-progress").value = run.status === "succeeded" ? 1 : $("run-progress").value;
  if (item) {
    item.dataset.status = run.status;
    item.lastChild.textContent = `: ${t(`status.${run.status}`)}`;
  }
  if (run.status !== "succeeded") error.textContent = t("upload.failed", { error: serverText(run.error) || t(`status.${run.status}`) });
  return run.status;
}

form.addEventListener("submit", async (ev) => {
  ev.preventDefault();
  error.textContent = "";
  const files = chosen();
  if (!files.length) {
    error.textContent = t("upload.noFile");
    return;
  }
  $("send").disabled = true;
  $("capture-link").hidden = true;
  delete form.dataset.done;
  // the progress and what the reader found are below the long form: bring them in view
  $("progress-h").scrollIntoView({ block: "start", behavior: "smooth" });
  const batch = $("batch");
  batch.replaceChildren();
  const items = files.length > 1 ? files.map((f) => {
    const li = document.createElement("li");
    li.textContent = f.name;
    batch.appendChild(li);
    return li;
  }) : [null];
  let ok = 0;
  let last = "failed";
  for (const [i, f] of files.entries()) {
    try {
      last = await uploadOne(f, i === 0, items[i]);
      if (last === "succeeded") ok += 1;
    } catch (err) {
      last = "failed";
      error.textContent = files.length > 1 ? t("upload.batchItem", { name: f.name, status: err.message }) : err.message;
      status.textContent = "";
      if (items[i]) {
        items[i].dataset.status = "failed";
        items[i].textContent = t("upload.batchItem", { name: f.name, status: err.message });
      }
    }
  }
  if (files.length > 1) {
    status.textContent = t("upload.batchDone", { ok, n: files.length });
    form.dataset.done = ok === files.length ? "succeeded" : "failed";
  } else {
    if (last === "succeeded") status.textContent = t("upload.succeeded");
    form.dataset.done = last;
  }
  $("send").disabled = false;
});
