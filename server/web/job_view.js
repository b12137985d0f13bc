// A job's page (#/jobs/ID): live progress while it runs (polling GET /v1/jobs/{id}), and once
// it has a result: the animated robot, the actuator tables (the result's metrics), the
// validity report, the convergence summary, the SVG figures and the downloads.

import * as api from "./api.js";
import { clear, duration, el, fixed, sci, setText, statusBadge } from "./dom.js";
import { GaitAnimation } from "./gait_animation.js";
import { importSvg } from "./svg_figure.js";

const POLL_MS = 500;

// Decimals shown per metric; the test compares the page with the result to these digits.
const JOINT_COLUMNS = [
  ["peak_velocity", 2],
  ["peak_torque", 1],
  ["peak_power_positive", 1],
  ["peak_power_negative", 1],
  ["mean_power", 1],
];
const TOTALS = [
  ["energy_J", "energy E [J]", 3],
  ["mean_power_W", "mean power E/T [W]", 2],
  ["cost_of_transport", "cost of transport E/(m g S)", 4],
  ["impact_loss_J", "impact loss [J]", 3],
  ["abs_work_J", "absolute work [J]", 2],
];

export function modelLabel(summary) {
  return summary && summary.model !== null && summary.model !== undefined
    ? String(summary.model) : "inline URDF";
}

export function showJob(root, id, page) {
  const view = document.getElementById("job-template").content.cloneNode(true);
  const q = (sel) => view.querySelector(sel);
  const bind = (name) => view.querySelector(`[data-bind="${name}"]`);
  const parts = {
    id: bind("id"), status: bind("status"), summary: bind("summary"), error: bind("error"),
    progress: q("#progress"), cancel: q("#cancel-job"),
    animationPanel: q("#animation-panel"), resultPanels: q("#result-panels"),
    figuresPanel: q("#figures-panel"), figures: q("#figures"),
    controls: {
      views: q("#views"), play: q("#play"), scrubber: q("#scrubber"), clock: q("#clock"),
      speed: q("#speed"),
    },
    totals: q("#totals tbody"), actuators: q("#actuators tbody"),
    actuatorsMean: q("#actuators-mean tbody"), validity: q("#validity tbody"),
    validityStatus: q("#validity-status"), convergence: q("#convergence"),
    downloads: q("#downloads"),
  };
  clear(root);
  root.appendChild(view);
  setText(parts.id, id);

  let timer = null;
  let animation = null;
  let disposed = false;
  let resultShown = false;
  let robotName = null; // the URDF's robot name, once the result is loaded
  let lastJob = null;
  const path = "/v1/jobs/" + encodeURIComponent(id);

  parts.cancel.addEventListener("click", async () => {
    parts.cancel.disabled = true;
    try {
      await api.cancelJob(id);
    } catch (e) {
      page.error(e);
    }
    poll();
  });

  async function poll() {
    clearTimeout(timer);
    if (disposed) return;
    let job;
    try {
      job = await api.getJson(path);
    } catch (e) {
      page.error(e);
      if (e.status !== 401 && e.status !== 404) timer = setTimeout(poll, 4 * POLL_MS);
      return;
    }
    if (disposed) return;
    page.clearError();
    renderHead(job);
    if (job.status === "queued" || job.status === "running") {
      timer = setTimeout(poll, POLL_MS);
    } else if (job.links.result && !resultShown) {
      resultShown = true;
      showResult(job).catch((e) => page.error(e));
    }
  }

  function renderHead(job) {
    lastJob = job;
    statusBadge(parts.status, job.status);
    const s = job.summary || {};
    const name = robotName === null ? modelLabel(s) : robotName;
    const held = s.support_ratio !== null && s.support_ratio !== undefined;
    setText(parts.summary, `${name}, S = ${s.stride} m, T = ${s.period} s, stance ${s.stance}, ` +
      `cost ${s.cost}, support ratio ${held ? "held at " + s.support_ratio : "optimised"}`);
    parts.error.hidden = !job.error;
    if (job.error) setText(parts.error, `${job.error.code}: ${job.error.message}`);
    const active = job.status === "queued" || job.status === "running";
    parts.progress.hidden = !active;
    parts.cancel.disabled = !active || job.cancel_requested;
    const p = job.progress;
    const field = (name) => parts.progress.querySelector(`[data-progress="${name}"]`);
    if (job.status === "queued") {
      setText(field("iteration"), "queued");
      for (const n of ["energy", "residual", "elapsed"]) setText(field(n), "\u2014");
    } else if (p) {
      setText(field("iteration"), p.iteration === null ? "restoring the guess" : p.iteration);
      setText(field("energy"), fixed(p.energy_J, 3));
      setText(field("residual"), sci(p.continuity_residual, 2));
      setText(field("elapsed"), fixed(p.elapsed_seconds, 1));
    }
  }

  async function showResult(job) {
    const [result, poses] = await Promise.all([
      api.getJson(path + "/result"), api.getJson(path + "/poses"),
    ]);
    if (disposed) return;
    // The robot's own name, from the URDF the result was solved with.
    robotName = String(result.model.name);
    renderHead(lastJob);
    parts.animationPanel.hidden = false;
    animation = new GaitAnimation(poses, parts.controls);
    parts.resultPanels.hidden = false;
    renderMetrics(result.metrics);
    renderValidity(result.validity);
    renderConvergence(result.convergence);
    renderDownloads();
    await renderFigures(job.links.plots || []);
  }

  function renderMetrics(m) {
    clear(parts.totals);
    for (const [key, label, digits] of TOTALS) {
      parts.totals.appendChild(el("tr", {},
        el("th", { text: label }), el("td", { text: fixed(m[key], digits), "data-key": key })));
    }
    const rows = (tbody, joints) => {
      clear(tbody);
      joints.forEach((j, r) => {
        const tr = el("tr", { "data-row": r }, el("td", { text: j.joint, "data-key": "joint" }));
        for (const [key, digits] of JOINT_COLUMNS) {
          tr.appendChild(el("td", { text: fixed(j[key], digits), "data-key": key }));
        }
        tbody.appendChild(tr);
      });
    };
    rows(parts.actuators, m.joints || []);
    rows(parts.actuatorsMean, m.left_right_mean || []);
  }

  function renderValidity(v) {
    clear(parts.validity);
    const checks = v.checks || [];
    const failing = checks.filter((c) => !c.ok).length;
    parts.validityStatus.className = "status " + (failing ? "status-failing" : "status-ok");
    setText(parts.validityStatus, failing ? `${failing} failing` : "all checks hold");
    for (const c of checks) {
      parts.validity.appendChild(el("tr", { class: c.ok ? "" : "failing", "data-ok": String(c.ok) },
        el("td", { text: c.name }), el("td", { text: sci(c.worst, 4) }),
        el("td", { text: sci(c.limit, 4) }), el("td", { text: fixed(c.t, 3) }),
        el("td", { class: "text", text: c.detail }),
        el("td", { class: "mark", text: c.ok ? "\u2713 ok" : "\u2717 fails" })));
    }
  }

  function renderConvergence(c) {
    clear(parts.convergence);
    const ev = c.evaluations || {};
    const facts = [
      ["termination", c.termination],
      ["converged", c.converged ? "yes" : "no"],
      ["message", c.message],
      ["minimiser", `${c.minimizer}, ${c.nodes} nodes per phase`],
      ["iterations", `${c.iterations} (restoration ${c.restoration_iterations})`],
      ["energy E [J]", fixed(c.energy_J, 4)],
      ["objective", sci(c.objective, 6)],
      ["|c| take-off residual", `${sci(c.initial_residual, 2)} \u2192 ${sci(c.residual, 2)}`],
      ["gradient norm", `${sci(c.initial_gradient_norm, 2)} \u2192 ${sci(c.gradient_norm, 2)}`],
      ["support ratio", fixed(c.support_ratio, 4)],
      ["evaluations", `${ev.function} f, ${ev.gradient} gradients, ${ev.residual} residuals, ` +
        `${ev.jacobian} Jacobians`],
      ["solve time", duration(c.times ? c.times.total_seconds : null)],
    ];
    for (const [k, v] of facts) {
      parts.convergence.appendChild(el("dt", { text: k }));
      parts.convergence.appendChild(el("dd", { text: v }));
    }
  }

  function renderDownloads() {
    clear(parts.downloads);
    const links = [
      ["result JSON", path + "/result", `${id}.json`],
      ["trajectory CSV", path + "/result?format=csv", `${id}.csv`],
      ["poses JSON", path + "/poses", `${id}_poses.json`],
    ];
    for (const [label, href, name] of links) {
      const a = el("a", { href, download: name, text: label });
      a.addEventListener("click", (event) => {
        if (!api.token()) return; // a plain link works without a token
        event.preventDefault();
        api.download(href, name).catch((e) => page.error(e));
      });
      parts.downloads.appendChild(a);
    }
  }

  async function renderFigures(plots) {
    clear(parts.figures);
    parts.figuresPanel.hidden = plots.length === 0;
    const texts = await Promise.all(plots.map((p) => api.getText(p).catch((e) => e)));
    if (disposed) return;
    plots.forEach((p, n) => {
      const name = p.replace(/^.*\//, "").replace(/\.svg$/, "");
      const figure = el("figure", { "data-plot": name });
      try {
        if (texts[n] instanceof Error) throw texts[n];
        figure.appendChild(importSvg(texts[n]));
      } catch (e) {
        figure.appendChild(el("p", { class: "job-error", text: `${name}: ${e.message}` }));
      }
      figure.appendChild(el("figcaption", { class: "hint", text: name }));
      parts.figures.appendChild(figure);
    });
  }

  poll();
  return () => {
    disposed = true;
    clearTimeout(timer);
    if (animation) animation.dispose();
  };
}
