import { test } from "node:test";
import assert from "node:assert/strict";
import {
  ModelError,
  NOISE,
  checkLibraryFilters,
  confirmRequest,
  draftLabel,
  draftsFromResult,
  historyMessage,
  libraryFromParams,
  libraryToParams,
  markConfirmed,
  mergeDrafts,
  moveMembers,
  primitiveQuery,
  splitDraft,
  symbolTitle,
  withoutMembers,
} from "../src/model/symbols.js";

const p = (id) => ({ id, part: "RAM", start_s: 0, end_s: 1 });
const result = {
  n_symbols: 2,
  clusters: [
    { index: 0, exemplar: p("b"), members: [p("a"), p("b"), p("c")], confirmed_symbol: null },
    { index: 1, exemplar: p("d"), members: [p("d"), p("e")], confirmed_symbol: null },
  ],
  unassigned: [p("z")],
};
const ids = (d) => d.members.map((m) => m.id);

test("drafts start as the suggested clusters plus the primitives that joined none", () => {
  const drafts = draftsFromResult(result);
  assert.deepEqual(drafts.map((d) => d.key), ["c0", "c1", NOISE]);
  assert.deepEqual(ids(drafts[0]), ["a", "b", "c"]);
  assert.equal(drafts[0].exemplar.id, "b");
  assert.deepEqual(ids(drafts[2]), ["z"]);
  assert.equal(drafts[2].noise, true);
  assert.deepEqual(draftsFromResult(null), []);
  const confirmed = draftsFromResult({ ...result, clusters: [{ ...result.clusters[0], confirmed_symbol: "S1" }] });
  assert.equal(confirmed[0].symbol, "S1");
});

test("a split keeps members on both sides, the exemplar where it was, the input unchanged", () => {
  const drafts = draftsFromResult(result);
  const out = splitDraft(drafts, "c0", ["a", "c"]);
  assert.deepEqual(out.map((d) => d.key), ["c0", "c0.1", "c1", NOISE]);
  assert.deepEqual(ids(out[0]), ["b"]);
  assert.equal(out[0].exemplar.id, "b");
  assert.deepEqual(ids(out[1]), ["a", "c"]);
  assert.equal(out[1].cluster, 0);
  assert.deepEqual(ids(drafts[0]), ["a", "b", "c"]);
  assert.deepEqual(out.slice(0, 3).map(draftLabel), ["1", "1.1", "2"]); // counted from 1
  const again = splitDraft(out, "c0.1", ["c"]);
  assert.deepEqual(again.map((d) => d.key), ["c0", "c0.1", "c0.1.1", "c1", NOISE]);
  assert.throws(() => splitDraft(drafts, "c0", []), (e) => e instanceof ModelError && e.key === "gallery.err.chooseSplit");
  assert.throws(() => splitDraft(drafts, "c0", ["a", "b", "c"]), (e) => e.key === "gallery.err.splitAll");
  assert.throws(() => splitDraft(drafts, NOISE, ["z"]), (e) => e.key === "gallery.err.noise");
  assert.throws(() => splitDraft(drafts, "c9", ["a"]), (e) => e.key === "gallery.err.noCluster");
});

test("merging two drafts joins their members into the first; moving members changes both", () => {
  const drafts = draftsFromResult(result);
  const merged = mergeDrafts(drafts, "c1", "c0");
  assert.deepEqual(merged.map((d) => d.key), ["c1", NOISE]);
  assert.deepEqual(ids(merged[0]), ["d", "e", "a", "b", "c"]);
  assert.equal(merged[0].exemplar.id, "d");
  assert.throws(() => mergeDrafts(drafts, "c0", "c0"), (e) => e.key === "gallery.err.mergeSelf");

  const moved = moveMembers(drafts, "c0", "c1", ["b"]);
  assert.deepEqual(ids(moved[0]), ["a", "c"]);
  assert.equal(moved[0].exemplar.id, "a"); // the exemplar left: the first member takes over
  assert.deepEqual(ids(moved[1]), ["d", "e", "b"]);
  const emptied = moveMembers(drafts, "c1", "c0", ["d", "e"]);
  assert.deepEqual(emptied.map((d) => d.key), ["c0", NOISE]); // an emptied cluster goes
  const fromNoise = moveMembers(drafts, NOISE, "c1", ["z"]);
  assert.deepEqual(ids(fromNoise[1]), ["d", "e", "z"]);
  assert.deepEqual(ids(fromNoise[2]), []); // the no-cluster list stays, empty
  const toNoise = moveMembers(drafts, "c0", NOISE, ["a"]);
  assert.deepEqual(ids(toNoise[2]), ["z", "a"]);
  assert.throws(() => moveMembers(drafts, "c0", "c1", []), (e) => e.key === "gallery.err.chooseMove");
  assert.throws(() => moveMembers(drafts, "c0", "c0", ["a"]), (e) => e.key === "gallery.err.moveSelf");
});

test("confirming uses the suggestion's cluster once, then a symbol by hand; a symbol is not a draft", () => {
  let drafts = splitDraft(draftsFromResult(result), "c0", ["c"]);
  const first = confirmRequest(drafts, "c0", "RAM", { titleJa: " 招き ", titleEn: "" });
  assert.deepEqual(first, { kind: "confirm", body: { cluster: 0, members: ["a", "b"], title_ja: "招き" } });
  drafts = markConfirmed(drafts, "c0", "S1");
  const second = confirmRequest(drafts, "c0.1", "RAM", { code: "X-1" });
  assert.deepEqual(second, { kind: "create", body: { part: "RAM", members: ["c"], exemplar: "c", code: "X-1" } });
  assert.throws(() => confirmRequest(drafts, "c0", "RAM"), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => splitDraft(drafts, "c0", ["a"]), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => mergeDrafts(drafts, "c1", "c0"), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => confirmRequest(drafts, NOISE, "RAM"), (e) => e.key === "gallery.err.noise");
  // members that joined a symbol elsewhere leave the drafts (not the symbol's card)
  const left = withoutMembers(drafts, ["d", "e", "a"]);
  assert.deepEqual(left.map((d) => d.key), ["c0", "c0.1", NOISE]);
  assert.equal(left[0].symbol, "S1");
});

test("the library's filters round-trip through the URL; bad ones are named", () => {
  const v = libraryFromParams("?part=RAM&genre=1.6&min_duration=0.5&q=%E6%8B%9B&page=3&junk=1&symbol=");
  assert.deepEqual(v.filters, { part: "RAM", genre: "1.6", min_duration: "0.5" });
  assert.equal(v.page, 3);
  assert.equal(v.q, "招");
  assert.equal(libraryToParams(v).toString(), "part=RAM&genre=1.6&min_duration=0.5&q=%E6%8B%9B&page=3");
  assert.equal(libraryToParams({ filters: {}, page: 1 }).toString(), "");
  assert.equal(libraryFromParams("?page=-4").page, 1);
  const q = primitiveQuery({ part: "LAM", symbol: "S1" }, 2, 20);
  assert.equal(q.toString(), "part=LAM&symbol=S1&current=true&page=2&page_size=20");
  assert.equal(checkLibraryFilters({ min_duration: "1", max_duration: "2" }), null);
  assert.deepEqual(checkLibraryFilters({ min_duration: "-1" }), { field: "min_duration", key: "lib.badDuration" });
  assert.deepEqual(checkLibraryFilters({ min_duration: "3", max_duration: "2" }), { field: "max_duration", key: "lib.minAboveMax" });
  assert.deepEqual(checkLibraryFilters({ genre: "dance" }), { field: "genre", key: "lib.badGenre" });
});

test("titles fall back to the other language, then the code; history entries have words", () => {
  const s = { code: "1.6-x", title_ja: "招き", title_en: "" };
  assert.equal(symbolTitle(s, "ja"), "招き");
  assert.equal(symbolTitle(s, "en"), "招き");
  assert.equal(symbolTitle({ ...s, title_en: "Beckon" }, "en"), "Beckon");
  assert.equal(symbolTitle({ code: "C", title_ja: " ", title_en: "" }, "en"), "C");
  const renamed = historyMessage({ kind: "renamed", actor: "kana", data: { changes: { title_ja: ["", "招き"] } } });
  assert.equal(renamed.key, "history.renamed");
  assert.equal(renamed.vars.actor, "kana");
  assert.equal(renamed.vars.changes, "title_ja: — → 招き");
  assert.equal(historyMessage({ kind: "member_added", actor: null, data: { primitives: ["a", "b"] } }).vars.n, 2);
  const split = historyMessage({ kind: "split", data: { into: "S2", into_code: "X-2", primitives: ["a"] } });
  assert.deepEqual([split.key, split.vars.other, split.vars.n], ["history.split", "X-2", 1]);
  assert.equal(historyMessage({ kind: "split", data: { source: "S1", source_code: "X-1", primitives: [] } }).key, "history.splitFrom");
  assert.equal(historyMessage({ kind: "merged", data: { other: "S3", other_code: "X-3", primitives: [] } }).key, "history.merged");
  assert.equal(historyMessage({ kind: "merged", data: { into: "S1", into_code: "X-1" } }).key, "history.mergedInto");
  assert.equal(historyMessage({ kind: "member_removed", data: { primitives: ["a"], to: "S9" } }).key, "history.movedOut");
  assert.equal(historyMessage({ kind: "weird", data: {} }).key, "history.other");
});
