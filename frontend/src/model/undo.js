/** An undo stack of immutable snapshots: push after each edit; undo/redo move a pointer. */

export class UndoStack {
  constructor(initial, limit = 200) {
    this.items = [initial];
    this.index = 0;
    this.limit = limit;
  }

  get current() {
    return this.items[this.index];
  }

  push(snapshot) {
    this.items = this.items.slice(0, this.index + 1);
    this.items.push(snapshot);
    if (this.items.length > this.limit) this.items.shift();
    this.index = this.items.length - 1;
    return snapshot;
  }

  canUndo() {
    return this.index > 0;
  }

  canRedo() {
    return this.index < this.items.length - 1;
  }

  undo() {
    if (this.canUndo()) this.index -= 1;
    return this.current;
  }

  redo() {
    if (this.canRedo()) this.index += 1;
    return this.current;
  }
}
