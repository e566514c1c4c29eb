// The pages' one way to the server (console app.js, teleop.js): the access token and the JSON
// request helper. An ES module; plain browser JavaScript, no build step.

// The token (when the server needs one) comes from the URL fragment "#token=…" — fragments are
// never sent to the server or logged — and is kept for this tab only (sessionStorage, where
// console.js reads it too). The fragment is dropped from the address bar once read.
export function readToken() {
  const match = location.hash.match(/token=([^&]+)/);
  if (match) {
    sessionStorage.setItem("vla-token", decodeURIComponent(match[1]));
    history.replaceState(null, "", location.pathname);
  }
  return sessionStorage.getItem("vla-token") || "";
}

// A server that hangs is as gone as one that refuses: requests give up after this long.
export const kRequestTimeoutMs = 2000;

// api(method, path, body) for a page: JSON in and out, the token as a Bearer header. getToken
// is asked on every request (the console's token form can change it); onDenied runs on a 401 or
// 403. A failed request throws an Error with the server's message and, when it answered, its
// HTTP status as `.status`.
export function makeApi(getToken, onDenied = () => {}) {
  return async function api(method, path, body) {
    const headers = {};
    const token = getToken();
    if (token) headers["Authorization"] = "Bearer " + token;
    if (body !== undefined) headers["Content-Type"] = "application/json";
    const abort = new AbortController();
    const timer = setTimeout(() => abort.abort(), kRequestTimeoutMs);
    let res;
    try {
      res = await fetch(path, {
        method, headers, body: body === undefined ? undefined : JSON.stringify(body),
        cache: "no-store", signal: abort.signal,
      });
    } catch (e) {
      throw new Error(`${method} ${path}: the server does not answer`);
    } finally {
      clearTimeout(timer);
    }
    if (res.status === 401 || res.status === 403) onDenied();
    const data = await res.json().catch(() => ({}));
    if (!res.ok) {
      const error = new Error(data.error || `${method} ${path}: HTTP ${res.status}`);
      error.status = res.status;
      throw error;
    }
    return data;
  };
}
