// REST access for the dashboard: the dashboard talks to the server only through /v1.
"use strict";

const Api = (() => {
  // The API token (read scope at least; submit to start jobs), kept in this browser only. A
  // server started with --public-read needs none for reading.
  const tokenKey = "sowsim.token";
  const legacyKey = "sowsim.client_token";

  function token() { return localStorage.getItem(tokenKey) || localStorage.getItem(legacyKey) || ""; }
  function setToken(value) {
    if (value) localStorage.setItem(tokenKey, value);
    else localStorage.removeItem(tokenKey);
    localStorage.removeItem(legacyKey);
  }
  function authHeaders(headers) {
    if (token()) headers.Authorization = `Bearer ${token()}`;
    return headers;
  }

  // A token form in the header, shown when the server refuses a request for want of a token
  // (401) or of a scope (403); saving it reloads the page with the new token.
  function askForToken(message) {
    let form = document.getElementById("token-form");
    if (!form) {
      form = document.createElement("form");
      form.id = "token-form";
      form.className = "token-form";
      form.innerHTML = `<label>API token <input id="token-input" type="password" autocomplete="off"
        placeholder="sst_… or the client token"></label> <button type="submit">Save</button>
        <span id="token-message" class="muted"></span>`;
      form.addEventListener("submit", ev => {
        ev.preventDefault();
        setToken(document.getElementById("token-input").value.trim());
        location.reload();
      });
      (document.querySelector("header") || document.body).appendChild(form);
    }
    document.getElementById("token-message").textContent = message;
  }

  // Problem-details JSON becomes an Error whose message names the offending fields.
  async function problem(response) {
    let detail = `${response.status} ${response.statusText}`;
    try {
      const body = await response.json();
      detail = body.detail || body.title || detail;
      if (Array.isArray(body.errors) && body.errors.length) {
        detail += ": " + body.errors.map(e => `${e.path || "(document)"} ${e.message}`).join("; ");
      }
    } catch (_) { /* not JSON */ }
    if (response.status === 401 || response.status === 403) askForToken(detail);
    const err = new Error(detail);
    err.status = response.status;
    return err;
  }

  async function get(path) {
    const response = await fetch(path, { headers: authHeaders({ Accept: "application/json" }) });
    if (!response.ok) throw await problem(response);
    return response.json();
  }

  async function post(path, body) {
    const headers = authHeaders({ "Content-Type": "application/json", Accept: "application/json" });
    const response = await fetch(path, { method: "POST", headers, body: JSON.stringify(body || {}) });
    if (!response.ok) throw await problem(response);
    return response.json();
  }

  // Links into /v1 (trace, result, XDMF, STL downloads) cannot carry a header: with a token set,
  // a click fetches the file with it and saves it under the name the link implies.
  document.addEventListener("click", async ev => {
    const a = ev.target.closest && ev.target.closest("a[href^='/v1/']");
    if (!a || !token() || ev.button !== 0 || ev.ctrlKey || ev.metaKey) return;
    ev.preventDefault();
    const response = await fetch(a.getAttribute("href"), { headers: authHeaders({}) });
    if (!response.ok) { await problem(response); return; }
    const url = URL.createObjectURL(await response.blob());
    const save = document.createElement("a");
    save.href = url;
    save.download = a.getAttribute("download") ||
      a.getAttribute("href").split("?")[0].replace(/^\/v1\/jobs\//, "").replace(/\//g, "_");
    document.body.appendChild(save);
    save.click();
    save.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  });

  function query(params) {
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(params)) {
      if (v !== undefined && v !== null && v !== "") q.append(k, v);
    }
    const s = q.toString();
    return s ? `?${s}` : "";
  }

  // The device names, from the scene schema the server validates with (its device enum is the
  // registry's list, checked by tests/unit/scene/device_list_test.cpp), so a new device appears in
  // every filter without an edit here.
  let deviceNames = null;
  function devices() {
    if (!deviceNames) {
      deviceNames = get("/v1/schemas/scene.schema.json")
        .then(s => s.properties.device.enum)
        .catch(e => { deviceNames = null; throw e; });
    }
    return deviceNames;
  }

  return { get, post, query, token, setToken, devices };
})();

// Formatting helpers shared by the pages.
const Fmt = {
  num(v, digits = 2) {
    if (v === null || v === undefined || Number.isNaN(v)) return "–";
    if (typeof v !== "number") return String(v);
    if (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0)) return v.toExponential(digits);
    return v.toFixed(digits);
  },
  time(iso) {
    if (!iso) return "–";
    const d = new Date(iso);
    return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
  },
  esc(s) {
    return String(s ?? "").replace(/[&<>"']/g, c => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;",
      '"': "&quot;", "'": "&#39;" }[c]));
  },
  state(s) { return `<span class="state ${Fmt.esc(s)}">${Fmt.esc(s)}</span>`; },
  bar(fraction) {
    const pct = Math.max(0, Math.min(1, fraction || 0)) * 100;
    return `<span class="bar" title="${pct.toFixed(0)} %"><span style="width:${pct}%"></span></span>`;
  },
};
