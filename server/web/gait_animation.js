// The animated robot: a stick figure drawn from the result's own kinematics (GET
// /v1/jobs/{id}/poses: world positions of every body's origin, its centre of mass and the two
// feet, computed by the solver's forward kinematics), several steps in a row. Step k + 1 is
// step k with left and right swapped and shifted forward by the stride, as gaitopt-play
// streams it: a planar step's stance foot of step k is at x = k S; on a free base each step is
// also reflected about its landing point (y -> L - y, L the gait's lateral offset).
//
// Each view is an SVG whose drawn coordinates can be read back: data-scale [px/m] and
// data-origin-h, data-origin-v (the pixel of world 0 on each axis: px = h + s * x (or y),
// py = v - s * z), and on the side view data-time, data-step, data-sample, data-phase and
// data-stance (the physical stance foot of the step shown). A pose is the sample nearest the
// time shown, never an interpolation, so what is drawn is what the solver computed.

import { svg, setText } from "./dom.js";

export const STEPS = 4;
const MARGIN = 24;
// 1 SVG unit = 1 CSS pixel: the views are drawn at their size, never scaled. The side view is
// narrower when the front view stands beside it.
const SIDE = { width: 1100, height: 400 };
const SIDE_BESIDE_FRONT = { width: 860, height: 400 };
const FRONT = { width: 320, height: 400 };

function other(leg) {
  return leg === "left" ? "right" : leg === "right" ? "left" : leg;
}

function px(v) {
  return v.toFixed(2);
}

// One drawing of the robot along two world axes (h: horizontal, v: up).
class View {
  constructor(poses, axis, size, bounds, label) {
    this.axis = axis; // 0 (x) for the side view, 1 (y) for the front view
    this.poses = poses;
    const hr = Math.max(bounds.hmax - bounds.hmin, 1e-3);
    const vr = Math.max(bounds.zmax - bounds.zmin, 1e-3);
    this.scale = Math.min((size.width - 2 * MARGIN) / hr, (size.height - 2 * MARGIN - 16) / vr);
    // Centred horizontally; the ground (or the lowest point) at the bottom margin.
    this.oh = MARGIN + (size.width - 2 * MARGIN - this.scale * hr) / 2 - this.scale * bounds.hmin;
    this.ov = size.height - MARGIN + this.scale * bounds.zmin;
    this.root = svg("svg", {
      width: size.width, height: size.height, viewBox: `0 0 ${size.width} ${size.height}`,
      class: axis === 0 ? "side-view" : "front-view", role: "img", "aria-label": label,
      "data-scale": this.scale, "data-origin-h": this.oh, "data-origin-v": this.ov,
    });
    const title = svg("text", { x: MARGIN, y: 16, class: "view-label" });
    setText(title, label);
    this.root.appendChild(title);
    const groundY = px(this.ov);
    this.root.appendChild(svg("line", {
      x1: 0, x2: size.width, y1: groundY, y2: groundY, class: "ground", "data-role": "ground",
    }));
    if (axis === 0) {
      // Where each step's stance foot lands.
      for (let k = 0; k <= STEPS; ++k) {
        const x = px(this.oh + this.scale * k * poses.gait.stride);
        this.root.appendChild(svg("line", {
          x1: x, x2: x, y1: px(this.ov), y2: px(this.ov + 8), class: "footprint",
        }));
      }
    }
    const bodies = poses.bodies;
    // Lines between drawn points: ["o", b] body b's origin, ["c", b] its centre of mass,
    // ["f", side] a foot. Each body joins its parent; a foot joins its body; a body on no leg
    // (the trunk) is drawn from its origin to its centre of mass.
    this.segments = [];
    const segment = (body, from, to, leg) =>
      this.segments.push({ line: this.line(body), from, to, leg });
    bodies.forEach((body, b) => {
      if (body.parent >= 0) segment(b, ["o", body.parent], ["o", b], body.leg);
      if (body.leg === "") segment(b, ["o", b], ["c", b], "");
    });
    for (const side of ["left", "right"]) {
      const foot = poses.feet[side];
      segment(foot.body, ["o", foot.body], ["f", side], side);
    }
    this.joints = bodies.map((body, b) => {
      const c = svg("circle", { r: 3.5, class: "joint", "data-body": b });
      this.root.appendChild(c);
      return c;
    });
    this.coms = [];
    bodies.forEach((body, b) => {
      if (body.leg !== "") return;
      const c = svg("circle", { r: 5, class: "com", "data-com": b });
      this.root.appendChild(c);
      this.coms.push({ circle: c, body: b });
    });
    this.feet = {};
    for (const side of ["left", "right"]) {
      // Physical feet: the circle data-foot="left" is the robot's left foot in every step.
      const c = svg("circle", { r: 6, class: `foot leg-${side}`, "data-foot": side });
      this.root.appendChild(c);
      this.feet[side] = c;
    }
    this.parity = -1;
  }

  line(body) {
    const l = svg("line", { class: "segment", "data-body": body });
    this.root.appendChild(l);
    return l;
  }

  // The pixel position of world point p of the result's step, drawn as step k.
  project(p, k) {
    const g = this.poses.gait;
    const reflected = k % 2 === 1 && this.poses.base === "free";
    const h = this.axis === 0 ? p[0] + k * g.stride : reflected ? g.lateral_offset - p[1] : p[1];
    return [this.oh + this.scale * h, this.ov - this.scale * p[2]];
  }

  point(ref, i) {
    const [kind, which] = ref;
    if (kind === "o") return this.poses.origins[i][which];
    if (kind === "c") return this.poses.coms[i][which];
    return this.poses.feet[which].positions[i];
  }

  draw(i, k) {
    const odd = k % 2;
    if (odd !== this.parity) {
      // Left and right swap every step: the result's left leg is the robot's right in odd steps.
      this.parity = odd;
      for (const s of this.segments) {
        const leg = odd ? other(s.leg) : s.leg;
        s.line.setAttribute("class", "segment " + (leg === "" ? "trunk" : "leg-" + leg));
      }
    }
    for (const s of this.segments) {
      const a = this.project(this.point(s.from, i), k);
      const b = this.project(this.point(s.to, i), k);
      s.line.setAttribute("x1", px(a[0]));
      s.line.setAttribute("y1", px(a[1]));
      s.line.setAttribute("x2", px(b[0]));
      s.line.setAttribute("y2", px(b[1]));
    }
    this.joints.forEach((c, b) => this.place(c, this.poses.origins[i][b], k));
    for (const { circle, body } of this.coms) this.place(circle, this.poses.coms[i][body], k);
    for (const side of ["left", "right"]) {
      const resultSide = odd ? other(side) : side;
      this.place(this.feet[side], this.poses.feet[resultSide].positions[i], k);
    }
  }

  place(circle, p, k) {
    const [h, v] = this.project(p, k);
    circle.setAttribute("cx", px(h));
    circle.setAttribute("cy", px(v));
  }
}

// Bounds of every drawn point over all the steps shown, along world axis `axis` and z.
function bounds(poses, axis) {
  const g = poses.gait;
  let hmin = Infinity, hmax = -Infinity, zmin = 0, zmax = -Infinity;
  const visit = (p) => {
    for (let k = 0; k < (axis === 0 ? 1 : 2); ++k) {
      const reflected = k === 1 && poses.base === "free";
      const h = axis === 0 ? p[0] : reflected ? g.lateral_offset - p[1] : p[1];
      hmin = Math.min(hmin, h);
      hmax = Math.max(hmax, h);
    }
    zmin = Math.min(zmin, p[2]);
    zmax = Math.max(zmax, p[2]);
  };
  for (let i = 0; i < poses.t.length; ++i) {
    poses.origins[i].forEach(visit);
    poses.coms[i].forEach(visit);
    visit(poses.feet.left.positions[i]);
    visit(poses.feet.right.positions[i]);
  }
  if (axis === 0) hmax += (STEPS - 1) * g.stride;
  if (hmax - hmin < 0.2) {
    // A narrow robot seen from the front: give it some room.
    hmin -= 0.1;
    hmax += 0.1;
  }
  return { hmin, hmax, zmin, zmax };
}

export class GaitAnimation {
  // `controls`: {views, play, scrubber, clock, speed} elements of the job page.
  constructor(poses, controls) {
    this.poses = poses;
    this.c = controls;
    this.period = poses.gait.period;
    this.total = STEPS * this.period;
    this.time = 0;
    this.speed = Number(controls.speed.value) || 1;
    this.playing = true;
    this.last = null;
    this.shown = null;
    const free = poses.base === "free";
    this.side = new View(poses, 0, free ? SIDE_BESIDE_FRONT : SIDE, bounds(poses, 0),
      "side view (x-z)");
    controls.views.appendChild(this.side.root);
    this.views = [this.side];
    if (free) {
      this.front = new View(poses, 1, FRONT, bounds(poses, 1), "front view (y-z)");
      controls.views.appendChild(this.front.root);
      this.views.push(this.front);
    }
    controls.scrubber.max = String(this.total);
    this.listeners = [
      [controls.play, "click", () => this.setPlaying(!this.playing)],
      [controls.scrubber, "input", () => this.seek(Number(controls.scrubber.value))],
      [controls.speed, "change", () => {
        this.speed = Number(controls.speed.value) || 1;
      }],
    ];
    for (const [node, type, fn] of this.listeners) node.addEventListener(type, fn);
    this.setPlaying(true);
    this.draw();
    this.frame = requestAnimationFrame((now) => this.tick(now));
  }

  dispose() {
    cancelAnimationFrame(this.frame);
    for (const [node, type, fn] of this.listeners) node.removeEventListener(type, fn);
  }

  setPlaying(playing) {
    this.playing = playing;
    this.last = null;
    setText(this.c.play, playing ? "Pause" : "Play");
  }

  seek(time) {
    this.time = Math.min(Math.max(time, 0), this.total);
    this.draw();
  }

  tick(now) {
    if (this.playing) {
      if (this.last !== null) {
        this.time = (this.time + ((now - this.last) / 1000) * this.speed) % this.total;
      }
      this.last = now;
      this.draw();
    }
    this.frame = requestAnimationFrame((t) => this.tick(t));
  }

  // The sample nearest time t of a step (the take-off instant is sampled twice; either is it).
  nearest(t) {
    const ts = this.poses.t;
    let lo = 0, hi = ts.length - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) lo = mid;
      else hi = mid;
    }
    return Math.abs(t - ts[lo]) <= Math.abs(ts[hi] - t) ? lo : hi;
  }

  draw() {
    const k = Math.min(Math.floor(this.time / this.period), STEPS - 1);
    const t = this.time - k * this.period;
    const i = this.nearest(t);
    if (this.playing) this.c.scrubber.value = String(this.time);
    const d = this.side.root.dataset;
    d.time = String(this.time);
    if (this.shown && this.shown.i === i && this.shown.k === k) return;
    this.shown = { i, k };
    for (const v of this.views) v.draw(i, k);
    const phase = this.poses.phase[i];
    const stance = k % 2 ? other(this.poses.gait.stance) : this.poses.gait.stance;
    d.step = String(k);
    d.sample = String(i);
    d.phase = phase;
    d.stance = stance;
    const what = phase === "support" ? `support on the ${stance} foot` : "flight";
    setText(this.c.clock,
      `t = ${t.toFixed(3)} s of ${this.period} s, step ${k + 1} of ${STEPS}, ${what}`);
  }
}
