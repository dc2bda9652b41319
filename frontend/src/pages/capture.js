/** The capture page: wires the hub, the api and the panels; panels never call each other. */

import * as api from "../api.js";
import { createHub } from "../hub.js";
import { decodeMotion } from "../model/motion.js";
import { defaultRun, isFinished, runLabel } from "../model/runs.js";
import { formatDuration } from "../model/query.js";
import { partName, serverText, t } from "../i18n.js";
import { createPlayer } from "../player.js";
import { createTimelines } from "../timelines.js";
import { createPlots } from "../plots.js";
import { createRuler } from "../ruler.js";
import { createRunsPanel } from "../runs.js";
import { createEditor } from "../editor.js";
import { createScorePanel } from "../score.js";
import { mountSimilarPanel } from "../similar.js";
import { createMetadataPanel } from "../metadata.js";
import { PART_ORDER, formatName, reportRows, runNotes } from "../model/report.js";

const $ = (id) => document.getElementById(id);
const root = $("capture");
const captureId = root.dataset.captureId;
const hub = createHub();
window.buyofu = { hub }; // for the end-to-end tests and the curious

function showError(message, withLogin = false) {
  const el = $("c-error");
  el.hidden = false;
  el.textContent = message + " ";
  if (withLogin) {
    const a = document.createElement("a");
    a.href = `/accounts/login/?next=${encodeURIComponent(location.pathname)}`;
    a.textContent = t("capture.signIn");
    el.appendChild(a);
  }
}

const player = createPlayer(
  {
    play: $("play"),
    stepBack: $("step-back"),
    stepFwd: $("step-fwd"),
    speed: $("speed"),
    scrub: $("scrub"),
    frameLabel: $("frame-label"),
    loop: $("loop"),
    loopIn: $("loop-in"),
    loopOut: $("loop-out"),
    loopClear: $("loop-clear"),
    loopLabel: $("loop-label"),
  },
  hub,
);

async function showRun(id) {
  const run = await api.getRun(id);
  hub.set("run", run);
  $("lanes-run").textContent = `— ${runLabel(run)}`;
  showRunNotes(run);
  if (run.kind === "auto" && run.status === "succeeded") {
    try {
      hub.set("curves", (await api.getCurves(id)).parts);
    } catch (err) {
      hub.set("curves", null);
      $("plots-status").textContent = err.message;
    }
  } else {
    hub.set("curves", null);
  }
}

/** The shown run's notes per part, under the lanes' heading (none: hidden). */
function showRunNotes(run) {
  const notes = runNotes(run && run.result, serverText, (reason) => t("lane.unavailable", { reason }));
  $("run-notes-panel").hidden = notes.length === 0;
  $("run-notes-summary").textContent = t("run.notes", { n: notes.length });
  $("run-notes").replaceChildren(
    ...notes.map(([parts, text]) => {
      const li = document.createElement("li");
      const who = parts.map(partName).join(", "); // "RAM right arm, LG legs", in the page's language
      li.textContent = `${who}: ${text}`;
      return li;
    }),
  );
  fitWorkspace(); // shown or hidden, the lanes' height changed
}

async function reloadRuns() {
  const runs = await api.listRuns(captureId);
  hub.set("runs", runs);
  return runs;
}

let score = null;
const editorActions = createEditor(
  {
    mode: $("edit-mode"),
    add: $("edit-add"),
    part: $("edit-part"),
    del: $("edit-delete"),
    undo: $("edit-undo"),
    redo: $("edit-redo"),
    save: $("edit-save"),
    status: $("edit-status"),
    help: $("edit-help"),
    draft: $("edit-draft"),
  },
  hub,
  { reloadRuns, scoreAgainst: (id) => score && score.scoreAgainst(id) },
);

const info = document.createElement("p");
info.id = "lane-info";
info.className = "lane-info mono";
info.setAttribute("aria-live", "polite");
document.querySelector(".lanes-head").appendChild(info); // hover text, beside the heading
const timelines = createTimelines($("lanes"), info, $("legend"), hub, {
  playPrimitive: (start, end) => player.playRange(start, end),
  ...editorActions,
});
// One time axis: the ruler sets the view; the lanes and the curves (their plot area is
// the lanes' track, measured) follow it.
createRuler(
  {
    track: $("ruler-track"),
    zoomIn: $("zoom-in"),
    zoomOut: $("zoom-out"),
    zoomAll: $("zoom-all"),
    unit: $("ruler-unit"),
    wheelAreas: [$("lanes"), $("plots")],
  },
  hub,
);
createPlots($("plots"), $("plots-status"), hub, () => timelines.lanes.HD.track);

// The first screen: the workspace (player, side panels, ruler, lanes) is as tall as the
// window below its top, so the player and all five lanes are seen together.
// When the lanes take more (the run's notes opened), the workspace grows past the window
// instead: the player keeps the grid's least height (app.css .capture-grid) and its
// controls stay above the lanes' heading.
function fitWorkspace() {
  const ws = $("workspace");
  const top = ws.getBoundingClientRect().top + window.scrollY;
  const grid = ws.querySelector(".capture-grid");
  const lanes = ws.querySelector(".timelines");
  const least = grid && lanes ? parseFloat(getComputedStyle(grid).minHeight) + lanes.getBoundingClientRect().height + 12 : 0;
  root.style.setProperty("--workspace-h", `${Math.max(0, window.innerHeight - top - 6, least)}px`);
}
window.addEventListener("resize", fitWorkspace);
$("run-notes-panel").addEventListener("toggle", fitWorkspace);
fitWorkspace();
createRunsPanel(
  {
    form: $("run-form"),
    method: $("r-method"),
    start: $("run-start"),
    progress: $("run-progress"),
    status: $("run-status"),
    rows: $("run-rows"),
    cmpA: $("cmp-a"),
    cmpB: $("cmp-b"),
    compareOut: $("compare-out"),
    compareTable: $("compare-table"),
    compareFrames: $("cmp-frames"),
  },
  hub,
  { reloadRuns, showRun },
);
mountSimilarPanel($("similar-panel"), hub);
score = createScorePanel({ against: $("score-against"), tol: $("score-tol"), out: $("score-out") }, hub);

/** The line under the title: performer, piece, genre, the take's numbers, visibility. */
function metaLine(capture) {
  return [
    capture.performer_name || capture.performer_romanized,
    capture.piece,
    capture.genre,
    t("capture.meta", {
      format: formatName(capture.format),
      fps: capture.fps,
      frames: capture.n_frames,
      duration: formatDuration(capture.duration_s),
    }),
    t(`visibility.${capture.visibility}`),
  ]
    .filter(Boolean)
    .join(" · ");
}

function showHeading(capture) {
  document.title = `${capture.title || capture.original_name} · ${document.title.split(" · ").pop()}`;
  $("c-title").textContent = capture.title || capture.original_name;
  $("c-meta").textContent = metaLine(capture);
}

const metadata = createMetadataPanel(
  {
    list: $("meta-list"),
    editBox: $("meta-edit"),
    form: $("meta-form"),
    status: $("meta-status"),
    downloads: $("downloads"),
  },
  hub,
  { onSaved: showHeading },
);

/** The reader's report: what was found in the file and which points feed each part. */
function showReport(capture) {
  const { rows, parts, notes } = reportRows(capture.ingest, capture.part_map, t, serverText);
  const fill = (dl, pairs, label = (x) => x) => {
    dl.replaceChildren(
      ...pairs.flatMap(([k, v]) => {
        const dt = document.createElement("dt");
        dt.textContent = label(k);
        const dd = document.createElement("dd");
        dd.textContent = v;
        return [dt, dd];
      }),
    );
  };
  fill($("report-list"), rows);
  fill($("report-parts"), parts, (k) => (PART_ORDER.includes(k) ? partName(k) : k));
  $("report-notes").replaceChildren(
    ...notes.map(([kind, text]) => {
      const li = document.createElement("li");
      li.className = kind;
      li.textContent = `${t(`upload.${kind}`)}: ${text}`;
      return li;
    }),
  );
  $("report-json").href = api.reportUrl(capture.id);
}

async function startViewer() {
  try {
    const { createViewer } = await import("../viewer.js");
    const viewer = createViewer($("viewport"), hub);
    if (!viewer.ok) throw viewer.error;
    for (const b of document.querySelectorAll("[data-camera]")) {
      b.addEventListener("click", () => {
        if (b.dataset.camera === "mirror") b.setAttribute("aria-pressed", String(viewer.setMirror(!viewer.isMirrored())));
        else viewer.preset(b.dataset.camera);
      });
    }
    $("cam-follow").addEventListener("click", () => {
      $("cam-follow").setAttribute("aria-pressed", String(viewer.setFollow(!viewer.isFollowing())));
    });
    $("cam-trail").addEventListener("click", () => {
      if (!hub.state.part) hub.set("part", "RAM");
      $("cam-trail").setAttribute("aria-pressed", String(viewer.setTrail(!viewer.hasTrail())));
    });
    window.buyofu.viewer = viewer;
    return viewer;
  } catch (err) {
    $("viewport").textContent = `${t("player.noWebgl")} (${err.message})`;
    return null;
  }
}

async function startMarkerPanel(capture) {
  const { createMarkerPanel } = await import("../markers.js");
  const { decodeMarkers, initialAssignment } = await import("../model/markers.js");
  const els = {
    panel: $("markers-panel"),
    viewport: $("marker-viewport"),
    tip: $("marker-tip"),
    roles: $("marker-roles"),
    coverage: $("marker-coverage"),
    inferred: $("marker-inferred"),
    name: $("marker-name"),
    alsoNamed: $("marker-also-named"),
    apply: $("marker-apply"),
    saveNamed: $("marker-save-named"),
    status: $("marker-status"),
  };
  els.panel.hidden = false;
  const panel = createMarkerPanel(els, hub, {
    applyMap: (doc, saveAs) => api.applyMarkerMap(captureId, doc, saveAs),
    saveNamed: (doc) => api.createMarkerMap(doc),
    afterApply: async (body) => {
      await api.waitForRun(body.new_run.id);
      location.reload();
    },
  });
  window.buyofu.markerPanel = panel;
  hub.set("markerRole", "head");
  hub.set("markerMap", initialAssignment(capture.ingest));
  const m = await api.getMarkers(captureId);
  hub.set("markers", decodeMarkers(m.buffer, m.nFrames, m.nMarkers, m.labels));
}

async function main() {
  let capture;
  try {
    capture = await api.getCapture(captureId);
  } catch (err) {
    if (err.status === 404) showError(t("capture.notFound"), !document.body.dataset.user);
    else showError(t("capture.loadError", { error: err.message }));
    // nothing to play, run or correct: only the heading and the message stay
    for (const el of $("capture").children) {
      if (el.id !== "c-error" && !el.classList.contains("capture-head")) el.style.display = "none";
    }
    return;
  }
  showHeading(capture);
  metadata.show(capture);
  showReport(capture);
  hub.set("capture", capture);
  hub.set("view", [0, capture.n_frames / capture.fps]);
  fitWorkspace(); // the title and the meta line are in: the workspace starts lower
  await startViewer();
  if (capture.format === "c3d") {
    startMarkerPanel(capture).catch((err) => {
      $("marker-status").textContent = err.message;
    });
  }
  $("frame-label").textContent = t("player.loading");
  const [motion, runs] = await Promise.all([
    api.getMotion(captureId).then((m) => decodeMotion(m.buffer, m.nFrames, m.nPoints, m.fps)),
    reloadRuns(),
  ]);
  hub.set("motion", motion);
  let first = defaultRun(runs);
  if (first && !isFinished(first)) {
    $("run-status").textContent = t("runs.waiting");
    first = await api.waitForRun(first.id, (r) => {
      $("run-progress").value = r.progress || 0;
    });
    await reloadRuns();
  }
  if (first && first.status === "succeeded") await showRun(first.id);
  root.dataset.ready = "true";
}

main().catch((err) => showError(t("capture.loadError", { error: err.message })));
