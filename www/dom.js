// Small DOM helpers every controller uses (no state).

export const $ = (id) => document.getElementById(id);

/**
 * Writes that happen only when they change something: the cards are brought in line with
 * the store on every frame the page draws (a frame a pointer move while painting), and
 * even a write of the same text or attribute marks the element for style, layout and
 * paint again, which on a big page costs tens of milliseconds a frame.
 */
export function setText(el, text) {
  if (el.textContent === text) return;
  // A lone text node takes the new words in place (no node removed and added: the line is
  // laid out again, not the element's box rebuilt).
  const t = el.firstChild;
  if (t && t === el.lastChild && t.nodeType === Node.TEXT_NODE && text) t.data = text; else el.textContent = text;
}
/** Sets the property `name` of `el` (hidden, disabled, title, value, …) to `value` if it differs. */
export function setProp(el, name, value) { if (el[name] !== value) el[name] = value; }

/** Saves `href` as the file `name`. */
export function download(name, href) {
  const a = document.createElement('a');
  a.href = href;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
}

/** Saves `text` as the file `name` of MIME type `type`. */
export function downloadText(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  download(name, url);
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** Text for HTML (the few places that build markup from data). */
export const esc = (t) => String(t).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
