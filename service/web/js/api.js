// Calls to the daemon's API with the token, errors as ApiError, and artifacts as blob URLs (an
// <img> or a download link cannot send the Authorization header, so the page fetches them).

const TOKEN_KEY = "pdsfem.token";

export class ApiError extends Error {
  constructor(status, code, message, field) {
    super(message);
    this.status = status;
    this.code = code;
    this.field = field;
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || "";
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// Listeners told when the daemon answers 401: the page then asks for the token.
const unauthorizedListeners = [];
export function onUnauthorized(listener) {
  unauthorizedListeners.push(listener);
}

async function request(path, options = {}) {
  const headers = Object.assign({}, options.headers || {});
  if (token()) headers["Authorization"] = "Bearer " + token();
  const response = await fetch(path, Object.assign({}, options, { headers }));
  if (response.ok) return response;
  let code = "http_" + response.status, message = response.statusText, field = null;
  try {
    const body = await response.json();
    if (body && body.error) ({ code, message, field } = body.error);
  } catch (_) {
    // not a JSON error body: keep the status line
  }
  if (response.status === 401) unauthorizedListeners.forEach((l) => l());
  throw new ApiError(response.status, code, message, field);
}

export async function getJson(path, options) {
  return (await request(path, options)).json();
}

export async function postJson(path, text, headers = {}) {
  const response = await request(path, {
    method: "POST",
    body: text,
    headers: Object.assign({ "Content-Type": "application/json" }, headers),
  });
  return { status: response.status, body: await response.json() };
}

export async function getText(path) {
  return (await request(path)).text();
}

// A blob: URL of an artifact. The newest 300 are kept (a Table 2 grid's thumbnails and a run's
// pictures, with room to go back and forth); older ones are revoked, so memory stays bounded.
const blobCache = new Map();
const BLOB_CACHE_SIZE = 300;
export async function blobUrl(path) {
  if (blobCache.has(path)) {
    const hit = blobCache.get(path);
    blobCache.delete(path);  // most recently used goes last
    blobCache.set(path, hit);
    return hit;
  }
  const promise = request(path).then((r) => r.blob()).then((b) => URL.createObjectURL(b));
  blobCache.set(path, promise);
  promise.catch(() => blobCache.delete(path));
  while (blobCache.size > BLOB_CACHE_SIZE) {
    const [oldest, url] = blobCache.entries().next().value;
    blobCache.delete(oldest);
    url.then((u) => URL.revokeObjectURL(u)).catch(() => {});
  }
  return promise;
}

// Saves what `path` returns as a file named `filename`, with the token.
export async function download(path, filename) {
  const blob = await (await request(path)).blob();
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}
