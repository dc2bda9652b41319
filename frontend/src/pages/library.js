/** The library: filters and sort order in the URL, cards from GET /api/captures/, pages. */

import * as api from "../api.js";
import { filtersToParams, formatDuration, pageCount, paramsToFilters } from "../model/query.js";
import { poseStrip } from "../model/poses.js";
import { formatName } from "../model/report.js";
import { t } from "../i18n.js";

const $ = (id) => document.getElementById(id);
const form = $("filters");
const PAGE_SIZE = 12;
const SVG = "http://www.w3.org/2000/svg";
const STRIP_W = 240;
const STRIP_H = 72;
let state = paramsToFilters(location.search);

for (const [k, v] of Object.entries(state.filters)) if (form.elements[k] && v) form.elements[k].value = v;

/** A small SVG for five poses across the take (drawn by drawStrip when they come). */
function stripFor(c) {
  const svg = document.createElementNS(SVG, "svg");
  svg.setAttribute("class", "pose-strip");
  svg.setAttribute("viewBox", `0 0 ${STRIP_W} ${STRIP_H}`);
  svg.setAttribute("role", "img");
  svg.setAttribute("aria-label", t("card.poses"));
  svg.dataset.capture = c.id;
  return svg;
}

function drawStrip(svg, body) {
  if (!body) {
    svg.dataset.poses = "0"; // no strip (the motion is unreadable or gone): the card stays
    return;
  }
  for (const pose of poseStrip(body, STRIP_W, STRIP_H)) {
    for (const [x1, y1, x2, y2] of pose.segments) {
      const l = document.createElementNS(SVG, "line");
      for (const [k, v] of Object.entries({ x1, y1, x2, y2 })) l.setAttribute(k, v.toFixed(1));
      svg.appendChild(l);
    }
    if (!pose.segments.length) {
      for (const [x, y] of pose.points) {
        const d = document.createElementNS(SVG, "circle");
        d.setAttribute("cx", x.toFixed(1));
        d.setAttribute("cy", y.toFixed(1));
        d.setAttribute("r", "1.2");
        svg.appendChild(d);
      }
    }
  }
  svg.dataset.poses = String(body.poses.length);
}

/** Every card's strip from one request (the anonymous rate limit counts requests). */
async function drawStrips(cards) {
  const svgs = [...cards.querySelectorAll("svg.pose-strip")];
  let strips = {};
  try {
    strips = await api.getPoseStrips(svgs.map((s) => s.dataset.capture), 5);
  } catch {
    strips = {};
  }
  for (const svg of svgs) drawStrip(svg, strips[svg.dataset.capture]);
}

function runText(run) {
  if (!run) return t("card.noRun");
  const method = run.kind === "manual" ? t("runs.manual") : run.method;
  return t("card.latestRun", { method, status: t(`status.${run.status}`) });
}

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
    ["primitives", c.current_primitives ? t("card.primitivesCount", { n: c.current_primitives }) : t("card.noRun")],
  ];
  for (const [key, value] of rows) {
    const dt = document.createElement("dt");
    dt.textContent = t(`card.${key}`);
    const dd = document.createElement("dd");
    dd.className = key;
    dd.textContent = value;
    dl.append(dt, dd);
  }
  dl.querySelector("dd.primitives").dataset.count = String(c.current_primitives ?? 0);
  li.append(stripFor(c), h, dl);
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
  meta.textContent = [`${formatName(c.format)} · ${c.fps} fps`, t(`visibility.${c.visibility}`), runText(c.latest_run)].join(" · ");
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
    drawStrips(cards);
    const pages = pageCount(body.count, PAGE_SIZE);
    status.textContent = body.count ? t("library.count", { n: body.count }) : t("library.empty");
    $("page-label").textContent = t("library.page", { page: state.page, pages });
    $("pager").hidden = body.count === 0; // nothing to page through (it said "page 1 of 1")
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

function fromForm() {
  return { filters: Object.fromEntries(new FormData(form).entries()), page: 1 };
}

/** A refusal of the filters as typed (a key of the catalogue), or null. */
function filtersProblem(filters) {
  const lo = parseFloat(filters.min_duration);
  const hi = parseFloat(filters.max_duration);
  if (Number.isFinite(lo) && Number.isFinite(hi) && lo > hi) return "library.minOverMax";
  return null;
}

form.addEventListener("submit", (ev) => {
  ev.preventDefault();
  const next = fromForm();
  const problem = filtersProblem(next.filters);
  if (problem) {
    // said, not sent: the list would be empty without a reason
    $("library-status").textContent = t(problem);
    return;
  }
  state = next;
  load();
});
// a new sort order applies at once (the filters' text waits for "Filter")
$("f-ordering").addEventListener("change", () => {
  state = fromForm();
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
