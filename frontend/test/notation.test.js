import { test } from "node:test";
import assert from "node:assert/strict";
import { createHistory, freeSpan, fromDetail, move, place, remove, stretch, toPayload } from "../src/model/notation.js";

const sym = { id: "s1", code: "LG-1" };

test("placing clamps into the free span and never overlaps", () => {
  let items = place([], "LG", 10, 30, { symbol: sym });
  items = place(items, "LG", 35, 30, { symbol: sym }); // inside the first: refused
  assert.equal(items.length, 1);
  items = place(items, "LG", 0, 30, { symbol: sym }); // before it: shortened to 10
  assert.deepEqual(
    items.map((i) => [i.start, i.length]),
    [
      [10, 30],
      [0, 10],
    ],
  );
  assert.deepEqual(freeSpan(items, "LG", 45), [40, Infinity]);
  assert.equal(place(items, "RAM", 12, 30, { symbol: sym }).length, 3); // another lane is free
});

test("moving keeps an item between its neighbours; stretching stops at the next", () => {
  let items = place([], "RAM", 0, 20, { symbol: sym });
  items = place(items, "RAM", 50, 20, { symbol: sym });
  const [a, b] = items;
  assert.equal(move(items, a.key, 45).find((i) => i.key === a.key).start, 30); // up to b
  assert.equal(move(items, a.key, 100).find((i) => i.key === a.key).start, 100); // past b
  assert.equal(stretch(items, a.key, 80).find((i) => i.key === a.key).length, 50);
  assert.equal(stretch(items, b.key, 80).find((i) => i.key === b.key).length, 80);
  assert.equal(stretch(items, a.key, 0).find((i) => i.key === a.key).length, 1);
  assert.equal(remove(items, b.key).length, 1);
});

test("undo and redo walk the edits back and forth", () => {
  const h = createHistory([]);
  h.push(place(h.present, "LG", 0, 30, { symbol: sym }));
  const key = h.present[0].key;
  h.push(stretch(h.present, key, 60));
  assert.equal(h.present[0].length, 60);
  assert.equal(h.undo()[0].length, 30);
  assert.equal(h.undo().length, 0);
  assert.equal(h.canUndo, false);
  assert.equal(h.redo().length, 1);
  assert.equal(h.redo()[0].length, 60);
  assert.equal(h.canRedo, false);
  assert.equal(h.push(h.present), false); // an edit that changed nothing is no step
});

test("the payload is what the API stores", () => {
  const items = fromDetail({
    items: [
      { id: "i1", part: "LG", start: 0, length: 9, symbol: sym, primitive: "p1", unknown: false, distance: null },
      { id: "i2", part: "LG", start: 9, length: 5, symbol: null, primitive: "p2", unknown: true, distance: 0.4 },
    ],
  });
  assert.deepEqual(toPayload(items), [
    { part: "LG", start: 0, length: 9, symbol: "s1", primitive: "p1" },
    { part: "LG", start: 9, length: 5, primitive: "p2", unknown: true, distance: 0.4 },
  ]);
});

test("a drop near the previous item's end snaps to it (a join)", () => {
  let items = place([], "LG", 0, 30, { symbol: sym });
  items = place(items, "LG", 32, 30, { symbol: sym }, 3);
  assert.equal(items[1].start, 30);
  items = place(items, "LG", 70, 30, { symbol: sym }, 3);
  assert.equal(items[2].start, 70);
});
