// The result's SVG figures (GET /v1/jobs/{id}/plots/{name}.svg) put into the page. They are
// fetched with the bearer header (an <img> cannot send it) and rebuilt element by element from
// a list of drawing elements and attributes: text stays text, and no script, event handler,
// style or link of a figure can reach the page. Ids are prefixed per figure, so that the clip
// paths of several figures on one page do not collide.

import { SVG_NS } from "./dom.js";

const ELEMENTS = new Set([
  "svg", "g", "path", "line", "polyline", "polygon", "rect", "circle", "ellipse", "text",
  "tspan", "title", "desc", "defs", "clipPath",
]);

const ATTRIBUTES = new Set([
  "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "rx", "ry", "width", "height", "d",
  "points", "transform", "viewBox", "preserveAspectRatio", "fill", "fill-opacity", "stroke",
  "stroke-width", "stroke-dasharray", "stroke-linecap", "stroke-linejoin", "stroke-opacity",
  "opacity", "font-family", "font-size", "font-weight", "font-style", "text-anchor",
  "dominant-baseline", "clip-path", "id", "class",
]);

let figureCount = 0;

function copy(node, prefix) {
  if (node.nodeType === Node.TEXT_NODE) return document.createTextNode(node.data);
  if (node.nodeType !== Node.ELEMENT_NODE || node.namespaceURI !== SVG_NS) return null;
  if (!ELEMENTS.has(node.localName)) return null;
  const out = document.createElementNS(SVG_NS, node.localName);
  for (const attr of node.attributes) {
    if (!ATTRIBUTES.has(attr.name)) continue;
    let value = attr.value;
    if (attr.name === "id") value = prefix + value;
    if (value.includes("url(")) {
      // Only references to this figure's own elements.
      const local = /^url\(#([A-Za-z0-9_-]+)\)$/.exec(value.trim());
      if (!local) continue;
      value = `url(#${prefix}${local[1]})`;
    }
    out.setAttribute(attr.name, value);
  }
  for (const child of node.childNodes) {
    const c = copy(child, prefix);
    if (c) out.appendChild(c);
  }
  return out;
}

// An <svg> element of the page made from the SVG text; throws when it is not SVG.
export function importSvg(text) {
  const doc = new DOMParser().parseFromString(text, "image/svg+xml");
  const root = doc.documentElement;
  if (doc.getElementsByTagName("parsererror").length > 0 || root.localName !== "svg") {
    throw new Error("not an SVG document");
  }
  figureCount += 1;
  return copy(root, `fig${figureCount}-`);
}
