// The page's one way to the server: the public REST API under /v1, with the bearer token from
// sessionStorage when the user gave one. Every failure becomes an ApiError carrying the API's
// own error (code, message, field), so views can show the server's words.

const TOKEN_KEY = "gaitopt.token";

export class ApiError extends Error {
  constructor(status, code, message, field) {
    super(message);
    this.status = status;
    this.code = code;
    this.field = field || "";
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || "";
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// Called with the ApiError of every 401 and the token the request sent ("" for none), so the
// page can ask for the token in one place.
let unauthorizedHandler = () => {};
export function onUnauthorized(handler) {
  unauthorizedHandler = handler;
}

function headers(extra) {
  const h = Object.assign({}, extra);
  const t = token();
  if (t) h.Authorization = "Bearer " + t;
  return h;
}

async function errorOf(response) {
  let body = null;
  try {
    body = await response.json();
  } catch (e) {
    body = null;
  }
  const e = body && body.error ? body.error : {};
  return new ApiError(response.status, e.code || "http_error",
                      e.message || `HTTP ${response.status} ${response.statusText}`, e.field);
}

// The Response of a successful request; throws ApiError otherwise.
export async function request(method, path, body) {
  const sent = token();
  const init = { method, headers: headers(), cache: "no-store" };
  if (body !== undefined) {
    init.body = body;
    init.headers["Content-Type"] = "application/json";
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    throw new ApiError(0, "network_error", "the server did not answer (" + e.message + ")", "");
  }
  if (!response.ok) {
    const error = await errorOf(response);
    if (response.status === 401) unauthorizedHandler(error, sent);
    throw error;
  }
  return response;
}

export async function getJson(path) {
  return (await request("GET", path)).json();
}

export async function getText(path) {
  return (await request("GET", path)).text();
}

export async function postJob(text) {
  return (await request("POST", "/v1/jobs", text)).json();
}

export async function cancelJob(id) {
  return (await request("DELETE", "/v1/jobs/" + encodeURIComponent(id))).json();
}

// Saves what `path` answers as a file named `name`. A plain link cannot send the bearer
// header, so the file is fetched here and handed to the browser as a blob.
export async function download(path, name) {
  const blob = await (await request("GET", path)).blob();
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
