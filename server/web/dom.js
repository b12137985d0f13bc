// DOM helpers. Every string from the server (a job, a result, a model) reaches the page through
// these as a text node or an attribute value, never as HTML: a robot named <script> shows its
// name.

export const SVG_NS = "http://www.w3.org/2000/svg";

// An element with attributes, class, dataset and children (strings become text nodes).
export function el(tag, props = {}, ...children) {
  const node = document.createElement(tag);
  setProps(node, props);
  for (const child of children) append(node, child);
  return node;
}

export function svg(tag, attrs = {}) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  return node;
}

function setProps(node, props) {
  for (const [k, v] of Object.entries(props)) {
    if (v === undefined || v === null) continue;
    if (k === "class") node.className = v;
    else if (k === "text") node.textContent = String(v);
    else if (k === "dataset") Object.assign(node.dataset, v);
    else if (k === "on") {
      for (const [type, fn] of Object.entries(v)) node.addEventListener(type, fn);
    }
    else node.setAttribute(k, String(v));
  }
}

function append(node, child) {
  if (child === null || child === undefined || child === false) return;
  node.appendChild(child instanceof Node ? child : document.createTextNode(String(child)));
}

export function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
}

export function setText(node, value) {
  node.textContent = value === null || value === undefined ? "" : String(value);
}

// A number with `digits` decimals; a dash when there is none.
export function fixed(value, digits) {
  return typeof value === "number" && Number.isFinite(value) ? value.toFixed(digits) : "\u2014";
}

// A small or large number in exponent form, others with `digits` significant digits.
export function sci(value, digits = 3) {
  if (typeof value !== "number" || !Number.isFinite(value)) return "\u2014";
  const a = Math.abs(value);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return value.toExponential(digits - 1);
  return value.toPrecision(digits);
}

// An RFC 3339 timestamp in the browser's time zone.
export function localTime(iso) {
  if (!iso) return "\u2014";
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? String(iso) : d.toLocaleString();
}

export function duration(seconds) {
  if (typeof seconds !== "number" || !Number.isFinite(seconds) || seconds < 0) return "\u2014";
  if (seconds < 60) return seconds.toFixed(1) + " s";
  const m = Math.floor(seconds / 60);
  return `${m} min ${Math.round(seconds - 60 * m)} s`;
}

export function statusBadge(node, status) {
  node.className = "status status-" + status;
  node.textContent = status;
}
