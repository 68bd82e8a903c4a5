// The trade-study page of a live server: a small disc study (analytic, dem_coarse and a two-rung
// dem_coarse time-step ladder, one replicate of a few spacings) runs to completion through the
// real workers; its page shows the Pareto plot of error against cost with the front drawn, the
// trade table with one row per rung, the ladder's convergence plot and verdict, and a CSV link
// that downloads the trade table; no console errors.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { api, launchBrowser, sourceDir, startServer, waitFor, watchConsole } from "./harness.mjs";

test("trade-study page shows the Pareto plot, the trade table and the convergence plot", async () => {
  const server = await startServer({ workers: 2 });
  const browser = await launchBrowser();
  try {
    const base = JSON.parse(readFileSync(join(sourceDir, "schemas", "examples", "horizontal_disc_maize_auxiliary.json"), "utf8"));
    delete base.scene.compensation; // the DEM levels do not model it
    base.replicates = 1;
    base.seed = 7;
    base.scene.sample = { ...(base.scene.sample || {}), spacings_per_replicate: 10 };
    const study = await api(server, "POST", "/v1/trade-studies", {
      name: "browser disc study",
      base,
      levels: ["analytic", "dem_coarse"],
      ladders: [{ setting: "time_step_fraction", level: "dem_coarse", values: [0.18, 0.12] }],
      indices: ["qualified_pct", "miss_pct", "single_fill_pct"],
    });
    assert.equal(study.n_rungs, 4);
    await waitFor(async () => (await api(server, "GET", `/v1/trade-studies/${study.id}`)).state !== "running",
      150000, "the trade study to complete");
    const done = await api(server, "GET", `/v1/trade-studies/${study.id}`);
    assert.equal(done.state, "completed");
    const ok = done.analysis.rungs.filter(r => r.status === "ok").length;
    assert.equal(ok, 4, JSON.stringify(done.analysis.rungs.map(r => [r.status, r.problem])));
    const front = done.analysis.pareto.qualified_pct;

    const page = await browser.context.newPage();
    const problems = watchConsole(page);
    await page.goto(`${server.url}/#/trade-studies`);
    await page.waitForSelector(`#trade-table-list a[href="#/trade-studies/${study.id}"]`);
    await page.click(`#trade-table-list a[href="#/trade-studies/${study.id}"]`);
    await page.waitForSelector("#pareto-plot svg.intervals");
    assert.equal(await page.locator("#pareto-plot .pareto-front circle.point").count(), front.length,
      "one highlighted point per rung on the front");
    assert.equal(await page.locator("#pareto-plot circle.point").count(), 4 + front.length);
    assert.equal(await page.locator("#trade-table tbody tr").count(), 4);
    assert.match(await page.locator("#trade-table tbody tr.reference").innerText(), /dem_coarse.*reference/);
    await page.waitForSelector("#ladders .ladder svg.intervals");
    assert.equal(await page.locator("#ladders .ladder").count(), 1);
    assert.equal(await page.locator("#ladders .ladder circle.point").count(), 2);
    assert.match(await page.locator("#ladders .ladder h4").innerText(),
      /time_step_fraction at dem_coarse: (converged|not_converged|inconclusive)/);

    // Another index redraws both plots.
    await page.selectOption("#trade-index", "miss_pct");
    await page.waitForFunction(() => (document.querySelector("#trade-table thead") || {}).innerText?.includes("miss_pct"));
    await page.waitForSelector("#pareto-plot svg.intervals");
    assert.match(await page.locator("#pareto-plot svg.intervals").innerHTML(), /miss_pct/);

    const href = await page.locator("#trade-csv").getAttribute("href");
    const csv = await page.evaluate(async url => {
      const r = await fetch(url);
      return { type: r.headers.get("content-type"), text: await r.text() };
    }, href);
    assert.match(csv.type, /^text\/csv/);
    assert.equal(csv.text.trim().split("\r\n").length, 5, "header + 4 rungs");
    assert.deepEqual(problems, [], "no console errors or failed requests");
    await page.close();
  } finally {
    await browser.close();
    await server.stop();
  }
});

test("a cancelled trade study's page says its analysis is partial and names the cancelled rungs", async () => {
  // No workers: every rung is still queued when the study is cancelled, so the cancel itself
  // stores the analysis (no rung finished) and the page must say so rather than draw a front.
  const server = await startServer({ workers: 0 });
  const browser = await launchBrowser();
  try {
    const base = JSON.parse(readFileSync(join(sourceDir, "schemas", "examples", "horizontal_disc_maize_auxiliary.json"), "utf8"));
    delete base.scene.compensation;
    const study = await api(server, "POST", "/v1/trade-studies", {
      name: "cancelled disc study", base, levels: ["analytic", "dem_coarse"], ladders: [], indices: ["qualified_pct"],
    });
    const cancelled = await api(server, "POST", `/v1/trade-studies/${study.id}/cancel`, {});
    assert.equal(cancelled.state, "cancelled");
    assert.deepEqual(cancelled.analysis.partial.cancelled, ["analytic", "dem_coarse"]);

    const page = await browser.context.newPage();
    const problems = watchConsole(page);
    await page.goto(`${server.url}/#/trade-studies/${study.id}`);
    await page.waitForSelector("#trade-partial");
    assert.match(await page.locator("#trade-partial").innerText(),
      /partial analysis: the study was cancelled: this analysis covers the 0 of 2 rungs that finished; cancelled: analytic, dem_coarse/);
    assert.equal(await page.locator("#trade-table tbody tr").count(), 2);
    assert.equal(await page.locator("#pareto-plot circle.point").count(), 0, "no rung ran, so no point");
    assert.deepEqual(problems, [], "no console errors or failed requests");
    await page.close();
  } finally {
    await browser.close();
    await server.stop();
  }
});
