/**
 * The capture's metadata panel (side column): performer, genre, licence, citation and the
 * rest as a list; for its owner a form that changes them (PATCH) and a button that deletes
 * the capture (DELETE, after a confirmation). And the downloads of the shown run.
 */

import * as api from "./api.js";
import { t } from "./i18n.js";

/** The fields shown and edited, in order: [field, kind]. */
export const FIELDS = [
  ["title", "text"],
  ["performer_name", "text"],
  ["performer_romanized", "text"],
  ["piece", "text"],
  ["genre", "text"],
  ["place", "text"],
  ["capture_date", "date"],
  ["capture_system", "text"],
  ["licence", "text"],
  ["citation", "textarea"],
  ["tags", "text"],
  ["visibility", "select"],
  ["notes", "textarea"],
];
const VISIBILITIES = ["private", "internal", "public"];

function shown(capture, field) {
  const v = capture[field];
  if (field === "tags") return (v || []).join(", ");
  if (field === "visibility") return t(`visibility.${v}`);
  return v ?? "";
}

/** The PATCH body: the fields whose value differs from the capture's. */
export function changedFields(capture, values) {
  const out = {};
  for (const [field] of FIELDS) {
    if (!(field in values)) continue;
    const raw = String(values[field] ?? "").trim();
    if (field === "tags") {
      const tags = raw.split(",").map((s) => s.trim()).filter(Boolean);
      if (tags.join(",") !== (capture.tags || []).join(",")) out.tags = tags;
    } else if (field === "capture_date") {
      if ((capture.capture_date || "") !== raw) out.capture_date = raw || null;
    } else if ((capture[field] ?? "") !== raw) {
      out[field] = raw;
    }
  }
  return out;
}

export function createMetadataPanel(els, hub, actions) {
  let capture = null;

  function renderList() {
    els.list.replaceChildren();
    const rows = [
      ...FIELDS.filter(([f]) => f !== "title").map(([f]) => [t(`field.${f}`), shown(capture, f)]),
      [t("field.owner"), capture.owner || ""],
      [t("field.file"), null],
      [t("field.uploaded"), (capture.created_at || "").replace("T", " ").slice(0, 16)],
    ];
    for (const [label, value] of rows) {
      const dt = document.createElement("dt");
      dt.textContent = label;
      const dd = document.createElement("dd");
      if (value === null) {
        const a = document.createElement("a");
        a.href = api.originalFileUrl(capture.id);
        a.textContent = capture.original_name;
        dd.appendChild(a);
      } else {
        dd.textContent = value || t("meta.none");
      }
      els.list.append(dt, dd);
    }
  }

  function renderForm() {
    els.form.replaceChildren();
    for (const [field, kind] of FIELDS) {
      const box = document.createElement("div");
      if (kind === "textarea" || field === "title") box.className = "wide";
      const label = document.createElement("label");
      label.htmlFor = `meta-${field}`;
      label.textContent = t(`field.${field}`);
      let input;
      if (kind === "select") {
        input = document.createElement("select");
        for (const v of VISIBILITIES) input.appendChild(new Option(t(`visibility.${v}`), v));
      } else if (kind === "textarea") {
        input = document.createElement("textarea");
        input.rows = 2;
      } else {
        input = document.createElement("input");
        input.type = kind;
      }
      input.id = `meta-${field}`;
      input.name = field;
      input.value = field === "tags" ? (capture.tags || []).join(", ") : capture[field] ?? "";
      box.append(label, input);
      els.form.appendChild(box);
    }
    const bar = document.createElement("div");
    bar.className = "wide actions";
    const save = document.createElement("button");
    save.type = "submit";
    save.className = "primary";
    save.id = "meta-save";
    save.textContent = t("meta.save");
    const del = document.createElement("button");
    del.type = "button";
    del.className = "danger";
    del.id = "meta-delete";
    del.textContent = t("meta.delete");
    del.addEventListener("click", remove);
    const cancel = document.createElement("button");
    cancel.type = "button";
    cancel.id = "meta-cancel";
    cancel.textContent = t("meta.cancel");
    cancel.addEventListener("click", () => editing(false));
    bar.append(save, cancel, del);
    els.form.appendChild(bar);
  }

  /** The form in place of the list while editing; the list (and an Edit button) otherwise. */
  function editing(on) {
    els.editBox.hidden = !on;
    els.list.hidden = on;
    editButton.hidden = on;
    if (on) {
      renderForm();
      els.form.elements[0].focus();
    }
  }

  const editButton = document.createElement("button");
  editButton.type = "button";
  editButton.id = "meta-edit-start";
  editButton.textContent = t("meta.edit");
  editButton.hidden = true;
  editButton.addEventListener("click", () => editing(true));
  els.list.after(editButton);

  async function save(ev) {
    ev.preventDefault();
    const body = changedFields(capture, Object.fromEntries(new FormData(els.form).entries()));
    els.status.classList.remove("error");
    if (!Object.keys(body).length) {
      els.status.textContent = t("meta.unchanged");
      return;
    }
    try {
      capture = { ...capture, ...(await api.updateCapture(capture.id, body)) };
      els.status.textContent = t("meta.saved");
      renderList();
      editing(false);
      actions.onSaved(capture);
    } catch (err) {
      els.status.textContent = err.message;
      els.status.classList.add("error");
    }
  }

  async function remove() {
    if (!window.confirm(t("meta.deleteConfirm"))) return;
    try {
      await api.deleteCapture(capture.id);
      els.status.textContent = t("meta.deleted");
      location.assign("/");
    } catch (err) {
      els.status.textContent = err.message;
      els.status.classList.add("error");
    }
  }

  function renderDownloads(run) {
    els.downloads.replaceChildren();
    if (!run || run.status !== "succeeded") {
      els.downloads.textContent = t("download.none");
      return;
    }
    for (const what of ["boundaries", "primitives"]) {
      const label = document.createElement("span");
      label.textContent = t(`download.${what}`);
      els.downloads.appendChild(label);
      for (const as of ["csv", "json"]) {
        const a = document.createElement("a");
        a.href = api.downloadUrl(run.id, what, as);
        a.download = "";
        a.dataset.download = `${what}.${as}`;
        a.textContent = as.toUpperCase();
        a.setAttribute("aria-label", t("download.aria", { what: t(`download.${what}`), as: as.toUpperCase() }));
        els.downloads.appendChild(a);
      }
    }
  }

  els.form.addEventListener("submit", save);
  hub.on("run", renderDownloads);
  renderDownloads(hub.state.run);

  return {
    show(c) {
      capture = c;
      renderList();
      const mine = Boolean(document.body.dataset.user) && document.body.dataset.user === c.owner;
      els.editBox.hidden = true;
      editButton.hidden = !mine;
    },
  };
}
