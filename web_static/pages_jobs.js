// Jobs: the live job list and one job's detail (indices with intervals, spacing histogram; for DEM
// levels the progress while it runs, then releases and pocket occupancy over time, the peak
// contact force histogram with its damage threshold, shaft torque and power, from /trace/data).
"use strict";

const JobsPage = (() => {
  const states = ["", "queued", "leased", "running", "succeeded", "failed", "cancelled"];
  let filter = { state: "", device: "", tag: "" };

  function options(values, selected) {
    return values.map(v => `<option value="${v}"${v === selected ? " selected" : ""}>${v || "any"}</option>`).join("");
  }

  async function list(view, ctx) {
    const devices = ["", ...await Api.devices()];
    view.innerHTML = `
      <h2>Jobs</h2>
      <div class="filters">
        <label>state<select id="f-state">${options(states, filter.state)}</select></label>
        <label>device<select id="f-device">${options(devices, filter.device)}</select></label>
        <label>tag<input id="f-tag" value="${Fmt.esc(filter.tag)}" size="10"></label>
        <span id="counts" class="muted"></span>
      </div>
      <table id="jobs-table">
        <thead><tr><th>id</th><th>name</th><th>device</th><th>fidelity</th><th>state</th>
        <th>progress</th><th class="num">attempts</th><th>worker</th><th>created</th></tr></thead>
        <tbody></tbody>
      </table>
      <div class="pager"><button id="more" hidden>older jobs</button></div>`;
    const body = view.querySelector("tbody");
    let cursor = null, extra = [];
    const read = () => {
      filter = { state: view.querySelector("#f-state").value, device: view.querySelector("#f-device").value,
        tag: view.querySelector("#f-tag").value.trim() };
    };
    for (const id of ["#f-state", "#f-device", "#f-tag"]) {
      view.querySelector(id).addEventListener("change", () => { read(); extra = []; refresh(); });
    }
    const row = j => `<tr class="clickable" data-id="${Fmt.esc(j.id)}">
      <td><a href="#/jobs/${encodeURIComponent(j.id)}">${Fmt.esc(j.id)}</a></td>
      <td>${Fmt.esc(j.name || "")}</td><td>${Fmt.esc(j.device)}</td><td>${Fmt.esc(j.fidelity)}</td>
      <td>${Fmt.state(j.state)}</td>
      <td>${Fmt.bar(j.state === "succeeded" ? 1 : j.progress)} <span class="muted">${Fmt.esc(j.stage || "")}</span></td>
      <td class="num">${j.attempts ?? 0}</td><td>${Fmt.esc(j.worker_id || "")}</td>
      <td>${Fmt.time(j.created_at)}</td></tr>`;
    async function refresh() {
      const page = await Api.get("/v1/jobs" + Api.query({ ...filter, limit: 50 }));
      cursor = page.next_cursor;
      body.innerHTML = page.items.concat(extra).map(row).join("") ||
        `<tr><td colspan="9" class="muted">no jobs</td></tr>`;
      view.querySelector("#more").hidden = !cursor;
      view.querySelector("#counts").textContent = `${page.items.length + extra.length} shown`;
    }
    body.addEventListener("click", e => {
      const tr = e.target.closest("tr[data-id]");
      if (tr && e.target.tagName !== "A") location.hash = `#/jobs/${encodeURIComponent(tr.dataset.id)}`;
    });
    view.querySelector("#more").addEventListener("click", async () => {
      if (!cursor) return;
      const page = await Api.get("/v1/jobs" + Api.query({ ...filter, limit: 50, cursor }));
      extra = extra.concat(page.items);
      cursor = page.next_cursor;
      body.insertAdjacentHTML("beforeend", page.items.map(row).join(""));
      view.querySelector("#more").hidden = !cursor;
    });
    await refresh();
    ctx.every(1500, refresh);
  }

  function metricsTable(result) {
    const stats = result.metric_stats || {};
    const names = Object.keys(result.metrics || {});
    const rows = names.map(n => {
      const s = stats[n] || {};
      return `<tr><td>${Fmt.esc(n)}</td><td class="num">${Fmt.num(result.metrics[n])}</td>
        <td class="num">${Fmt.num(s.sd)}</td>
        <td class="num">${s.ci95_low !== undefined ? `${Fmt.num(s.ci95_low)} – ${Fmt.num(s.ci95_high)}` : "–"}</td>
        <td class="num">${s.n ?? ""}</td></tr>`;
    }).join("");
    return `<table class="metrics"><thead><tr><th>index</th><th class="num">mean</th><th class="num">sd</th>
      <th class="num">95 % interval</th><th class="num">n</th></tr></thead><tbody>${rows}</tbody></table>`;
  }

  // Nested objects (e.g. the indices before and after compensation) become nested lists.
  function kvBlock(obj) {
    if (!obj || typeof obj !== "object") return "";
    const value = v => {
      if (typeof v === "number") return Fmt.num(v, 4);
      if (Array.isArray(v)) return Fmt.esc(v.map(x => typeof x === "number" ? Fmt.num(x, 4) : JSON.stringify(x)).join(", "));
      if (v && typeof v === "object") return kvBlock(v);
      return Fmt.esc(v);
    };
    return `<dl class="kv">${Object.entries(obj).map(([k, v]) =>
      `<dt>${Fmt.esc(k)}</dt><dd>${value(v)}</dd>`).join("")}</dl>`;
  }

  async function detail(view, ctx, id) {
    view.innerHTML = `<h2>Job <span id="job-id">${Fmt.esc(id)}</span></h2><div id="job-body">loading…</div>`;
    const holder = view.querySelector("#job-body");
    let shownResult = false;
    async function refresh() {
      const job = await Api.get(`/v1/jobs/${encodeURIComponent(id)}`);
      const terminal = ["succeeded", "failed", "cancelled"].includes(job.state);
      // Long DEM jobs: the last checkpoint and every resume after a lost worker (job events).
      let resumes = [], lastCheckpoint = null;
      if (job.fidelity !== "analytic") {
        const ev = (await Api.get(`/v1/jobs/${encodeURIComponent(id)}/events`)).events || [];
        resumes = ev.filter(e => e.kind === "resumed_from_checkpoint");
        lastCheckpoint = ev.filter(e => e.kind === "checkpoint_saved").pop() || null;
      }
      const head = `<div class="card"><dl class="kv">
        <dt>state</dt><dd id="job-state">${Fmt.state(job.state)} ${terminal ? "" : `<span id="job-progress" data-progress="${Number(job.progress || 0)}">${Fmt.bar(job.progress)} ${Fmt.num(100 * (job.progress || 0), 1)} %</span>`}
          <span class="muted" id="job-stage">${Fmt.esc(job.stage || "")}</span></dd>
        <dt>device</dt><dd>${Fmt.esc(job.device)}</dd><dt>fidelity</dt><dd>${Fmt.esc(job.fidelity)}</dd>
        <dt>name</dt><dd>${Fmt.esc(job.name || "")}</dd><dt>tags</dt><dd>${Fmt.esc((job.tags || []).join(", "))}</dd>
        <dt>attempts</dt><dd>${job.attempts ?? 0} of ${job.max_attempts ?? "?"}</dd>
        <dt>worker</dt><dd>${Fmt.esc(job.worker_id || "–")}</dd>
        ${lastCheckpoint ? `<dt>checkpoint</dt><dd id="job-checkpoint">${Fmt.esc((lastCheckpoint.detail || {}).message || "saved")} · ${Fmt.time(lastCheckpoint.at)}</dd>` : ""}
        ${resumes.length ? `<dt>resumed</dt><dd id="job-resumed">${resumes.map(e => `<div>${Fmt.esc((e.detail || {}).message || "resumed from checkpoint")} · ${Fmt.time(e.at)}</div>`).join("")}</dd>` : ""}
        <dt>created</dt><dd>${Fmt.time(job.created_at)}</dd><dt>finished</dt><dd>${Fmt.time(job.finished_at)}</dd>
        ${job.sweep_id ? `<dt>sweep</dt><dd><a href="#/sweeps/${encodeURIComponent(job.sweep_id)}">${Fmt.esc(job.sweep_id)}</a></dd>` : ""}
        </dl>
        ${job.error ? `<div class="error-box" id="job-error">${Fmt.esc(job.error.title || job.error.code || "error")}: ${Fmt.esc(job.error.detail || job.error.message || "")}
          ${(job.error.errors || []).map(e => `<div>${Fmt.esc(e.path)}: ${Fmt.esc(e.message)}</div>`).join("")}</div>` : ""}
        ${terminal ? "" : `<button id="cancel">cancel</button>`}
        </div>`;
      if (!shownResult) holder.innerHTML = head + `<div id="job-result"></div>`;
      else holder.querySelector(".card").outerHTML = head;
      const cancel = holder.querySelector("#cancel");
      if (cancel) cancel.addEventListener("click", async () => {
        try { await Api.post(`/v1/jobs/${encodeURIComponent(id)}/cancel`); refresh(); }
        catch (e) { ctx.status(e.message); }
      });
      if (job.state === "succeeded" && !shownResult) {
        shownResult = true;
        await showResult(holder.querySelector("#job-result"), id, job);
      }
      if (terminal) ctx.stopTimers();
    }
    await refresh();
    ctx.every(1000, refresh);
  }

  async function showResult(box, id, job) {
    const result = await Api.get(`/v1/jobs/${encodeURIComponent(id)}/result`);
    const L = result.theoretical_spacing_m;
    box.innerHTML = `
      <div class="grid">
        <div class="card"><h3>Seeding-quality indices</h3>
          <p class="muted">theoretical spacing ${Fmt.num(L * 100, 1)} cm ·
          ${result.sample ? result.sample.spacings_total : "?"} spacings over ${result.replicates} replicate(s)</p>
          ${metricsTable(result)}</div>
        <div class="card"><h3>Spacing histogram</h3><div id="histogram"></div>
          <p><a id="trace-link" href="/v1/jobs/${encodeURIComponent(id)}/trace">download HDF5 trace</a> ·
          <a href="/v1/jobs/${encodeURIComponent(id)}/result">result JSON</a></p></div>
      </div>
      <div class="grid">
        <div class="card"><h3>Kinematics</h3>${kvBlock(result.kinematics)}</div>
        ${result.compensation ? `<div class="card"><h3>Compensation</h3>${kvBlock(result.compensation)}</div>` : ""}
        <div class="card"><h3>Level settings</h3>${settingsTable(result.level_settings)}
          ${(result.warnings || []).length ? `<h3>Warnings</h3><ul>${result.warnings.map(w => `<li>${Fmt.esc(w)}</li>`).join("")}</ul>` : ""}</div>
      </div>
      ${String(result.fidelity || "").startsWith("dem") ? `<div id="dem-plots" class="grid">
        <div class="card"><h3>Releases and pocket occupancy</h3><div id="dem-events">loading…</div></div>
        <div class="card"><h3>Peak contact force per seed</h3><div id="dem-peaks">loading…</div></div>
        <div class="card"><h3>Shaft torque and power</h3><div id="dem-torque">loading…</div><div id="dem-power"></div></div>
        </div>
        <p><a id="xdmf-link" href="/v1/jobs/${encodeURIComponent(id)}/trace.xdmf">XDMF for ParaView</a> ·
          <a id="geometry-link" href="/v1/jobs/${encodeURIComponent(id)}/geometry.stl">meter parts (STL)</a></p>` : ""}
      <details><summary>job document</summary><pre>${Fmt.esc(JSON.stringify(job.document, null, 2))}</pre></details>`;
    const h = result.spacing_histogram;
    if (h && h.counts && h.counts.length) {
      const marks = L ? [{ value: 0.5 * L, label: "0.5 L" }, { value: L, label: "L", color: "#2c6e49" },
        { value: 1.5 * L, label: "1.5 L" }] : [];
      box.querySelector("#histogram").appendChild(Charts.histogram(h.bin_edges_m, h.counts,
        { scale: 100, xlabel: "spacing (cm)", ylabel: "spacings", marks }));
    } else {
      box.querySelector("#histogram").textContent = "no spacings recorded";
    }
    if (String(result.fidelity || "").startsWith("dem")) await demPlots(box, id, result);
  }

  function settingsTable(settings) {
    const rows = Object.entries(settings || {}).map(([k, v]) =>
      `<tr><td>${Fmt.esc(k)}</td><td class="${typeof v === "number" ? "num" : ""}">${typeof v === "number" ? Fmt.num(v, 4) : Fmt.esc(typeof v === "object" ? JSON.stringify(v) : v)}</td></tr>`).join("");
    return `<table id="level-settings"><thead><tr><th>setting</th><th>value</th></tr></thead><tbody>${rows}</tbody></table>`;
  }

  // One trace column (all rows, pooled over replicates) through /trace/data.
  async function column(id, path) {
    let out = [], start = 0;
    for (;;) {
      const page = await Api.get(`/v1/jobs/${encodeURIComponent(id)}/trace/data` + Api.query({ path, start, count: 100000 }));
      out = out.concat(page.data);
      start += page.count;
      if (!page.count || start >= page.shape[0]) return out;
    }
  }

  async function demPlots(box, id, result) {
    const get = path => column(id, path).catch(() => null);
    const [evTime, evKind, evRep, rdTime, rdSeeds, rdRep, peaks, threshold, sTime, torque, power, sRep] = await Promise.all([
      get("/dem/events/time_s"), get("/dem/events/kind"), get("/dem/events/replicate"),
      get("/dem/readings/time_s"), get("/dem/readings/seeds"), get("/dem/readings/replicate"),
      get("/dem/peaks/max_contact_force_n"), get("/dem/runs/damage_force_threshold_n"),
      get("/dem/series/time_s"), get("/dem/series/shaft_torque_nm"), get("/dem/series/shaft_power_w"),
      get("/dem/series/replicate")]);
    const holder = sel => box.querySelector(sel);
    if (!evTime) {
      for (const sel of ["#dem-events", "#dem-peaks", "#dem-torque"]) holder(sel).textContent = "this trace has no /dem group";
      return;
    }
    // Replicate 0 over time: cumulative releases (a staircase) and the seeds of each pocket reading.
    const t = [], n = [];
    evTime.forEach((x, i) => { if (evKind[i] === 0 && evRep[i] === 0) { t.push(x); n.push(t.length); } });
    const rt = [], rs = [];
    (rdTime || []).forEach((x, i) => { if (rdRep[i] === 0) { rt.push(x); rs.push(rdSeeds[i]); } });
    holder("#dem-events").textContent = "";
    holder("#dem-events").appendChild(Charts.lines([
      { x: [0].concat(t), y: [0].concat(n), step: true, label: "seeds released (cumulative)" },
      { x: rt, y: rs, dots: true, label: "seeds per pocket at readout" }],
      { xlabel: "simulated time (s)", ylabel: "seeds" }));
    const limit = (threshold || []).find(v => v > 0);
    const forces = peaks || [];
    holder("#dem-peaks").textContent = "";
    if (forces.length) {
      const h = Charts.bin(forces, 30, Math.max(...forces, limit || 0) * 1.05);
      holder("#dem-peaks").appendChild(Charts.histogram(h.edges, h.counts, { xlabel: "largest contact force (N)",
        ylabel: "seeds", marks: limit ? [{ value: limit, label: `damage threshold ${Fmt.num(limit, 2)} N` }] : [] }));
    } else {
      holder("#dem-peaks").textContent = "no seeds recorded";
    }
    const st = [], tq = [], pw = [];
    (sTime || []).forEach((x, i) => { if (sRep[i] === 0) { st.push(x); tq.push(torque[i]); pw.push(power[i]); } });
    holder("#dem-torque").textContent = "";
    holder("#dem-torque").appendChild(Charts.lines([{ x: st, y: tq, label: "shaft torque (N m)" }],
      { xlabel: "simulated time (s)", ylabel: "torque (N m)", height: 200 }));
    holder("#dem-power").appendChild(Charts.lines([{ x: st, y: pw, label: "shaft power (W)", color: "#b26200" }],
      { xlabel: "simulated time (s)", ylabel: "power (W)", height: 200 }));
  }

  return { list, detail };
})();
