// The jobs page (#/): the submit form (the common case: a bundled model, stride, period,
// stance, cost, the physical constraints, the support ratio held or optimised), a JSON box for
// any job, and the table of jobs, newest first, paged with the API's cursor and refreshed while
// a job on the page is queued or running. The API validates every job: its error is shown
// beside the field it names.

import * as api from "./api.js";
import { clear, duration, el, fixed, localTime, sci, setText, statusBadge } from "./dom.js";
import { modelLabel } from "./job_view.js";

const PAGE_SIZE = 15; // unless the URL asks for another (#/?limit=N, 1 to 100)
const REFRESH_MS = 1000;
const CONSTRAINTS = [
  "normal_force", "friction", "foot_clearance", "torque_limits", "velocity_limits",
  "joint_limits",
];

// A number when the text is one, else the text itself, so the API words its own refusal.
function number(text) {
  const t = text.trim();
  const n = Number(t);
  return t !== "" && Number.isFinite(n) ? n : t;
}

function formJob(form) {
  const job = {
    model: { bundled: form.elements.model.value },
    gait: {
      stride: number(form.elements.stride.value),
      period: number(form.elements.period.value),
      stance: form.elements.stance.value,
    },
    cost: { type: form.elements.cost.value },
  };
  if (form.elements.ratio.value === "held") {
    job.gait.support_ratio = number(form.elements.support_ratio.value);
  }
  const constraints = {};
  for (const name of CONSTRAINTS) if (form.elements[name].checked) constraints[name] = true;
  if (Object.keys(constraints).length) job.constraints = constraints;
  return job;
}

function clearErrors(form) {
  for (const s of form.querySelectorAll("[data-error-for]")) setText(s, "");
  for (const i of form.querySelectorAll(".invalid")) {
    i.classList.remove("invalid");
    i.removeAttribute("aria-invalid");
  }
}

// The API's message beside the field its `field` names (or the nearest enclosing one:
// "constraints" for "constraints.friction_coefficient"), else under the form.
function showError(form, error) {
  clearErrors(form);
  let target = form.querySelector('[data-error-for=""]');
  let best = -1;
  for (const span of form.querySelectorAll("[data-error-for]")) {
    const f = span.dataset.errorFor;
    if (!f || !error.field) continue;
    const covers = error.field === f || error.field.startsWith(f + ".") ||
      error.field.startsWith(f + "[");
    if (covers && f.length > best) {
      best = f.length;
      target = span;
    }
  }
  setText(target, error.message);
  const field = target.closest(".field");
  const input = field &&
    field.querySelector("input:not([type=radio]):not([type=checkbox]), select");
  if (input && best >= 0) {
    input.classList.add("invalid");
    input.setAttribute("aria-invalid", "true");
  }
}

export function showJobs(root, page, limit) {
  const pageSize = Number.isInteger(limit) && limit >= 1 && limit <= 100 ? limit : PAGE_SIZE;
  const view = document.getElementById("jobs-template").content.cloneNode(true);
  const form = view.querySelector("#job-form");
  const jsonBox = view.querySelector("#job-json");
  const jsonError = view.querySelector("#json-error");
  const submitted = view.querySelector("#submitted");
  const tbody = view.querySelector("#jobs-table tbody");
  const empty = view.querySelector("#jobs-empty");
  const newer = view.querySelector("#page-newer");
  const older = view.querySelector("#page-older");
  const pageNumber = view.querySelector("#page-number");
  clear(root);
  root.appendChild(view);

  let disposed = false;
  let timer = null;
  const cursors = [null]; // cursors[n]: the cursor of page n (null: the newest)
  let pageIndex = 0;
  let nextCursor = null;

  const copyForm = () => { jsonBox.value = JSON.stringify(formJob(form), null, 2); };
  for (const radio of form.querySelectorAll("input[name=ratio]")) {
    radio.addEventListener("change", () => {
      form.elements.support_ratio.disabled = form.elements.ratio.value !== "held";
    });
  }
  root.querySelector("#form-to-json").addEventListener("click", copyForm);

  async function submit(text, onError) {
    let job;
    try {
      job = await api.postJob(text);
    } catch (e) {
      onError(e);
      return;
    }
    submitted.hidden = false;
    clear(submitted);
    submitted.append("Submitted ", el("a", { href: "#/jobs/" + job.id, text: job.id }),
      ` (${job.status}).`);
    submitted.dataset.jobId = job.id;
    pageIndex = 0;
    load();
  }

  form.addEventListener("submit", (event) => {
    event.preventDefault();
    clearErrors(form);
    submit(JSON.stringify(formJob(form)), (e) => showError(form, e));
  });
  root.querySelector("#submit-json").addEventListener("click", () => {
    setText(jsonError, "");
    submit(jsonBox.value, (e) => setText(jsonError, e.message));
  });
  newer.addEventListener("click", () => { if (pageIndex > 0) { pageIndex -= 1; load(); } });
  older.addEventListener("click", () => {
    if (!nextCursor) return;
    cursors[pageIndex + 1] = nextCursor;
    pageIndex += 1;
    load();
  });

  async function loadModels() {
    const select = form.elements.model;
    try {
      const { models } = await api.getJson("/v1/models");
      clear(select);
      for (const m of models) {
        select.appendChild(el("option", { value: m.name, text: m.name, title: m.description }));
      }
      if (models.some((m) => m.name === "five_link_runner")) select.value = "five_link_runner";
      copyForm();
    } catch (e) {
      page.error(e);
    }
  }

  function progressText(job) {
    const p = job.progress;
    if (job.status === "queued") return "queued";
    if (job.status === "running") {
      if (!p || p.iteration === null) return "restoring the guess";
      return `it ${p.iteration}, E ${fixed(p.energy_J, 3)} J, |c| ${sci(p.continuity_residual, 2)}`;
    }
    return job.termination || (job.error ? job.error.code : "");
  }

  function durationOf(job) {
    if (job.status === "running" && job.progress) return duration(job.progress.elapsed_seconds);
    if (!job.started_at || !job.finished_at) return "\u2014";
    return duration((Date.parse(job.finished_at) - Date.parse(job.started_at)) / 1000);
  }

  function row(job) {
    const s = job.summary || {};
    const status = el("span");
    statusBadge(status, job.status);
    const progress = el("td", { class: "progress-cell", text: progressText(job) });
    if (job.progress && job.progress.iteration !== null) {
      progress.dataset.iteration = String(job.progress.iteration); // read by the browser test
    }
    return el("tr", { "data-job-id": job.id, "data-status": job.status },
      el("td", {}, el("a", { href: "#/jobs/" + job.id, text: job.id })),
      el("td", {}, status),
      el("td", { text: modelLabel(s) }),
      el("td", { text: s.stride }),
      el("td", { text: s.period }),
      el("td", { text: s.cost }),
      progress,
      el("td", { text: localTime(job.created_at) }),
      el("td", { text: durationOf(job) }));
  }

  async function load() {
    clearTimeout(timer);
    if (disposed) return;
    const cursor = cursors[pageIndex];
    let list;
    try {
      const after = cursor ? `&cursor=${encodeURIComponent(cursor)}` : "";
      list = await api.getJson(`/v1/jobs?limit=${pageSize}${after}`);
    } catch (e) {
      page.error(e);
      if (e.status !== 401) timer = setTimeout(load, 5 * REFRESH_MS);
      return;
    }
    if (disposed) return;
    page.clearError();
    clear(tbody);
    for (const job of list.jobs) tbody.appendChild(row(job));
    empty.hidden = list.jobs.length > 0 || pageIndex > 0;
    nextCursor = list.next_cursor;
    older.disabled = !nextCursor;
    newer.disabled = pageIndex === 0;
    setText(pageNumber, `page ${pageIndex + 1}`);
    if (list.jobs.some((j) => j.status === "queued" || j.status === "running")) {
      timer = setTimeout(load, REFRESH_MS);
    }
  }

  loadModels();
  load();
  return () => {
    disposed = true;
    clearTimeout(timer);
  };
}
