// The token and the fetches of the standalone pages (board.js, view.js). The console and teleop
// pages use api.js, which also times requests out and drops the fragment; these pages do neither
// (an episode can take longer than its timeout to load).
// A server started with --token puts it in the URL fragment "#token=…", which the browser never
// sends; the page keeps it in sessionStorage under its own key, so a reload without the fragment
// still has it, and sends it as "Authorization: Bearer T".

function readToken(storageKey) {
  const match = location.hash.match(/token=([^&]+)/);
  if (match) sessionStorage.setItem(storageKey, decodeURIComponent(match[1]));
  return sessionStorage.getItem(storageKey) || "";
}

// { token, fetchOk, getJson, getBlob }: fetchOk(path) resolves the Response of a 2xx answer and
// throws the answer's {"error"} (else "PATH: HTTP N") for any other; nothing is cached.
export function pageApi(storageKey) {
  const token = readToken(storageKey);
  const headers = token ? { Authorization: "Bearer " + token } : {};
  async function fetchOk(path) {
    const res = await fetch(path, { headers, cache: "no-store" });
    if (!res.ok) {
      const body = await res.json().catch(() => ({}));
      throw new Error(body.error || `${path}: HTTP ${res.status}`);
    }
    return res;
  }
  return {
    token,
    fetchOk,
    getJson: async (path) => (await fetchOk(path)).json(),
    getBlob: async (path) => (await fetchOk(path)).blob(),
  };
}
