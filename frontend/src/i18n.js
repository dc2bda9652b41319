/** The scripts' message catalogue: embedded by Django in the active language. */

let messages = null;

function load() {
  if (messages) return messages;
  const el = typeof document !== "undefined" ? document.getElementById("buyofu-messages") : null;
  messages = el ? JSON.parse(el.textContent) : {};
  return messages;
}

/** Use an explicit catalogue (tests). */
export function setMessages(dict) {
  messages = dict;
}

/** The message `key` with `{name}` placeholders filled from `vars`; the key when missing. */
export function t(key, vars = {}) {
  const text = load()[key] ?? key;
  return text.replace(/\{(\w+)\}/g, (m, name) => (name in vars ? String(vars[name]) : m));
}

export function partName(part) {
  return `${part} ${t(`part.${part}`)}`;
}
