/** The library: filters in the URL, cards from GET /api/captures/, pages. */

import * as api from "../api.js";
import { filtersToParams, formatDuration, pageCount, paramsToFilters } from "../model/query.js";
import { t } from "../i18n.js";

const $ = (id) => document.getElementById(id);
const form = $("filters");
const PAGE_SIZE = 12;
let state = paramsToFilters(location.search);

for (const [k, v] of Object.entries(state.filters)) if (form.elements[k]) form.elements[k].value = v;

function card(c) {
  const li = document.createElement("li");
  li.className = "card";
  li.dataset.capture = c.id;
  const h = document.createElement("h2");
  const a = document.createElement("a");
  a.href = `/captures/${c.id}/`;
  a.textContent = c.title || c.original_name || t("library.untitled");
  h.appendChild(a);
  const dl = document.createElement("dl");
  const rows = [
    ["performer", c.performer_name || c.performer_romanized || t("library.noPerformer")],
    ["genre", c.genre || t("library.noGenre")],
    ["duration", formatDuration(c.duration_s)],
  ];
  for (const [key, value] of rows) {
    const dt = document.createElement("dt");
    dt.textContent = t(`card.${key}`);
    const dd = document.createElement("dd");
    dd.className = key;
    dd.textContent = value;
    dl.append(dt, dd);
  }
  li.append(h, dl);
  if (c.tags && c.tags.length) {
    const p = document.createElement("p");
    p.className = "tags";
    for (const tag of c.tags) {
      const s = document.createElement("span");
      s.className = "tag";
      s.textContent = tag;
      p.appendChild(s);
    }
    li.appendChild(p);
  }
  const meta = document.createElement("p");
  meta.className = "meta";
  meta.textContent = `${c.format} · ${c.fps} fps · ${c.visibility}${c.latest_run ? ` · ${c.latest_run.method} ${c.latest_run.status}` : ""}`;
  li.appendChild(meta);
  return li;
}

async function load() {
  const params = filtersToParams(state.filters, state.page);
  history.replaceState(null, "", params.toString() ? `?${params}` : location.pathname);
  params.set("page_size", String(PAGE_SIZE));
  const status = $("library-status");
  try {
    const body = await api.listCaptures(params);
    const cards = $("cards");
    cards.replaceChildren(...body.results.map(card));
    const pages = pageCount(body.count, PAGE_SIZE);
    status.textContent = body.count ? t("library.count", { n: body.count }) : t("library.empty");
    $("page-label").textContent = t("library.page", { page: state.page, pages });
    $("prev").disabled = state.page <= 1;
    $("next").disabled = state.page >= pages;
    document.body.dataset.loaded = "true";
  } catch (err) {
    status.textContent = err.message;
    if (err.status === 404 && state.page > 1) {
      state.page = 1;
      load();
    }
  }
}

form.addEventListener("submit", (ev) => {
  ev.preventDefault();
  state = { filters: Object.fromEntries(new FormData(form).entries()), page: 1 };
  load();
});
form.addEventListener("reset", () => {
  setTimeout(() => {
    state = { filters: {}, page: 1 };
    load();
  });
});
$("prev").addEventListener("click", () => {
  state.page -= 1;
  load();
});
$("next").addEventListener("click", () => {
  state.page += 1;
  load();
});
load();
