/**
 * The runs panel: parameters (method from a fixed list) → POST a new run and follow its
 * progress; the run list (name, what made it, the parameters that differ from the
 * defaults; choose the run shown; the owner names a run); a comparison of two runs: a
 * side-by-side table of their parameters and primitive counts, and per part the
 * boundaries B adds, removes and shifts against A, counted, in seconds, listed on demand.
 */

import * as api from "./api.js";
import { diffRuns, diffSummary, formatAt, toleranceFrames } from "./model/diff.js";
import { PARTS } from "./model/boundaries.js";
import { isFinished, paramSummary, runLabel, runMenuLabel, runRequest, runWhat, runsSideBySide } from "./model/runs.js";
import { partName, serverText, t } from "./i18n.js";

/** The comparison marks: a glyph each, so shape tells them apart as well as colour. */
export const COMPARE_GLYPHS = { added: "▲", removed: "▽", shifted: "◆" };

function el(tag, props = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === "dataset") Object.assign(e.dataset, v);
    else if (k in e) e[k] = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

export function createRunsPanel(els, hub, actions) {
  const methodBoxes = els.form.querySelectorAll("[data-method]");
  function showMethod() {
    for (const box of methodBoxes) box.hidden = box.dataset.method !== els.method.value;
  }
  els.method.addEventListener("change", showMethod);
  showMethod();

  // thr_d is entered in seconds; its frames at the paper's 30 fps are shown beside it
  const thrD = els.form.querySelector("[name=thr_d_s]");
  const thrDFrames = els.form.querySelector("#r-thr-d-frames");
  function showThrDFrames() {
    const s = parseFloat(thrD.value);
    thrDFrames.textContent = Number.isFinite(s) ? t("runs.thrDFrames", { frames: (s * 30).toFixed(1) }) : "";
  }
  if (thrD && thrDFrames) {
    thrD.addEventListener("input", showThrDFrames);
    showThrDFrames();
  }

  els.form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const values = Object.fromEntries(new FormData(els.form).entries());
    els.start.disabled = true;
    els.status.textContent = "";
    els.status.classList.remove("error");
    els.progress.value = 0;
    try {
      const body = runRequest(els.method.value, values);
      const run = await api.startRun(hub.state.capture.id, body);
      els.status.textContent = t("runs.started");
      await actions.reloadRuns();
      const done = await api.waitForRun(run.id, (r) => {
        els.progress.value = r.progress || 0;
        els.status.textContent = t("runs.progress", { status: t(`status.${r.status}`), pct: Math.round((r.progress || 0) * 100) });
      });
      els.status.textContent = done.status === "failed" ? t("upload.failed", { error: serverText(done.error) }) : t("runs.progress", { status: t(`status.${done.status}`), pct: 100 });
      await actions.reloadRuns();
      if (done.status === "succeeded") await actions.showRun(done.id);
    } catch (err) {
      els.status.textContent = err.message;
      els.status.classList.add("error");
    } finally {
      els.start.disabled = false;
    }
  });

  function mayRename() {
    const cap = hub.state.capture;
    const user = document.body.dataset.user;
    return Boolean(cap && user && cap.owner === user);
  }

  /** The run's name cell: label (or what made it) and the parameters that differ. */
  function nameCell(r) {
    const td = el("td", { className: "run-name" });
    const head = el("span", { className: "run-title" }, r.label || runWhat(r));
    td.append(head);
    const sub = [r.label ? runWhat(r) : "", paramSummary(r)].filter(Boolean).join(" · ");
    if (sub) td.append(el("span", { className: "run-params meta" }, sub));
    td.title = `${runLabel(r)} (${r.id})`;
    return td;
  }

  function startRename(tr, r) {
    const cell = tr.querySelector(".run-name");
    const input = el("input", { type: "text", maxLength: 120, value: r.label || "", className: "run-label-input" });
    input.setAttribute("aria-label", t("runs.labelFor", { run: runLabel(r) }));
    const save = el("button", { type: "button", className: "run-label-save" }, t("runs.labelSave"));
    const cancel = el("button", { type: "button" }, t("runs.labelCancel"));
    const form = el("div", { className: "run-label-form" }, input, save, cancel);
    cell.replaceChildren(form);
    input.focus();
    input.select();
    const done = async (ok) => {
      if (!ok) {
        renderList(hub.state.runs || []);
        return;
      }
      save.disabled = true;
      try {
        await api.renameRun(r.id, input.value.trim());
        cache.delete(r.id);
        await actions.reloadRuns();
        els.status.textContent = t("runs.labelSaved");
        els.status.classList.remove("error");
      } catch (err) {
        els.status.textContent = err.message;
        els.status.classList.add("error");
        save.disabled = false;
      }
    };
    save.addEventListener("click", () => done(true));
    cancel.addEventListener("click", () => done(false));
    input.addEventListener("keydown", (ev) => {
      if (ev.key === "Enter") {
        ev.preventDefault();
        done(true);
      } else if (ev.key === "Escape") {
        ev.preventDefault();
        done(false);
      }
      ev.stopPropagation(); // typing a name does not play or step the player
    });
  }

  function renderList(runs) {
    els.rows.replaceChildren();
    if (!runs.length) {
      els.rows.append(el("tr", {}, el("td", { colSpan: 4 }, t("runs.none"))));
    }
    const shown = hub.state.run ? hub.state.run.id : null;
    const rename = mayRename();
    for (const r of runs) {
      const tr = el("tr", { dataset: { run: r.id, kind: r.kind, status: r.status } });
      if (r.id === shown) tr.classList.add("current");
      tr.append(nameCell(r), el("td", { className: "run-status" }, t(`status.${r.status}`)), el("td", { className: "mono run-when", title: r.created_at || "" }, (r.created_at || "").replace("T", " ").slice(5, 16)));
      const td = el("td", { className: "run-actions" });
      if (r.id === shown) {
        td.append(t("runs.current"));
      } else if (r.status === "succeeded") {
        const b = el("button", { type: "button" }, t("runs.show"));
        b.setAttribute("aria-label", `${t("runs.show")}: ${runLabel(r)}`);
        b.addEventListener("click", () => actions.showRun(r.id));
        td.append(b);
      } else if (!isFinished(r)) {
        td.append(`${Math.round((r.progress || 0) * 100)} %`);
      } else if (r.error) {
        td.append(serverText(r.error).slice(0, 80));
      }
      if (rename) {
        const b = el("button", { type: "button", className: "run-rename" }, t("runs.rename"));
        b.setAttribute("aria-label", t("runs.labelFor", { run: runLabel(r) }));
        b.addEventListener("click", () => startRename(tr, r));
        td.append(" ", b);
      }
      tr.append(td);
      els.rows.append(tr);
    }
    const done = runs.filter((r) => r.status === "succeeded");
    const ids = done.map((r) => r.id);
    let a = els.cmpA.value;
    let b = els.cmpB.value;
    if (!ids.includes(a) || !ids.includes(b) || a === b) {
      // default: the two newest finished runs, older as A
      a = ids[1] || "";
      b = ids[0] || "";
    }
    for (const [sel, value] of [
      [els.cmpA, a],
      [els.cmpB, b],
    ]) {
      sel.replaceChildren(new Option("—", ""));
      for (const r of done) {
        const o = new Option(runMenuLabel(r), r.id);
        o.title = runLabel(r);
        sel.appendChild(o);
      }
      sel.value = value;
      sel.title = value ? runLabel(done.find((r) => r.id === value)) : "";
    }
    compare();
  }

  const cache = new Map();
  async function full(id) {
    if (!cache.has(id)) cache.set(id, await api.getRun(id));
    return cache.get(id);
  }

  function sideBySide(ra, rb) {
    const table = el("table", { className: "compare-table" });
    table.append(el("caption", { className: "sr-only" }, t("compare.tableCaption")));
    table.append(el("thead", {}, el("tr", {}, el("th", { scope: "col" }, t("compare.what")), el("th", { scope: "col" }, t("compare.runA")), el("th", { scope: "col" }, t("compare.runB")))));
    const body = el("tbody");
    let countsHeader = false;
    for (const row of runsSideBySide(ra, rb, PARTS)) {
      if (row.kind === "count" && !countsHeader) {
        countsHeader = true;
        body.append(el("tr", { className: "group" }, el("th", { scope: "rowgroup", colSpan: 3 }, t("compare.countsHead"))));
      }
      let name;
      if (row.kind === "meta") name = t(`compare.${row.key}`);
      else if (row.kind === "count") name = partName(row.key);
      else name = row.unit && row.unit !== "×" ? `${row.key} (${row.unit === "share" ? t("units.share") : row.unit})` : row.key;
      const cell = (v) => el("td", {}, v === null || v === "" ? "—" : String(v));
      const tr = el("tr", { dataset: { key: row.key, kind: row.kind } });
      const th = el("th", { scope: "row" }, name);
      if (row.differs) {
        tr.classList.add("differs");
        th.append(el("span", { className: "differs-mark", title: t("compare.differs") }, " ≠"));
      }
      tr.append(th, cell(row.a), cell(row.b));
      body.append(tr);
    }
    if (!body.querySelector("[data-kind=param]")) {
      body.insertBefore(el("tr", {}, el("td", { colSpan: 3, className: "meta" }, t("compare.sameParams"))), body.querySelector(".group"));
    }
    table.append(body);
    return table;
  }

  function diffTable(summary, withFrames) {
    const table = el("table", { className: "compare-counts" });
    table.append(el("caption", {}, t("compare.countsCaption")));
    const head = el("tr", {}, el("th", { scope: "col" }, t("compare.part")));
    for (const kind of ["added", "removed", "shifted", "same"]) {
      const th = el("th", { scope: "col" });
      if (kind !== "same") th.append(el("span", { className: `cmp-glyph ${kind}`, "aria-hidden": "true" }, COMPARE_GLYPHS[kind]), " ");
      th.append(t(`compare.${kind}`));
      head.append(th);
    }
    head.append(el("th", { scope: "col" }, t("compare.meanShift")));
    table.append(el("thead", {}, head));
    const body = el("tbody");
    for (const part of PARTS) {
      const d = summary[part];
      if (!d) continue;
      const tr = el("tr", { dataset: { part } });
      tr.append(el("th", { scope: "row" }, part));
      if (d.unavailable) {
        tr.append(el("td", { colSpan: 5, className: "meta" }, t(`compare.unavailable.${d.unavailable}`)));
        body.append(tr);
        continue;
      }
      for (const kind of ["added", "removed", "shifted", "same"]) tr.append(el("td", { dataset: { kind } }, String(d.counts[kind])));
      tr.append(el("td", {}, d.meanShiftS === null ? "—" : `${d.meanShiftS.toFixed(3)} s`));
      body.append(tr);
      const items = [
        ...d.added.map((x) => ["added", `+ ${formatAt(x.t, x.frame, withFrames)}`]),
        ...d.removed.map((x) => ["removed", `− ${formatAt(x.t, x.frame, withFrames)}`]),
        ...d.shifted.map((x) => ["shifted", `${formatAt(x.fromS, x.from, withFrames)} → ${formatAt(x.toS, x.to, withFrames)} (${x.deltaS >= 0 ? "+" : ""}${x.deltaS.toFixed(2)} s)`]),
      ];
      if (items.length) {
        const details = el("details", { className: "compare-list", dataset: { part } });
        details.append(el("summary", {}, t("compare.listFor", { part: partName(part), n: items.length })));
        const ul = el("ul");
        for (const [kind, text] of items) ul.append(el("li", { dataset: { kind } }, el("span", { className: `cmp-glyph ${kind}`, "aria-hidden": "true" }, COMPARE_GLYPHS[kind]), ` ${t(`compare.${kind}`)}: ${text}`));
        details.append(ul);
        body.append(el("tr", { className: "list-row" }, el("td", { colSpan: 6 }, details)));
      }
    }
    table.append(body);
    return table;
  }

  let cmpSeq = 0;
  async function compare() {
    const mine = ++cmpSeq;
    const a = els.cmpA.value;
    const b = els.cmpB.value;
    const open = new Set([...els.compareOut.querySelectorAll(".compare-list[open]")].map((d) => d.dataset.part));
    els.compareOut.replaceChildren();
    els.compareTable.replaceChildren();
    if (!a || !b || a === b) {
      els.compareOut.textContent = t("compare.pick");
      hub.set("compare", null);
      return;
    }
    try {
      const [ra, rb] = await Promise.all([full(a), full(b)]);
      if (mine !== cmpSeq) return; // a newer choice is being compared
      const cap = hub.state.capture;
      const diff = diffRuns(ra, rb, toleranceFrames(cap.fps));
      hub.set("compare", { a: ra, b: rb, diff });
      els.compareTable.append(sideBySide(ra, rb));
      els.compareOut.append(diffTable(diffSummary(diff, cap.fps), els.compareFrames.checked));
      for (const d of els.compareOut.querySelectorAll(".compare-list")) d.open = open.has(d.dataset.part);
    } catch (err) {
      if (mine === cmpSeq) els.compareOut.textContent = err.message;
    }
  }
  els.cmpA.addEventListener("change", compare);
  els.cmpB.addEventListener("change", compare);
  els.compareFrames.addEventListener("change", compare);

  hub.on("runs", (runs) => {
    for (const r of runs) if (cache.has(r.id) && cache.get(r.id).label !== r.label) cache.set(r.id, { ...cache.get(r.id), label: r.label });
    renderList(runs);
  });
  hub.on("run", () => renderList(hub.state.runs || []));
}
