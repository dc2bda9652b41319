/** The library's notations (舞踊譜): the list, a new one, a draft transcribed from a capture. */

import * as api from "./api.js";
import { t } from "./i18n.js";

const $ = (id) => document.getElementById(id);

function entry(n) {
  const li = document.createElement("li");
  li.dataset.notation = n.id;
  const h = document.createElement("h3");
  const a = document.createElement("a");
  a.href = `/notations/${n.id}/`;
  a.textContent = n.title;
  h.appendChild(a);
  const p = document.createElement("p");
  p.className = "meta";
  // when it was last saved (UTC, to the minute): drafts of one capture read alike
  const saved = (n.updated_at || n.created_at || "").replace("T", " ").slice(0, 16);
  p.textContent = [t("notation.by", { owner: n.owner }), t("notation.items", { n: n.n_items }), t(`visibility.${n.visibility}`), saved ? `${saved} UTC` : ""]
    .filter(Boolean)
    .join(" · ");
  li.append(h, p);
  return li;
}

async function load() {
  const list = $("notation-list");
  try {
    const body = await api.listNotations(new URLSearchParams({ page_size: "24" }));
    list.replaceChildren(...body.results.map(entry));
    if (!body.results.length) {
      const li = document.createElement("li");
      li.className = "meta";
      li.textContent = t("notation.listEmpty");
      list.appendChild(li);
    }
  } catch (err) {
    list.textContent = err.message;
  }
}

async function fillCaptures() {
  const sel = $("n-transcribe-capture");
  if (!sel) return;
  const body = await api.listCaptures(new URLSearchParams({ page_size: "100" }));
  sel.replaceChildren(
    ...body.results.map((c) => {
      const o = document.createElement("option");
      o.value = c.id;
      o.textContent = c.title || c.original_name;
      return o;
    }),
  );
}

const form = $("n-new");
if (form) {
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    try {
      const n = await api.createNotation({ title: $("n-new-title").value.trim() || t("notation.newTitle") });
      location.href = `/notations/${n.id}/`;
    } catch (err) {
      $("n-new-status").textContent = err.message;
    }
  });
  $("n-transcribe").addEventListener("submit", async (ev) => {
    ev.preventDefault();
    $("n-new-status").textContent = t("notation.transcribing");
    try {
      const n = await api.transcribeCapture({ capture: $("n-transcribe-capture").value });
      location.href = `/notations/${n.id}/`;
    } catch (err) {
      $("n-new-status").textContent = err.message;
    }
  });
  fillCaptures().catch((err) => {
    $("n-new-status").textContent = err.message;
  });
}
load();
