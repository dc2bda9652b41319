/**
 * File inputs in the page's language. The browser's own control says "Choose Files" and
 * "No file chosen" in the browser's language whatever the page's; the templates lay a
 * transparent input over our words (`.file-pick`: the input, a label drawn as the
 * button, and a `.file-name` span), and this names the chosen files in the span.
 */

/** Show the names of `input`'s chosen files (or the span's first words: none chosen). */
export function showPicked(input) {
  const span = document.querySelector(`.file-name[data-for="${input.id}"]`);
  if (!span) return;
  const names = [...(input.files || [])].map((f) => f.name);
  span.textContent = names.length ? names.join(", ") : span.dataset.none;
}

/** Wire every `.file-input` of the page (after a form reset, call `showPicked` again). */
export function initFilePicks(root = document) {
  for (const input of root.querySelectorAll(".file-input")) {
    const span = document.querySelector(`.file-name[data-for="${input.id}"]`);
    if (span && span.dataset.none === undefined) span.dataset.none = span.textContent;
    input.addEventListener("change", () => showPicked(input));
  }
}
