// Calibrations: the list (device, version, state, held-back error), and per calibration its fit
// (the fitted surface's parameters with standard errors, the design points' DEM fill against the
// calibrated analytic level, deviance), its error at the held-back points with intervals, a plot
// of analytic against DEM, and the DEM jobs it came from.
"use strict";

const CalibrationsPage = (() => {
  const RATES = ["empty_pct", "single_pct", "multiple_pct"];

  function rms(summary) {
    const r = summary && summary.rms_error_pct;
    if (!r) return `<span class="muted">–</span>`;
    return `empty ${Fmt.num(r.empty, 1)} · single ${Fmt.num(r.single, 1)} · multiple ${Fmt.num(r.multiple, 1)}`;
  }

  async function list(view, ctx) {
    view.innerHTML = `<h2>Calibrations</h2><table id="calibration-list"><thead><tr><th>id</th><th>name</th>
      <th>device</th><th class="num">version</th><th>state</th><th>progress</th>
      <th>held-back RMS error, points</th><th>created</th></tr></thead><tbody></tbody></table>`;
    async function refresh() {
      const page = await Api.get("/v1/calibrations" + Api.query({ limit: 100 }));
      view.querySelector("tbody").innerHTML = page.items.map(c => `<tr>
        <td><a href="#/calibrations/${encodeURIComponent(c.id)}">${Fmt.esc(c.id)}</a></td>
        <td>${Fmt.esc(c.name || "")}</td><td>${Fmt.esc(c.device)}</td><td class="num">${c.version}</td>
        <td>${Fmt.state(c.state)}</td>
        <td>${Fmt.bar(c.progress.fraction)} <span class="muted">${c.progress.terminal}/${c.progress.total}</span></td>
        <td>${rms(c.held_back_summary)}</td><td>${Fmt.time(c.created_at)}</td></tr>`).join("") ||
        `<tr><td colspan="8" class="muted">no calibrations</td></tr>`;
    }
    await refresh();
    ctx.every(3000, refresh);
  }

  function withInterval(o, digits = 1) {
    if (!o) return "–";
    if (typeof o === "number") return Fmt.num(o, digits);
    const bar = Number.isFinite(o.ci95_low) && Number.isFinite(o.ci95_high)
      ? ` <span class="muted">[${Fmt.num(o.ci95_low, digits)}, ${Fmt.num(o.ci95_high, digits)}]</span>` : "";
    return `${Fmt.num(o.value, digits)}${bar}`;
  }

  function factorText(set) {
    return Object.entries(set || {}).map(([k, v]) => `${Fmt.esc(k.split("/").pop())} = ${Fmt.num(v, 3)}`).join(", ");
  }

  function surfaceTable(surface) {
    const factors = surface.factors || [];
    const head = factors.map(f => `<th class="num">slope ${Fmt.esc(f.pointer.split("/").pop())}</th>`).join("");
    const rows = (surface.parameters || []).map(p => {
      const se = p.standard_errors || [];
      const cell = (v, s) => `${Fmt.num(v, 3)}${Number.isFinite(s) ? ` <span class="muted">± ${Fmt.num(s, 3)}</span>` : ""}`;
      return `<tr><td>${Fmt.esc(p.name)}</td><td class="num">${cell(p.log_intercept, se[0])}</td>
        ${(p.log_slopes || []).map((v, i) => `<td class="num">${cell(v, se[i + 1])}</td>`).join("")}</tr>`;
    }).join("");
    return `<p class="muted">log p = log intercept + Σ slope (x − centre) / half range; factors:
      ${factors.map(f => `${Fmt.esc(f.pointer)} (centre ${Fmt.num(f.centre, 3)}, half range ${Fmt.num(f.half_range, 3)})`).join("; ") || "none"}</p>
      <table id="calibration-surface"><thead><tr><th>parameter</th><th class="num">log intercept</th>${head}</tr></thead>
      <tbody>${rows}</tbody></table>`;
  }

  function pointsTable(id, rows, held) {
    const cols = RATES.map(r => `<th class="num">DEM ${r} [95 %]</th><th class="num">analytic ${r}${held ? " [95 %]" : ""}</th>` +
      (held ? `<th class="num">error [95 %]</th>` : "")).join("");
    const body = rows.map(p => `<tr><td>${factorText(p.factors)}</td>
      ${RATES.map(r => `<td class="num">${withInterval(p.dem[r])}</td><td class="num">${withInterval(p.analytic[r])}</td>` +
        (held ? `<td class="num">${withInterval(p.error && p.error[r])}</td>` : "")).join("")}
      <td>${(p.job_ids || []).map(j => `<a href="#/jobs/${encodeURIComponent(j)}">${Fmt.esc(j)}</a>`).join(" ")}</td></tr>`).join("");
    return `<table id="${id}"><thead><tr><th>point</th>${cols}<th>jobs</th></tr></thead>
      <tbody>${body || `<tr><td colspan="${2 + RATES.length * (held ? 3 : 2)}" class="muted">none</td></tr>`}</tbody></table>`;
  }

  // Analytic against DEM for one rate: the design points and the held-back points, the DEM's
  // interval as the bar; on the diagonal the calibrated level reproduces DEM.
  function agreementPlot(fit, rate) {
    const point = (p, kind) => {
      const d = p.dem[rate], a = p.analytic[rate];
      const av = typeof a === "number" ? a : a && a.value;
      if (!d || !Number.isFinite(d.value) || !Number.isFinite(av)) return null;
      return { x: av, y: d.value, lo: d.ci95_low, hi: d.ci95_high,
        title: `${kind} ${factorText(p.factors)}: analytic ${Fmt.num(av, 1)}, DEM ${Fmt.num(d.value, 1)}` };
    };
    const design = (fit.fit.points || []).map(p => point(p, "design")).filter(Boolean);
    const held = (fit.held_back || []).map(p => point(p, "held back")).filter(Boolean);
    const all = design.concat(held);
    const lo = Math.min(...all.map(p => Math.min(p.x, p.lo))), hi = Math.max(...all.map(p => Math.max(p.x, p.hi)));
    const diagonal = all.length ? [{ x: lo, y: lo }, { x: hi, y: hi }] : [];
    return Charts.intervals([
      { label: "analytic = DEM", points: diagonal, line: true, dashed: true, color: "#8c8f94", radius: 0.01 },
      { label: "design points", points: design, color: "#2271b1", className: "design-points" },
      { label: "held back", points: held, color: "#b32d2e", radius: 4.5, className: "held-back-points" },
    ], { xlabel: `calibrated analytic ${rate}`, ylabel: `DEM ${rate}`, width: 420, height: 300 });
  }

  function runsTable(runs) {
    return `<table id="calibration-runs"><thead><tr><th>job</th><th>role</th><th>point</th><th>factors</th>
      <th>state</th></tr></thead><tbody>${(runs || []).map(r => `<tr>
      <td><a href="#/jobs/${encodeURIComponent(r.job_id)}">${Fmt.esc(r.job_id)}</a></td>
      <td>${Fmt.esc((r.spec && r.spec.role) || "")}</td><td class="num">${(r.spec && r.spec.point) ?? ""}</td>
      <td>${factorText(r.spec && r.spec.set)}</td><td>${Fmt.state(r.state)}</td></tr>`).join("")}</tbody></table>`;
  }

  async function detail(view, ctx, id) {
    let rate = "single_pct";
    async function render() {
      const c = await Api.get(`/v1/calibrations/${encodeURIComponent(id)}`);
      const f = c.fit;
      let html = `<h2>Calibration ${Fmt.esc(c.name || c.id)}</h2>
        <p>${Fmt.esc(c.device)} · version ${c.version} · ${Fmt.state(c.state)} ${Fmt.bar(c.progress.fraction)}
        <span class="muted">${c.progress.terminal}/${c.progress.total} runs</span>
        ${c.state === "running" ? ` · <button id="calibration-cancel">cancel</button>` : ""}</p>`;
      if (c.fit_error) html += `<div class="error-box">${Fmt.esc(c.fit_error.detail || c.fit_error.title || "the fit failed")}</div>`;
      if (f) {
        const s = f.held_back_summary || {};
        html += `<p id="calibration-source">${Fmt.esc(f.source || "")} · level ${Fmt.esc(f.level)} ·
          deviance ${Fmt.num(f.fit.deviance, 2)} on ${f.fit.degrees_of_freedom} degrees of freedom ·
          ${f.fit.converged ? "converged" : "<b>not converged</b>"} · DEM CPU ${Fmt.num(f.dem_cpu_s, 1)} s</p>
          <p id="held-back-summary">held back: ${s.points ?? 0} points${Number.isFinite(s.points_within_interval)
            ? `, ${s.points_within_interval} with every error's interval covering 0` : ""}; RMS error, points: ${rms(s)}</p>
          <h3>Fitted surface</h3>${surfaceTable(f.surface)}
          <div class="filters"><label>rate <select id="calibration-rate">${RATES.map(r =>
            `<option${r === rate ? " selected" : ""}>${r}</option>`).join("")}</select></label></div>
          <div class="card"><h3>Analytic against DEM: ${Fmt.esc(rate)}</h3><div id="agreement-plot"></div></div>
          <h3>Held-back points</h3><div style="overflow:auto">${pointsTable("held-back-table", f.held_back || [], true)}</div>
          <h3>Design points</h3><div style="overflow:auto">${pointsTable("design-table", f.fit.points || [], false)}</div>`;
      }
      html += `<h3>Jobs</h3>${runsTable(c.runs)}`;
      view.innerHTML = html;
      if (f) {
        view.querySelector("#agreement-plot").appendChild(agreementPlot(f, rate));
        view.querySelector("#calibration-rate").addEventListener("change", e => { rate = e.target.value; render(); });
      }
      const cancel = view.querySelector("#calibration-cancel");
      if (cancel) cancel.addEventListener("click", async () => {
        try { await Api.post(`/v1/calibrations/${encodeURIComponent(id)}/cancel`, {}); await render(); }
        catch (e) { ctx.status(e.message); }
      });
      return c.state;
    }
    const state = await render();
    if (state === "running") {
      ctx.every(2000, async () => {
        if ((await render()) !== "running") ctx.stopTimers();
      });
    }
  }

  return { list, detail };
})();
