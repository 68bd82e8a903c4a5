// Trade studies: the list, and per study the trade table (indices with 95 % intervals, error
// against the reference, cost), error against cost as a Pareto plot per index, each ladder as a
// convergence plot with its verdict, and the CSV export.
"use strict";

const TradePage = (() => {
  function progressText(p) {
    const b = (p && p.by_state) || {};
    return `${b.succeeded ?? 0} succeeded · ${b.failed ?? 0} failed · ${b.cancelled ?? 0} cancelled · ` +
      `${(b.queued ?? 0) + (b.leased ?? 0) + (b.running ?? 0)} pending · ${(p && p.total) ?? "?"} rungs`;
  }

  // The page's words (study states, rung statuses, verdicts) in the job-state colours style.css
  // defines: a word without one is white on white.
  const TONE = { running: "running", completed: "succeeded", cancelled: "cancelled", ok: "succeeded",
    failed: "failed", refused: "leased", unfinished: "queued", converged: "succeeded",
    not_converged: "failed", inconclusive: "queued", undetermined: "queued", not_refined: "leased" };
  function badge(word) {
    return `<span class="state ${TONE[word] || "queued"}">${Fmt.esc(word)}</span>`;
  }

  function rungLabel(spec) {
    if (!spec) return "";
    if (spec.kind === "level") return spec.level;
    return `${spec.level} · ${spec.setting} = ${spec.value}`;
  }

  async function list(view, ctx) {
    view.innerHTML = `<h2>Trade studies</h2><table id="trade-table-list"><thead><tr><th>id</th><th>name</th>
      <th>state</th><th>progress</th><th>created</th></tr></thead><tbody></tbody></table>`;
    async function refresh() {
      const page = await Api.get("/v1/trade-studies" + Api.query({ limit: 100 }));
      view.querySelector("tbody").innerHTML = page.items.map(s => `<tr>
        <td><a href="#/trade-studies/${encodeURIComponent(s.id)}">${Fmt.esc(s.id)}</a></td>
        <td>${Fmt.esc(s.name || "")}</td><td>${badge(s.state)}</td>
        <td>${Fmt.bar(s.progress.fraction)} <span class="muted">${s.progress.terminal}/${s.progress.total}</span></td>
        <td>${Fmt.time(s.created_at)}</td></tr>`).join("") ||
        `<tr><td colspan="5" class="muted">no trade studies</td></tr>`;
    }
    await refresh();
    ctx.every(3000, refresh);
  }

  function interval(o, digits = 2) {
    if (!o) return "–";
    const bar = Number.isFinite(o.ci95_low) && Number.isFinite(o.ci95_high)
      ? ` <span class="muted">[${Fmt.num(o.ci95_low, digits)}, ${Fmt.num(o.ci95_high, digits)}]</span>` : "";
    const v = o.mean !== undefined ? o.mean : o.value;
    return `${Fmt.num(v, digits)}${bar}`;
  }

  function tradeTable(analysis, index) {
    const front = new Set((analysis.pareto || {})[index] || []);
    const rows = analysis.rungs.map(r => {
      const c = r.cost || {};
      const problem = r.problem && r.status !== "ok" ? ` title="${Fmt.esc(r.problem.message || "")}"` : "";
      return `<tr class="${r.is_reference ? "reference" : ""}">
        <td class="num">${r.rung}</td><td>${Fmt.esc(rungLabel(r.spec))}${r.is_reference ? " <b>(reference)</b>" : ""}</td>
        <td${problem}>${badge(r.status)}</td>
        <td><a href="#/jobs/${encodeURIComponent(r.job_id)}">${Fmt.esc(r.job_id)}</a></td>
        <td class="num">${Fmt.num(c.cpu_s, 2)}</td><td class="num">${Fmt.num(c.wall_s, 2)}</td>
        <td class="num">${Fmt.num(c.particle_steps_per_s, 2)}</td>
        <td class="num">${Fmt.num(r.effective ? r.effective.dt_s : null, 3)}</td>
        <td class="num">${interval(r.indices[index])}</td>
        <td class="num">${interval(r.error[index])}</td>
        <td>${front.has(r.rung) ? "Pareto" : ""}</td></tr>`;
    }).join("");
    return `<table id="trade-table"><thead><tr><th class="num">rung</th><th>level / setting</th><th>status</th>
      <th>job</th><th class="num">CPU s</th><th class="num">wall s</th><th class="num">particle-steps/s</th><th class="num">dt, s</th>
      <th class="num">${Fmt.esc(index)} [95 %]</th><th class="num">error vs reference [95 %]</th><th></th></tr></thead>
      <tbody>${rows}</tbody></table>`;
  }

  // |error| against cost; the bars are the error's interval folded onto |e|.
  function paretoPlot(analysis, index) {
    const front = (analysis.pareto || {})[index] || [];
    const point = r => {
      const e = r.error[index], c = r.cost || {};
      if (!e || !Number.isFinite(c.cost_s) || !(c.cost_s > 0)) return null;
      const h = Number.isFinite(e.half_width) ? e.half_width : NaN;
      return { x: c.cost_s, y: e.abs, lo: Math.max(0, e.abs - h), hi: e.abs + h,
        title: `${rungLabel(r.spec)}: |error| ${Fmt.num(e.abs)} at ${Fmt.num(c.cost_s)} s (${c.cost_source})` };
    };
    const all = analysis.rungs.map(point).filter(Boolean);
    const best = front.map(i => point(analysis.rungs[i])).filter(Boolean);
    return Charts.intervals([
      { label: "rungs", points: all, color: "#8c8f94" },
      { label: "Pareto front", points: best, line: true, color: "#b32d2e", radius: 4.5, className: "pareto-front" },
    ], { xlabel: "cost, s", ylabel: `|error| of ${index}`, logx: true, zeroy: true });
  }

  function convergencePlot(analysis, ladder, index) {
    const rungs = ladder.rungs.map(i => analysis.rungs[i]).filter(r => r.status === "ok" && r.indices[index]);
    const pts = rungs.map(r => ({ x: r.spec.value, y: r.indices[index].mean, lo: r.indices[index].ci95_low,
      hi: r.indices[index].ci95_high, title: `${rungLabel(r.spec)}: ${Fmt.num(r.indices[index].mean)}` }));
    const ref = analysis.reference && analysis.reference.rung !== null ? analysis.rungs[analysis.reference.rung] : null;
    const hline = ref && ref.indices[index] ? { y: ref.indices[index].mean, label: `reference (${ref.spec.level})` } : null;
    const logx = pts.length > 1 && pts.every(p => p.x > 0) && Math.max(...pts.map(p => p.x)) / Math.min(...pts.map(p => p.x)) > 8;
    return Charts.intervals([{ label: index, points: pts, line: true }],
      { xlabel: ladder.setting, ylabel: index, logx, hline, width: 380, height: 260 });
  }

  function rungTable(study) {
    return `<table id="rung-table"><thead><tr><th class="num">rung</th><th>level / setting</th><th>job</th>
      <th>state</th></tr></thead><tbody>${(study.rungs || []).map(r => `<tr><td class="num">${r.rung}</td>
      <td>${Fmt.esc(rungLabel(r.spec))}</td><td><a href="#/jobs/${encodeURIComponent(r.job_id)}">${Fmt.esc(r.job_id)}</a></td>
      <td>${Fmt.state(r.state)}</td></tr>`).join("")}</tbody></table>`;
  }

  async function detail(view, ctx, id) {
    let index = null;
    async function render() {
      const s = await Api.get(`/v1/trade-studies/${encodeURIComponent(id)}`);
      const a = s.analysis;
      const csv = `/v1/trade-studies/${encodeURIComponent(id)}?format=csv`;
      let html = `<h2>Trade study ${Fmt.esc(s.name || s.id)}</h2>
        <p>${badge(s.state)} ${Fmt.bar(s.progress.fraction)} <span class="muted">${progressText(s.progress)}</span>
        ${a ? ` · <a id="trade-csv" href="${csv}" download="${Fmt.esc(s.id)}.csv">CSV trade table</a>` : ""}
        ${s.state === "running" ? ` · <button id="trade-cancel">cancel</button>` : ""}</p>`;
      if (s.analysis_error) html += `<div class="error-box">${Fmt.esc(s.analysis_error.detail || "analysis failed")}</div>`;
      if (!a) {
        view.innerHTML = html + `<h3>Rungs</h3>${rungTable(s)}`;
      } else {
        if (!index || !a.indices.includes(index)) index = a.indices[0];
        const ref = a.reference || {};
        html += `<p>reference: ${ref.rung !== null ? `rung ${ref.rung} (${Fmt.esc(ref.level)})` : "none"}
          ${ref.note ? `<span class="muted">— ${Fmt.esc(ref.note)}</span>` : ""}</p>
          ${a.partial ? `<p id="trade-partial" class="error-box">partial analysis: ${Fmt.esc(a.partial.note)}</p>` : ""}
          <div class="filters"><label>index <select id="trade-index">${a.indices.map(n =>
            `<option${n === index ? " selected" : ""}>${Fmt.esc(n)}</option>`).join("")}</select></label></div>
          <div class="card"><h3>Error against cost: ${Fmt.esc(index)}</h3><div id="pareto-plot"></div></div>
          <h3>Trade table</h3><div style="overflow:auto">${tradeTable(a, index)}</div>
          <h3>Convergence</h3><div id="ladders" class="row"></div>`;
        view.innerHTML = html;
        view.querySelector("#pareto-plot").appendChild(paretoPlot(a, index));
        const holder = view.querySelector("#ladders");
        for (const l of a.ladders) {
          const card = document.createElement("div");
          card.className = "card ladder";
          const per = l.per_index[index] || {};
          card.innerHTML = `<h4>${Fmt.esc(l.setting)} at ${Fmt.esc(l.level)}: ${badge(l.verdict)}</h4>
            <p class="muted">${Fmt.esc(index)}: ${Fmt.esc(per.verdict || "")}${per.converged_from !== null && per.converged_from !== undefined
              ? ` from ${Fmt.esc(per.converged_from)}` : ""}${l.not_converged.length ? ` · still moving: ${Fmt.esc(l.not_converged.join(", "))}` : ""}${(l.inconclusive || []).length
              ? ` · intervals wider than ±${Fmt.esc(Fmt.num((a.convergence || {}).margin))}: ${Fmt.esc(l.inconclusive.join(", "))}` : ""}</p>
            ${l.note ? `<p class="muted ladder-note">${Fmt.esc(l.note)}</p>` : ""}`;
          card.appendChild(convergencePlot(a, l, index));
          holder.appendChild(card);
        }
        if (!a.ladders.length) holder.innerHTML = `<p class="muted">this study has no ladders</p>`;
        view.querySelector("#trade-index").addEventListener("change", e => { index = e.target.value; render(); });
      }
      const cancel = view.querySelector("#trade-cancel");
      if (cancel) cancel.addEventListener("click", async () => {
        try { await Api.post(`/v1/trade-studies/${encodeURIComponent(id)}/cancel`, {}); await render(); }
        catch (e) { ctx.status(e.message); }
      });
      // A cancelled study gets its partial analysis once its running rungs have ended.
      return s.state === "running" || (s.state === "cancelled" && !a && !s.analysis_error);
    }
    if (await render()) {
      ctx.every(2000, async () => {
        if (!(await render())) ctx.stopTimers();
      });
    }
  }

  return { list, detail };
})();
