/**
 * Manual correction: start from the shown run's boundaries, drag/add/delete per part
 * with undo and redo, save as a manual run (POST {kind: "manual", parts}).
 *
 * Corrections are never lost: every unsaved state is kept in the browser's storage
 * (model/draft.js) and restored, with a notice, when the page is opened again; leaving
 * the page with unsaved edits asks first (beforeunload, and the page's own links); an
 * edit that would make a primitive shorter than the method's minimum is refused, with
 * the reason in the status line.
 */

import * as api from "./api.js";
import { PARTS } from "./model/boundaries.js";
import { addBoundary, deleteBoundary, editableFrom, isDirty, manualRunBody, minimumFrames, moveBoundary, shortPrimitive } from "./model/edit.js";
import { decodeDraft, draftKey, encodeDraft } from "./model/draft.js";
import { defaultRun } from "./model/runs.js";
import { UndoStack } from "./model/undo.js";
import { partName, t } from "./i18n.js";

function storage() {
  try {
    return window.localStorage;
  } catch {
    return null; // storage switched off: corrections then live only as long as the page
  }
}

export function createEditor(els, hub, actions) {
  let stack = null;
  let start = null; // the boundaries the correction started from
  let base = null; // the id of the run it started from
  let minS = 0; // the method's minimum primitive, seconds
  let leaving = false; // the user already said yes to leaving (a link)
  let restoreChecked = false;

  function n() {
    return hub.state.capture.n_frames;
  }

  function fps() {
    return hub.state.capture.fps;
  }

  function key() {
    return draftKey(hub.state.capture.id, document.body.dataset.user);
  }

  function dirty() {
    return Boolean(stack) && isDirty(start, stack.current);
  }

  function keepDraft() {
    const s = storage();
    if (!s || !hub.state.capture) return;
    try {
      if (dirty()) s.setItem(key(), encodeDraft(hub.state.capture.id, base, stack.current));
      else s.removeItem(key());
    } catch {
      // full or refused: the page still works, the correction is only not kept
    }
  }

  function dropDraft() {
    const s = storage();
    if (s && hub.state.capture) s.removeItem(key());
  }

  function publish(bounds, selected = null) {
    hub.set("edit", { boundaries: bounds, selected });
    keepDraft();
  }

  function commit(bounds, selected = null) {
    stack.push(bounds);
    publish(bounds, selected);
  }

  function button(id, text, onClick) {
    const b = document.createElement("button");
    b.type = "button";
    b.id = id;
    b.textContent = text;
    b.addEventListener("click", onClick);
    return b;
  }

  /** The notice about a kept correction: a text and, maybe, Restore and Discard. */
  function showNotice(text, { discard = false, restore = null } = {}) {
    els.draft.replaceChildren();
    if (!text) {
      els.draft.hidden = true;
      return;
    }
    const span = document.createElement("span");
    span.textContent = text;
    els.draft.appendChild(span);
    if (restore) {
      els.draft.appendChild(
        button("edit-draft-restore", t("edit.draftRestore"), () => {
          begin(restore);
          showNotice(t("edit.draftRestoredNow"), { discard: true });
        }),
      );
    }
    if (discard) {
      els.draft.appendChild(
        button("edit-draft-discard", t("edit.draftDiscard"), () => {
          dropDraft();
          if (hub.state.edit) stop();
          showNotice(t("edit.draftDiscarded"));
        }),
      );
    }
    els.draft.hidden = false;
  }

  function sync() {
    const on = Boolean(hub.state.edit);
    els.mode.checked = on;
    els.add.disabled = !on;
    els.part.disabled = !on;
    els.del.disabled = !on || !(hub.state.edit && hub.state.edit.selected);
    els.undo.disabled = !on || !stack || !stack.canUndo();
    els.redo.disabled = !on || !stack || !stack.canRedo();
    els.save.disabled = !on;
    els.help.hidden = !on;
    els.mode.closest("[role=group]").dataset.dirty = String(dirty());
    if (on && hub.state.edit.selected) {
      const sel = hub.state.edit.selected;
      els.status.textContent = t("edit.selected", { part: sel.part, time: (sel.frame / fps()).toFixed(2), frame: sel.frame });
    }
  }

  /** Start correcting the shown run; `restored` boundaries go on top (one undo away). */
  function begin(restored = null) {
    const run = hub.state.run;
    start = editableFrom(run);
    base = run.id;
    const auto = run.min_primitive_s ?? (defaultRun(hub.state.runs || []) || {}).min_primitive_s;
    minS = Number.isFinite(auto) ? auto : 0;
    stack = new UndoStack(start);
    if (restored) stack.push(restored);
    publish(stack.current);
  }

  function stop() {
    stack = null;
    start = null;
    hub.set("edit", null);
  }

  els.help.textContent = t("edit.help");
  for (const part of PARTS) els.part.appendChild(new Option(partName(part), part));
  els.part.value = "RAM";

  els.mode.addEventListener("change", () => {
    if (els.mode.checked) {
      if (!hub.state.run) {
        els.mode.checked = false;
        els.status.textContent = t("edit.nothing");
        return;
      }
      begin();
      showNotice("");
    } else {
      if (dirty() && !window.confirm(t("edit.discardConfirm"))) {
        els.mode.checked = true;
        return;
      }
      dropDraft();
      stop();
    }
  });

  /** Refuse an edit that makes a primitive shorter than the method's minimum. */
  function refused(before, after, part, edit) {
    const short = shortPrimitive(before, after, part, edit, n(), minimumFrames(minS, fps()));
    if (!short) return false;
    if (edit.kind === "move") publish(before, { part, frame: edit.from }); // a dragged tick goes back
    els.status.textContent = t("edit.tooShort", {
      part,
      start: (short.start / fps()).toFixed(2),
      end: (short.end / fps()).toFixed(2),
      duration: (short.frames / fps()).toFixed(2),
      min: minS.toFixed(2),
    });
    els.status.classList.add("error");
    return true;
  }

  function clamp(frame) {
    return Math.min(Math.max(1, Math.round(frame)), n() - 1);
  }

  const act = {
    addBoundary(part, frame) {
      const cur = hub.state.edit.boundaries;
      const next = addBoundary(cur, part, frame, n());
      els.status.classList.remove("error");
      if (refused(cur, next, part, { kind: "add", frame: clamp(frame) })) return;
      commit(next, { part, frame: clamp(frame) });
    },
    deleteBoundary(part, frame) {
      commit(deleteBoundary(hub.state.edit.boundaries, part, frame));
    },
    moveBoundary(part, from, to) {
      const cur = hub.state.edit.boundaries;
      const dest = clamp(to);
      els.status.classList.remove("error");
      if (dest === from) return;
      const next = moveBoundary(cur, part, from, to, n());
      if (refused(cur, next, part, { kind: "move", from, to: dest })) return;
      commit(next, { part, frame: dest });
    },
    selectBoundary(part, frame) {
      publish(hub.state.edit.boundaries, { part, frame });
    },
  };

  els.add.addEventListener("click", () => act.addBoundary(els.part.value, hub.state.frame));
  els.del.addEventListener("click", () => {
    const sel = hub.state.edit && hub.state.edit.selected;
    if (sel) act.deleteBoundary(sel.part, sel.frame);
  });
  els.undo.addEventListener("click", () => publish(stack.undo()));
  els.redo.addEventListener("click", () => publish(stack.redo()));
  document.addEventListener("keydown", (ev) => {
    if (!hub.state.edit || !(ev.ctrlKey || ev.metaKey)) return;
    if (ev.key === "z" && !ev.shiftKey) {
      ev.preventDefault();
      publish(stack.undo());
    } else if (ev.key === "y" || (ev.key === "z" && ev.shiftKey) || ev.key === "Z") {
      ev.preventDefault();
      publish(stack.redo());
    }
  });
  els.save.addEventListener("click", async () => {
    els.save.disabled = true;
    try {
      const run = await api.saveManualRun(hub.state.capture.id, manualRunBody(hub.state.edit.boundaries));
      els.status.textContent = t("edit.saved", { id: String(run.id).slice(0, 8) });
      els.status.classList.remove("error");
      dropDraft();
      stack = null;
      start = null;
      const scored = hub.state.run;
      hub.set("edit", null);
      showNotice("");
      await actions.reloadRuns();
      actions.scoreAgainst(run.id, scored);
    } catch (err) {
      els.status.textContent = err.message;
    } finally {
      sync();
    }
  });

  // Leaving with unsaved edits asks: the browser's own dialog when the tab is closed or
  // reloaded, a confirm for the page's links. Either way the draft stays in storage.
  window.addEventListener("beforeunload", (ev) => {
    if (!dirty() || leaving) return;
    ev.preventDefault();
    ev.returnValue = ""; // older browsers need a value to show the dialog
  });
  document.addEventListener(
    "click",
    (ev) => {
      if (!dirty() || ev.defaultPrevented || ev.button !== 0) return;
      const a = ev.target.closest ? ev.target.closest("a[href]") : null;
      if (!a || a.target === "_blank" || a.hasAttribute("download")) return;
      const url = new URL(a.href, location.href);
      if (url.origin === location.origin && url.pathname === location.pathname && url.search === location.search) return; // an anchor here
      if (window.confirm(t("edit.leave"))) {
        leaving = true;
      } else {
        ev.preventDefault();
        ev.stopImmediatePropagation();
      }
    },
    true,
  );

  function tryRestore() {
    restoreChecked = true;
    const s = storage();
    const draft = s && decodeDraft(s.getItem(key()), hub.state.capture.id, n());
    if (!draft) {
      if (s && s.getItem(key())) s.removeItem(key()); // another shape: not this capture's
      return;
    }
    begin(draft.boundaries);
    const when = (draft.savedAt || "").replace("T", " ").slice(0, 16);
    showNotice(t("edit.draftRestored", { when, run: String(draft.base || "–").slice(0, 8) }), { discard: true });
  }

  hub.on("edit", sync);
  hub.on("run", (run) => {
    if (hub.state.edit) {
      // another run is shown: an unsaved correction stays in storage, and can come back
      const kept = dirty() ? stack.current : null;
      stack = null;
      start = null;
      hub.set("edit", null);
      if (kept) showNotice(t("edit.draftKept"), { discard: true, restore: kept });
    }
    if (run && !restoreChecked && hub.state.capture) tryRestore();
  });
  sync();
  return { ...act, isDirty: dirty };
}
