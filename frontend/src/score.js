/** The score of the shown run against a manual run, per part, beside the lanes. */

import * as api from "./api.js";
import { PARTS } from "./model/boundaries.js";
import { manualRuns, runLabel, runMenuLabel } from "./model/runs.js";
import { partName, serverText, t } from "./i18n.js";

function fmt(v, digits = 2) {
  return v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
}

/** The table's headings (short, as the paper writes them) and their legend's keys. */
export const HEADINGS = [
  ["p", "P"],
  ["r", "R"],
  ["f1", "F1"],
  ["offset", "Δ s"],
  ["cn", "C_n %"],
  ["en", "E_n s"],
];

/** Every heading explained, under the table (the headings carry the same as a tooltip). */
function legend() {
  const details = document.createElement("details");
  details.className = "score-legend";
  const summary = document.createElement("summary");
  summary.textContent = t("score.legend");
  details.appendChild(summary);
  const dl = document.createElement("dl");
  for (const [key, h] of HEADINGS) {
    const dt = document.createElement("dt");
    dt.textContent = h;
    const dd = document.createElement("dd");
    dd.textContent = t(`score.head.${key}`);
    dl.append(dt, dd);
  }
  details.appendChild(dl);
  return details;
}

export function createScorePanel(els, hub) {
  let seq = 0;

  function fillChoices(runs, pick) {
    const manual = manualRuns(runs);
    const keep = pick || els.against.value;
    els.against.replaceChildren(new Option("—", ""));
    for (const r of manual) {
      const o = new Option(runMenuLabel(r), r.id);
      o.title = runLabel(r);
      els.against.appendChild(o);
    }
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
    const against = (hub.state.runs || []).find((r) => r.id === score.against);
    cap.textContent = t("score.caption", { run: runLabel(hub.state.run), against: against ? runLabel(against) : String(score.against).slice(0, 8), tol: fmt(score.tolerance_s, 3) });
    table.appendChild(cap);
    const head = document.createElement("tr");
    {
      const th = document.createElement("th");
      th.scope = "col";
      th.textContent = t("score.part");
      head.appendChild(th);
    }
    for (const [key, h] of HEADINGS) {
      const th = document.createElement("th");
      th.scope = "col";
      th.dataset.key = key;
      const abbr = document.createElement("abbr");
      abbr.textContent = h;
      abbr.title = t(`score.head.${key}`);
      th.appendChild(abbr);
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
    els.out.appendChild(legend());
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
