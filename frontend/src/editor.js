/**
 * Manual correction: start from the shown run's boundaries, drag/add/delete per part
 * with undo and redo, save as a manual run (POST {kind: "manual", parts}).
 */

import * as api from "./api.js";
import { PARTS } from "./model/boundaries.js";
import { addBoundary, deleteBoundary, editableFrom, manualRunBody, moveBoundary } from "./model/edit.js";
import { UndoStack } from "./model/undo.js";
import { partName, t } from "./i18n.js";

export function createEditor(els, hub, actions) {
  let stack = null;

  function n() {
    return hub.state.capture.n_frames;
  }

  function publish(bounds, selected = null) {
    hub.set("edit", { boundaries: bounds, selected });
  }

  function commit(bounds, selected = null) {
    stack.push(bounds);
    publish(bounds, selected);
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
    if (on && hub.state.edit.selected) {
      els.status.textContent = t("edit.selected", hub.state.edit.selected);
    }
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
      const start = editableFrom(hub.state.run);
      stack = new UndoStack(start);
      publish(start);
    } else {
      stack = null;
      hub.set("edit", null);
    }
  });

  const act = {
    addBoundary(part, frame) {
      const cur = hub.state.edit.boundaries;
      commit(addBoundary(cur, part, frame, n()), { part, frame: Math.min(Math.max(1, frame), n() - 1) });
    },
    deleteBoundary(part, frame) {
      commit(deleteBoundary(hub.state.edit.boundaries, part, frame));
    },
    moveBoundary(part, from, to) {
      const dest = Math.min(Math.max(1, to), n() - 1);
      commit(moveBoundary(hub.state.edit.boundaries, part, from, to, n()), { part, frame: dest });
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
      stack = null;
      const scored = hub.state.run;
      hub.set("edit", null);
      await actions.reloadRuns();
      actions.scoreAgainst(run.id, scored);
    } catch (err) {
      els.status.textContent = err.message;
    } finally {
      sync();
    }
  });

  hub.on("edit", sync);
  hub.on("run", () => {
    if (hub.state.edit) {
      stack = null;
      hub.set("edit", null);
    }
  });
  sync();
  return act;
}
