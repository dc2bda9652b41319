/** The scripts' message catalogue: embedded by Django in the active language. */

let messages = null;
let serverPatterns = null;

function embedded(id) {
  const el = typeof document !== "undefined" ? document.getElementById(id) : null;
  return el ? JSON.parse(el.textContent) : null;
}

function load() {
  if (messages) return messages;
  messages = embedded("buyofu-messages") || {};
  return messages;
}

/** Use an explicit catalogue (tests); `patterns`: the server texts' [regex, template] pairs. */
export function setMessages(dict, patterns = []) {
  messages = dict;
  serverPatterns = patterns.map(([re, template]) => [new RegExp(re), template]);
}

/** The message `key` with `{name}` placeholders filled from `vars`; the key when missing. */
export function t(key, vars = {}) {
  const text = load()[key] ?? key;
  return text.replace(/\{(\w+)\}/g, (m, name) => (name in vars ? String(vars[name]) : m));
}

export function partName(part) {
  return `${part} ${t(`part.${part}`)}`;
}

function patterns() {
  if (!serverPatterns) {
    serverPatterns = (embedded("buyofu-server-texts") || []).map(([re, template]) => [new RegExp(re), template]);
  }
  return serverPatterns;
}

/** A role name ("right_hand") or a list of them ("right_foot or left_foot") in the active language. */
function roleWords(text) {
  const words = text.split(" or ");
  if (!words.every((w) => `role.${w}` in load())) return null;
  return words.map((w) => t(`role.${w}`)).join(t("word.or"));
}

/**
 * A text the server sent in English (a reason from the core, an API error) in the active
 * language, where web/messages.py SERVER_TEXTS knows it; otherwise the text as it came.
 * Groups that name body roles, or are server texts themselves, are translated in turn.
 */
export function serverText(text) {
  if (typeof text !== "string" || !text) return text;
  for (const [re, template] of patterns()) {
    const m = re.exec(text);
    if (!m) continue;
    return template.replace(/\{(\d)\}/g, (_, n) => {
      const g = m[Number(n)] ?? "";
      return roleWords(g) ?? serverText(g);
    });
  }
  return text;
}
