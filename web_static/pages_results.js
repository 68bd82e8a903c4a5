// Results: query across finished jobs by device, tags and metric ranges; CSV export of the same query.
"use strict";

const ResultsPage = (() => {
  const ops = ["gte", "lte", "gt", "lt", "eq", "ne"];
  let saved = { device: "", fidelity: "", tag: "", metric: "qualified_pct", op: "gte", value: "",
    scenePath: "", sceneOp: "gte", sceneValue: "", sort: "-finished_at" };

  function params(f) {
    const p = { device: f.device, fidelity: f.fidelity, tag: f.tag, sort: f.sort, limit: 100 };
    if (f.metric && f.value !== "") p[`metric.${f.metric}.${f.op}`] = f.value;
    if (f.scenePath && f.sceneValue !== "") p[`scene.${f.scenePath}.${f.sceneOp}`] = f.sceneValue;
    return p;
  }

  async function show(view, ctx) {
    const f = saved;
    const devices = await Api.devices();
    const opt = (vals, sel) => vals.map(v => `<option${v === sel ? " selected" : ""}>${v}</option>`).join("");
    view.innerHTML = `
      <h2>Results</h2>
      <form class="filters" id="rf">
        <label>device<select name="device">${opt(["", ...devices], f.device)}</select></label>
        <label>fidelity<input name="fidelity" value="${Fmt.esc(f.fidelity)}" size="8"></label>
        <label>tag<input name="tag" value="${Fmt.esc(f.tag)}" size="8"></label>
        <label>metric<input name="metric" value="${Fmt.esc(f.metric)}" size="14"></label>
        <label>op<select name="op">${opt(ops, f.op)}</select></label>
        <label>value<input name="value" value="${Fmt.esc(f.value)}" size="6"></label>
        <label>scene path (dots)<input name="scenePath" value="${Fmt.esc(f.scenePath)}" size="22"
          placeholder="operating.planter_speed_kmh"></label>
        <label>op<select name="sceneOp">${opt(ops, f.sceneOp)}</select></label>
        <label>value<input name="sceneValue" value="${Fmt.esc(f.sceneValue)}" size="6"></label>
        <label>sort<input name="sort" value="${Fmt.esc(f.sort)}" size="16"></label>
        <button type="submit">query</button>
        <a id="csv" href="#">CSV</a>
      </form>
      <div id="rmsg" class="muted"></div>
      <div style="overflow:auto"><table id="results-table"><thead></thead><tbody></tbody></table></div>
      <div class="pager"><button id="rmore" hidden>more</button></div>`;
    const form = view.querySelector("#rf");
    let cursor = null, columns = [];
    const render = (items, append) => {
      if (!append) {
        const names = new Set();
        items.forEach(r => Object.keys(r.metrics || {}).forEach(n => names.add(n)));
        columns = [...names];
        view.querySelector("thead").innerHTML = `<tr><th>job</th><th>device</th><th>fidelity</th><th>finished</th>
          ${columns.map(c => `<th class="num">${Fmt.esc(c)}</th>`).join("")}</tr>`;
        view.querySelector("tbody").innerHTML = "";
      }
      view.querySelector("tbody").insertAdjacentHTML("beforeend", items.map(r => `<tr>
        <td><a href="#/jobs/${encodeURIComponent(r.job_id)}">${Fmt.esc(r.job_id)}</a></td>
        <td>${Fmt.esc(r.device)}</td><td>${Fmt.esc(r.fidelity)}</td><td>${Fmt.time(r.finished_at)}</td>
        ${columns.map(c => `<td class="num">${Fmt.num((r.metrics || {})[c])}</td>`).join("")}</tr>`).join(""));
    };
    async function run(append) {
      const data = new FormData(form);
      saved = Object.fromEntries(data.entries());
      const p = params(saved);
      view.querySelector("#csv").href = "/v1/results" + Api.query({ ...p, format: "csv", limit: 10000 });
      try {
        const page = await Api.get("/v1/results" + Api.query(append ? { ...p, cursor } : p));
        cursor = page.next_cursor;
        render(page.items, append);
        view.querySelector("#rmore").hidden = !cursor;
        view.querySelector("#rmsg").textContent = page.items.length ? "" : "no results match";
      } catch (e) {
        view.querySelector("#rmsg").textContent = e.message;
      }
    }
    form.addEventListener("submit", e => { e.preventDefault(); run(false); });
    view.querySelector("#rmore").addEventListener("click", () => run(true));
    await run(false);
  }

  return { show };
})();
