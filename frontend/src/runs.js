/**
 * The runs panel: parameters (method from a fixed list) → POST a new run and follow its
 * progress; the run list (choose the run shown); a comparison of two runs.
 */

import * as api from "./api.js";
import { diffRuns } from "./model/diff.js";
import { PARTS } from "./model/boundaries.js";
import { isFinished, runLabel, runRequest, runWhat } from "./model/runs.js";
import { partName, serverText, t } from "./i18n.js";

export function createRunsPanel(els, hub, actions) {
  const methodBoxes = els.form.querySelectorAll("[data-method]");
  function showMethod() {
    for (const box of methodBoxes) box.hidden = box.dataset.method !== els.method.value;
  }
  els.method.addEventListener("change", showMethod);
  showMethod();

  els.form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const values = Object.fromEntries(new FormData(els.form).entries());
    els.start.disabled = true;
    els.status.textContent = "";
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

  function renderList(runs) {
    els.rows.replaceChildren();
    if (!runs.length) {
      const tr = document.createElement("tr");
      const td = document.createElement("td");
      td.colSpan = 4;
      td.textContent = t("runs.none");
      tr.appendChild(td);
      els.rows.appendChild(tr);
    }
    const shown = hub.state.run ? hub.state.run.id : null;
    for (const r of runs) {
      const tr = document.createElement("tr");
      tr.dataset.run = r.id;
      tr.dataset.kind = r.kind;
      tr.dataset.status = r.status;
      if (r.id === shown) tr.classList.add("current");
      const cells = [runWhat(r), t(`status.${r.status}`), (r.created_at || "").replace("T", " ").slice(0, 19)];
      for (const c of cells) {
        const td = document.createElement("td");
        td.textContent = c;
        tr.appendChild(td);
      }
      const td = document.createElement("td");
      if (r.id === shown) {
        td.textContent = t("runs.current");
      } else if (r.status === "succeeded") {
        const b = document.createElement("button");
        b.type = "button";
        b.textContent = t("runs.show");
        b.setAttribute("aria-label", `${t("runs.show")}: ${runLabel(r)}`);
        b.addEventListener("click", () => actions.showRun(r.id));
        td.appendChild(b);
      } else if (!isFinished(r)) {
        td.textContent = `${Math.round((r.progress || 0) * 100)} %`;
      } else if (r.error) {
        td.textContent = serverText(r.error).slice(0, 80);
      }
      tr.appendChild(td);
      els.rows.appendChild(tr);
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
      for (const r of done) sel.appendChild(new Option(runLabel(r), r.id));
      sel.value = value;
    }
    compare();
  }

  const cache = new Map();
  async function full(id) {
    if (!cache.has(id)) cache.set(id, await api.getRun(id));
    return cache.get(id);
  }

  async function compare() {
    const a = els.cmpA.value;
    const b = els.cmpB.value;
    els.compareOut.replaceChildren();
    if (!a || !b || a === b) {
      els.compareOut.textContent = t("compare.pick");
      return;
    }
    try {
      const [ra, rb] = await Promise.all([full(a), full(b)]);
      const cap = hub.state.capture;
      const tol = Math.max(1, Math.round((10 / 30) * cap.fps)); // the scoring default, 1/3 s
      const diff = diffRuns(ra, rb, tol);
      hub.set("compare", { a: ra, b: rb, diff });
      const ul = document.createElement("ul");
      ul.className = "compare";
      for (const part of PARTS) {
        const d = diff[part];
        if (!d) continue;
        const li = document.createElement("li");
        li.dataset.part = part;
        if (d.unavailable) {
          li.textContent = `${partName(part)}: ${t("lane.unavailable", { reason: serverText(d.unavailable) })}`;
        } else {
          li.textContent = t("compare.summary", {
            part: partName(part),
            added: d.added.length,
            removed: d.removed.length,
            shifted: d.shifted.length,
            same: d.same.length,
          });
          const details = [];
          if (d.added.length) details.push(`${t("compare.added")}: ${d.added.join(", ")}`);
          if (d.removed.length) details.push(`${t("compare.removed")}: ${d.removed.join(", ")}`);
          if (d.shifted.length) details.push(`${t("compare.shifted")}: ${d.shifted.map((s) => `${s.from}→${s.to}`).join(", ")}`);
          if (details.length) {
            const small = document.createElement("div");
            small.className = "meta mono";
            small.textContent = details.join(" · ");
            li.appendChild(small);
          }
        }
        ul.appendChild(li);
      }
      els.compareOut.appendChild(ul);
    } catch (err) {
      els.compareOut.textContent = err.message;
    }
  }
  els.cmpA.addEventListener("change", compare);
  els.cmpB.addEventListener("change", compare);

  hub.on("runs", renderList);
  hub.on("run", () => renderList(hub.state.runs || []));
}
