import { test } from "node:test";
import assert from "node:assert/strict";

import { serverText, setMessages, t } from "../src/i18n.js";

// the shape web/messages.py embeds: messages by key, server texts as [regex, template]
const ja = {
  "role.head": "頭部",
  "role.right_foot": "右足",
  "role.left_foot": "左足",
  "word.or": "または",
  "lane.unavailable": "利用不可：{reason}",
};
const patterns = [
  ["^no joint or marker is mapped to (.+?): (.+)$", "{1}に対応づけられた関節・マーカーがありません：{2}"],
  ["^no joint or marker is mapped to (.+)$", "{1}に対応づけられた関節・マーカーがありません"],
  ["^marker map '(.+)' has no (.+) point \\(or none of its markers is in the file\\); .*$", "マーカーマップ {1} に{2}の点がありません"],
  ["^(.+): (\\d+) bytes is over the limit of (\\d+) bytes$", "{1}：{2} バイトは上限の {3} バイトを超えています"],
];

test("a core reason is translated, its role words too", () => {
  setMessages(ja, patterns);
  assert.equal(serverText("no joint or marker is mapped to head"), "頭部に対応づけられた関節・マーカーがありません");
  assert.equal(serverText("no joint or marker is mapped to right_foot or left_foot"), "右足または左足に対応づけられた関節・マーカーがありません");
  assert.equal(t("lane.unavailable", { reason: serverText("no joint or marker is mapped to head") }), "利用不可：頭部に対応づけられた関節・マーカーがありません");
});

test("a group that is a server text itself is translated in turn", () => {
  setMessages(ja, patterns);
  const text = "no joint or marker is mapped to head: marker map 'dfki' has no head point (or none of its markers is in the file); name the part's markers";
  assert.equal(serverText(text), "頭部に対応づけられた関節・マーカーがありません：マーカーマップ dfki に頭部の点がありません");
});

test("numbers and names in a message stay; an unknown text comes back as it was", () => {
  setMessages(ja, patterns);
  assert.equal(serverText("take.bvh: 20 bytes is over the limit of 10 bytes"), "take.bvh：20 バイトは上限の 10 バイトを超えています");
  assert.equal(serverText("something new from the server"), "something new from the server");
  assert.equal(serverText(""), "");
  assert.equal(serverText(null), null);
});
