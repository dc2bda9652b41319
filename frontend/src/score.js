/** The score of the shown run against a manual run, per part, beside the lanes. */

import * as api from "./api.js";
import { PARTS } from "./model/boundaries.js";
import { manualRuns, runLabel } from "./model/runs.js";
import { partName, serverText, t } from "./i18n.js";

function fmt(v, digits = 2) {
  return v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
}

export function createScorePanel(els, hub) {
  let seq = 0;

  function fillChoices(runs, pick) {
    const manual = manualRuns(runs);
    const keep = pick || els.against.value;
    els.against.replaceChildren(new Option("—", ""));
    for (const r of manual) els.against.appendChild(new Option(runLabel(r), r.id));
    els.against.value = manual.some((r) => r.id === keep) ? keep : manual[0] ? manual[0].id : "";
  }

  async function update() {
    const run = hub.state.run;
    const against = els.against.value;
    const mine = ++seq;
    els.out.replaceChildren();
    if (!run || !against) {
      els.out.textContent = t("score.none");
      hub.set("score", null);
      return;
    }
    try {
      const tol = parseFloat(els.tol.value);
      const score = await api.getScore(run.id, against, Number.isFinite(tol) ? tol : 1 / 3);
      if (mine !== seq) return;
      hub.set("score", score);
      render(score);
    } catch (err) {
      if (mine === seq) els.out.textContent = err.message;
    }
  }

  function render(score) {
    const table = document.createElement("table");
    table.className = "score-table";
    const cap = document.createElement("caption");
    cap.textContent = `${runLabel(hub.state.run)} vs ${String(score.against).slice(0, 8)} (±${fmt(score.tolerance_s, 3)} s)`;
    table.appendChild(cap);
    const head = document.createElement("tr");
    for (const h of ["", "P", "R", "F1", "Δ s", "C_n %", "E_n s"]) {
      const th = document.createElement("th");
      th.scope = "col";
      th.textContent = h;
      head.appendChild(th);
    }
    const thead = document.createElement("thead");
    thead.appendChild(head);
    table.appendChild(thead);
    const body = document.createElement("tbody");
    for (const part of PARTS) {
      const s = score.parts[part];
      if (!s) continue;
      const tr = document.createElement("tr");
      tr.dataset.part = part;
      const th = document.createElement("th");
      th.scope = "row";
      th.textContent = part;
      th.title = partName(part);
      tr.appendChild(th);
      const cells = s.available
        ? [fmt(s.precision), fmt(s.recall), fmt(s.f1), fmt(s.mean_offset_s, 3), fmt(s.c_n, 1), fmt(s.e_n_s, 3)]
        : [t("score.unavailable", { reason: serverText(s.reason) }), "", "", "", "", ""];
      for (const c of cells) {
        const td = document.createElement("td");
        td.textContent = c;
        tr.appendChild(td);
      }
      body.appendChild(tr);
    }
    table.appendChild(body);
    els.out.appendChild(table);
  }

  els.against.addEventListener("change", update);
  els.tol.addEventListener("change", update);
  hub.on("runs", (runs) => {
    fillChoices(runs);
    update();
  });
  hub.on("run", update);

  return {
    /** Choose a manual run as the reference and show the given run's score against it. */
    scoreAgainst(manualId) {
      fillChoices(hub.state.runs || [], manualId);
      update();
    },
  };
}
