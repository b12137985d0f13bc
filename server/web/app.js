// gaitopt's web page: a client of the public REST API only (api.js), served by gaitoptd at /.
// Two views, chosen by the URL's fragment: the jobs (#/, or #/?limit=N for N a page) and one
// job (#/jobs/ID). When the
// server wants a token, the first 401 opens the token form; the token is kept in
// sessionStorage for this tab and sent as a bearer header from then on.

import * as api from "./api.js";
import { setText } from "./dom.js";
import { showJob } from "./job_view.js";
import { showJobs } from "./jobs_view.js";

const view = document.getElementById("view");
const pageError = document.getElementById("page-error");
const tokenPanel = document.getElementById("token-panel");
const tokenForm = document.getElementById("token-form");
const tokenInput = document.getElementById("token-input");
const tokenMessage = document.getElementById("token-message");

let dispose = () => {};

// What views report: every failed call, in the API's own words.
const page = {
  error(e) {
    pageError.hidden = false;
    const status = e.status ? ` (HTTP ${e.status}${e.code ? ", " + e.code : ""})` : "";
    setText(pageError, `${e.message}${status}`);
  },
  clearError() {
    pageError.hidden = true;
    setText(pageError, "");
  },
};

api.onUnauthorized((e, sent) => {
  // Several calls may fail at once with the same token: the first forgets it, and every one
  // reports on the token it sent.
  const had = sent !== "";
  if (had && api.token() === sent) api.setToken("");
  tokenPanel.hidden = false;
  setText(tokenMessage, had
    ? `The server refused the token: ${e.message} (HTTP 401). Enter the right one.`
    : `This server needs a bearer token: the API answered 401 (${e.message}). ` +
      "Enter it once; it is kept for this tab.");
  tokenInput.focus();
});

tokenForm.addEventListener("submit", (event) => {
  event.preventDefault();
  const value = tokenInput.value.trim();
  if (!value) return;
  api.setToken(value);
  tokenInput.value = "";
  tokenPanel.hidden = true;
  page.clearError();
  route();
});

function route() {
  dispose();
  const job = /^#\/jobs\/([A-Za-z0-9_-]+)$/.exec(location.hash);
  const limit = Number(new URLSearchParams(location.hash.split("?")[1] || "").get("limit"));
  dispose = job ? showJob(view, job[1], page) : showJobs(view, page, limit);
  window.scrollTo(0, 0);
}

window.addEventListener("hashchange", () => {
  page.clearError();
  route();
});
route();
