// Hash router: each page gets a context whose timers stop when the user navigates away.
"use strict";

(() => {
  const view = document.getElementById("view");
  let timers = [];

  function stopTimers() { timers.forEach(clearInterval); timers = []; }

  function context() {
    return {
      every(ms, fn) {
        const t = setInterval(() => fn().catch(e => status(e.message)), ms);
        timers.push(t);
      },
      stopTimers,
      status,
    };
  }

  function status(text) { document.getElementById("status-line").textContent = text || ""; }

  const routes = [
    [/^#\/jobs\/([^/]+)$/, (v, c, m) => JobsPage.detail(v, c, decodeURIComponent(m[1])), "jobs"],
    [/^#\/results$/, (v, c) => ResultsPage.show(v, c), "results"],
    [/^#\/sweeps\/([^/]+)$/, (v, c, m) => SweepsPage.detail(v, c, decodeURIComponent(m[1])), "sweeps"],
    [/^#\/sweeps$/, (v, c) => SweepsPage.list(v, c), "sweeps"],
    [/^#\/schedules$/, (v, c) => SweepsPage.schedules(v, c), "schedules"],
    [/^#\/trade-studies\/([^/]+)$/, (v, c, m) => TradePage.detail(v, c, decodeURIComponent(m[1])), "trade"],
    [/^#\/trade-studies$/, (v, c) => TradePage.list(v, c), "trade"],
    [/^#\/calibrations\/([^/]+)$/, (v, c, m) => CalibrationsPage.detail(v, c, decodeURIComponent(m[1])), "calibrations"],
    [/^#\/calibrations$/, (v, c) => CalibrationsPage.list(v, c), "calibrations"],
    [/^(#\/jobs)?$/, (v, c) => JobsPage.list(v, c), "jobs"],
  ];

  async function route() {
    stopTimers();
    status("");
    const hash = location.hash || "#/jobs";
    for (const [re, page, nav] of routes) {
      const m = hash.match(re);
      if (!m) continue;
      document.querySelectorAll("nav a").forEach(a => a.classList.toggle("active", a.dataset.nav === nav));
      try { await page(view, context(), m); }
      catch (e) { view.innerHTML = `<div class="error-box">${Fmt.esc(e.message)}</div>`; }
      return;
    }
    view.innerHTML = `<div class="error-box">no page at ${Fmt.esc(hash)}</div>`;
  }

  async function health() {
    const el = document.getElementById("health");
    try {
      const r = await fetch("/readyz");
      el.className = "health " + (r.ok ? "ok" : "down");
      el.textContent = r.ok ? "server ready" : "server not ready";
    } catch (_) {
      el.className = "health down";
      el.textContent = "server unreachable";
    }
  }

  window.addEventListener("hashchange", route);
  route();
  health();
  setInterval(health, 5000);
})();
