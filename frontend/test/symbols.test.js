import { test } from "node:test";
import assert from "node:assert/strict";
import {
  ModelError,
  NOISE,
  checkLibraryFilters,
  confirmRequest,
  draftLabel,
  draftsFromResult,
  draftsFromWorking,
  draftsOf,
  historyMessage,
  shownHistory,
  libraryFromParams,
  libraryToParams,
  markConfirmed,
  mergeDrafts,
  moveMembers,
  nameDraft,
  primitiveQuery,
  splitDraft,
  symbolTitle,
  withoutMembers,
  workingFromDrafts,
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

test("a draft is confirmed by its key at the working copy's revision; a symbol is not a draft", () => {
  let drafts = splitDraft(draftsFromResult(result), "c0", ["c"]);
  const first = confirmRequest(drafts, "c0", 3, { titleJa: " 招き ", titleEn: "" });
  assert.deepEqual(first, { draft: "c0", revision: 3, title_ja: "招き" });
  drafts = markConfirmed(drafts, "c0", "S1");
  assert.deepEqual(confirmRequest(drafts, "c0.1", 4, { code: "X-1" }), { draft: "c0.1", revision: 4, code: "X-1" });
  assert.throws(() => confirmRequest(drafts, "c0", 4), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => splitDraft(drafts, "c0", ["a"]), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => mergeDrafts(drafts, "c1", "c0"), (e) => e.key === "gallery.err.confirmed");
  assert.throws(() => confirmRequest(drafts, NOISE, 4), (e) => e.key === "gallery.err.noise");
  assert.throws(() => nameDraft(drafts, "c0", { title_en: "x" }), (e) => e.key === "gallery.err.confirmed");
  // members that joined a symbol elsewhere leave the drafts (not the symbol's card)
  const left = withoutMembers(drafts, ["d", "e", "a"]);
  assert.deepEqual(left.map((d) => d.key), ["c0", "c0.1", NOISE]);
  assert.equal(left[0].symbol, "S1");
});

test("the drafts go to the server as ids and come back as they were", () => {
  let drafts = splitDraft(draftsFromResult(result), "c0", ["c"]);
  drafts = moveMembers(drafts, NOISE, "c1", ["z"]);
  drafts = nameDraft(drafts, "c0.1", { title_ja: " 招き ", code: "" });
  drafts = markConfirmed(drafts, "c0", "S1");
  const working = workingFromDrafts(drafts);
  assert.deepEqual(working, {
    clusters: [
      { key: "c0", cluster: 0, members: [], exemplar: null, symbol: "S1", code: "", title_ja: "", title_en: "" },
      { key: "c0.1", cluster: 0, members: ["c"], exemplar: "c", symbol: null, code: "", title_ja: "招き", title_en: "" },
      { key: "c1", cluster: 1, members: ["d", "e", "z"], exemplar: "d", symbol: null, code: "", title_ja: "", title_en: "" },
    ],
    unassigned: [],
  });
  // as the server answers it: the ids resolved to primitives
  const byId = Object.fromEntries(["a", "b", "c", "d", "e", "z"].map((x) => [x, p(x)]));
  const read = {
    clusters: working.clusters.map((c) => ({ ...c, members: c.members.map((x) => byId[x]), exemplar: c.exemplar ? byId[c.exemplar] : null })),
    unassigned: [],
  };
  const back = draftsFromWorking(read);
  assert.deepEqual(workingFromDrafts(back), working);
  assert.deepEqual(back.map((d) => d.key), ["c0", "c0.1", "c1", NOISE]);
  assert.equal(back[1].title_ja, "招き");
  assert.deepEqual(draftsOf({ result, working: read }), back);
  assert.deepEqual(draftsOf({ result, working: null }), draftsFromResult(result));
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
  const words = historyMessage({ kind: "renamed", data: { changes: { title_ja: ["", "招き"], code: ["a", "b"] } } }, (k) => ({ title_ja: "Title (Japanese)", code: "Code" })[k]);
  assert.equal(words.vars.changes, "Title (Japanese): — → 招き; Code: a → b");
  assert.equal(historyMessage({ kind: "member_added", actor: null, data: { primitives: ["a", "b"] } }).vars.n, 2);
  const split = historyMessage({ kind: "split", data: { into: "S2", into_code: "X-2", primitives: ["a"] } });
  assert.deepEqual([split.key, split.vars.other, split.vars.n], ["history.split", "X-2", 1]);
  assert.equal(historyMessage({ kind: "split", data: { source: "S1", source_code: "X-1", primitives: [] } }).key, "history.splitFrom");
  assert.equal(historyMessage({ kind: "merged", data: { other: "S3", other_code: "X-3", primitives: [] } }).key, "history.merged");
  assert.equal(historyMessage({ kind: "merged", data: { into: "S1", into_code: "X-1" } }).key, "history.mergedInto");
  assert.equal(historyMessage({ kind: "member_removed", data: { primitives: ["a"], to: "S9" } }).key, "history.movedOut");
  assert.equal(historyMessage({ kind: "weird", data: {} }).key, "history.other");
});

test("a member_added that repeats what a creation named is not shown twice", () => {
  const made = { kind: "confirmed", data: { members: ["a", "b"] } };
  const same = { kind: "member_added", data: { primitives: ["b", "a"], moved_from: {} } };
  const moved = { kind: "member_added", data: { primitives: ["a", "b"], moved_from: { S2: ["b"] } } };
  const later = { kind: "member_added", data: { primitives: ["c"] } };
  assert.deepEqual(shownHistory([made, same, later]), [made, later]);
  assert.deepEqual(shownHistory([made, moved]), [made, moved]);
  assert.deepEqual(shownHistory([later, same]), [later, same]);
});

