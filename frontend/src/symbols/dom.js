/** Small DOM helpers shared by the symbol pages (gallery, symbol page, library). */

import { t } from "../i18n.js";

/** An element with a class and text. */
export function el(tag, cls = "", text = undefined) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

/** A button with its text and a click handler. */
export function button(text, onClick, cls = "") {
  const b = el("button", cls, text);
  b.type = "button";
  b.addEventListener("click", onClick);
  return b;
}

/** A labelled input: [label, input]. */
export function field(id, labelText, attrs = {}) {
  const label = el("label", "", labelText);
  label.htmlFor = id;
  const input = el(attrs.tag || "input");
  input.id = id;
  for (const [k, v] of Object.entries(attrs)) if (k !== "tag") input.setAttribute(k, v);
  return [label, input];
}

/** The message of an error: a model refusal (a catalogue key) or the server's own text. */
export function errorText(err) {
  if (err && err.key) return t(err.key, err.vars || {});
  return err && err.message ? err.message : String(err);
}

/** A date-time in the page's language. */
export function when(iso) {
  if (!iso) return "";
  const lang = document.documentElement.lang || "en";
  return new Date(iso).toLocaleString(lang, { dateStyle: "medium", timeStyle: "short" });
}
