import { test } from "node:test";
import assert from "node:assert/strict";
import { createHub } from "../src/hub.js";
import { csrfToken, errorMessage } from "../src/api.js";
import { filtersToParams, formatDuration, pageCount, paramsToFilters } from "../src/model/query.js";
import { defaultRun, primitiveCount, runRequest } from "../src/model/runs.js";
import { setMessages, t } from "../src/i18n.js";

test("the hub dispatches named signals and refuses unknown names", () => {
  const hub = createHub();
  const seen = [];
  const off = hub.on("frame", (f) => seen.push(f));
  hub.set("frame", 5);
  hub.set("frame", 5);
  off();
  hub.set("frame", 6);
  assert.deepEqual(seen, [5]);
  assert.equal(hub.state.frame, 6);
  assert.throws(() => hub.set("nope", 1), /no signal named nope/);
});

test("the csrf token comes from the csrftoken cookie", () => {
  assert.equal(csrfToken("a=1; csrftoken=abc%3D; b=2"), "abc=");
  assert.equal(csrfToken("a=1"), "");
});

test("errors show the server's message text", () => {
  assert.equal(errorMessage({ detail: "x.bvh: line 3: expected ROOT" }, 400), "x.bvh: line 3: expected ROOT");
  assert.equal(errorMessage({ genre: ["bad code"] }, 400), "genre: bad code");
  assert.equal(errorMessage(null, 502), "HTTP 502");
});

test("filters round-trip through query parameters", () => {
  const p = filtersToParams({ search: " kabuki ", genre: "1.6", tag: "" }, 3);
  assert.equal(p.toString(), "search=kabuki&genre=1.6&page=3");
  const back = paramsToFilters("?" + p.toString());
  assert.equal(back.page, 3);
  assert.equal(back.filters.search, "kabuki");
  assert.equal(back.filters.tag, "");
  assert.equal(pageCount(41, 20), 3);
  assert.equal(pageCount(0, 20), 1);
  assert.equal(formatDuration(75.25), "1:15.3");
  assert.equal(formatDuration(20), "20.0 s");
});

test("the run form's times are entered and sent in seconds", () => {
  assert.deepEqual(runRequest("yukawa2004", { thr_d_s: "0.5", thr_v: "0.02", thr_r: "" }), {
    method: "yukawa2004",
    params: { thr_d_s: 0.5, thr_v: 0.02 },
  });
  assert.deepEqual(runRequest("yukawa2004", { thr_d_s: "0.333", localise: "printed" }).params, {
    thr_d_s: 0.333,
    localise: "printed",
  });
  assert.deepEqual(runRequest("yukawa2004", { localise: "anywhere" }).params, {});
  assert.deepEqual(runRequest("speedvalley2026", { move_prom: "0.2" }).params, { move_prom: 0.2 });
  assert.throws(() => runRequest("magic", {}), /unknown method/);
});

test("the first run shown is the newest succeeded automatic one", () => {
  const runs = [
    { id: "m", kind: "manual", status: "succeeded" },
    { id: "q", kind: "auto", status: "queued" },
    { id: "a", kind: "auto", status: "succeeded", result: { parts: { RAM: { available: true, primitives: [[0, 1], [1, 2]] } } } },
  ];
  assert.equal(defaultRun(runs).id, "a");
  assert.equal(primitiveCount(runs[2], "RAM"), 2);
  assert.equal(primitiveCount(runs[2], "LAM"), 0);
});

test("messages fill their placeholders", () => {
  setMessages({ "x.y": "frame {frame} / {last}" });
  assert.equal(t("x.y", { frame: 3, last: 9 }), "frame 3 / 9");
  assert.equal(t("missing.key"), "missing.key");
});
