import { test } from "node:test";
import assert from "node:assert/strict";
import { decodeDraft, draftKey, encodeDraft } from "../src/model/draft.js";

test("a kept correction comes back only for its own capture and when it fits the take", () => {
  const text = encodeDraft("cap-1", "run-9", { RAM: [10, 40], HD: [] }, new Date("2026-12-15T07:00:00Z"));
  assert.equal(draftKey("cap-1", "curator"), "buyofu.draft.curator.cap-1");
  assert.equal(draftKey("cap-1"), "buyofu.draft.-.cap-1");
  assert.deepEqual(decodeDraft(text, "cap-1", 100), { base: "run-9", savedAt: "2026-12-15T07:00:00.000Z", boundaries: { RAM: [10, 40], HD: [] } });
  assert.equal(decodeDraft(text, "cap-2", 100), null);
  assert.equal(decodeDraft(text, "cap-1", 40), null); // 40 is past the last boundary frame 39
  assert.equal(decodeDraft("{not json", "cap-1", 100), null);
  assert.equal(decodeDraft(null, "cap-1", 100), null);
  assert.equal(decodeDraft(encodeDraft("cap-1", "r", { RAM: [40, 10] }), "cap-1", 100), null);
  assert.equal(decodeDraft(encodeDraft("cap-1", "r", { RAM: [1.5] }), "cap-1", 100), null);
  assert.equal(decodeDraft(JSON.stringify({ version: 99, capture: "cap-1", boundaries: {} }), "cap-1", 100), null);
});
