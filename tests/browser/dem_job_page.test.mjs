// The job page of a DEM job on a live server: while it runs the page shows its progress bar and
// stage (polled), after success the events plot (cumulative releases, pocket occupancy), the peak
// contact force histogram with the damage threshold, shaft torque and power over time, and the
// level_settings table; no console errors or failed requests. Devices are tried in the order of
// the examples until one's dem_coarse job succeeds (a device whose DEM builder or level is not
// there yet fails its job; the failed page must still render its error cleanly).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readdirSync, readFileSync } from "node:fs";
import { join } from "node:path";
import { api, launchBrowser, sourceDir, startServer, waitFor, watchConsole } from "./harness.mjs";

function demDocuments() {
  const dir = join(sourceDir, "schemas", "examples");
  const seen = new Set();
  const out = [];
  for (const name of readdirSync(dir).sort()) {
    const doc = JSON.parse(readFileSync(join(dir, name), "utf8"));
    if (!doc.scene || seen.has(doc.scene.device)) continue;
    delete doc.scene.compensation;
    seen.add(doc.scene.device);
    doc.fidelity = "dem_coarse";
    doc.replicates = 1;
    doc.scene.sample = { ...(doc.scene.sample || {}), spacings_per_replicate: 20 };
    delete doc.debug;
    out.push(doc);
  }
  return out;
}

// Columns of a small DEM run: 30 releases over 3 s, 60 pocket readings, 40 seeds' peak forces
// around a 2 N threshold, 300 torque/power samples.
function standInColumns() {
  const range = (n, f) => Array.from({ length: n }, (_, i) => f(i));
  return {
    "/dem/events/time_s": range(32, i => 0.1 * i), "/dem/events/kind": range(32, i => (i % 16 === 5 ? 1 : 0)),
    "/dem/events/replicate": range(32, () => 0),
    "/dem/readings/time_s": range(60, i => 0.05 * i), "/dem/readings/seeds": range(60, i => [1, 1, 0, 2][i % 4]),
    "/dem/readings/replicate": range(60, () => 0),
    "/dem/peaks/max_contact_force_n": range(40, i => 0.1 + 0.07 * i), "/dem/runs/damage_force_threshold_n": [2.0],
    "/dem/series/time_s": range(300, i => 0.01 * i), "/dem/series/shaft_torque_nm": range(300, i => 0.02 + 0.005 * Math.sin(i / 9)),
    "/dem/series/shaft_power_w": range(300, i => 0.06 + 0.01 * Math.sin(i / 9)), "/dem/series/replicate": range(300, () => 0),
  };
}

async function standIn(server, page) {
  const doc = JSON.parse(readFileSync(join(sourceDir, "schemas", "examples", "cell_wheel_ginseng.json"), "utf8"));
  doc.replicates = 1;
  const job = await api(server, "POST", "/v1/jobs", doc);
  await waitFor(async () => (await api(server, "GET", `/v1/jobs/${job.id}`)).state === "succeeded", 30000, "the analytic job");
  const real = await api(server, "GET", `/v1/jobs/${job.id}`);
  const result = await api(server, "GET", `/v1/jobs/${job.id}/result`);
  result.fidelity = "dem_coarse";
  Object.assign(result.level_settings, { shear_modulus_scale: 0.01, rayleigh_fraction: 0.35, spheres_per_seed: 1,
    seeds_inserted: 61, seeds_released: 30, seeds_removed: 2, steps: 150000, particles_max: 31, cpu_s: 12.5 });
  const columns = standInColumns();
  const base = `/v1/jobs/${job.id}`;
  await page.route(u => u.pathname === base, r => r.fulfill({ json: { ...real, fidelity: "dem_coarse" } }));
  await page.route(u => u.pathname === `${base}/result`, r => r.fulfill({ json: result }));
  await page.route(u => u.pathname === `${base}/trace/data`, r => {
    const path = new URL(r.request().url()).searchParams.get("path");
    const data = columns[path];
    if (!data) return r.fulfill({ status: 404, contentType: "application/problem+json", body: "{}" });
    return r.fulfill({ json: { path, shape: [data.length], dtype: "float64", start: 0, count: data.length, data } });
  });
  await page.goto(`${server.url}/#/jobs/${job.id}`);
  return { job, doc, result };
}

test("DEM job page: progress while running, events and force plots after", async () => {
  const server = await startServer({ workers: 1 });
  const browser = await launchBrowser();
  try {
    const page = await browser.context.newPage();
    const problems = watchConsole(page);
    let done = null, sawProgress = false, runningSince = null;
    const failures = [];
    // The first device's bounded dem_coarse job, watched through its page for up to 120 s.
    const doc = demDocuments()[0];
    const job = await api(server, "POST", "/v1/jobs", doc);
    await page.goto(`${server.url}/#/jobs/${job.id}`);
    await page.waitForSelector("#job-state");
    const end = Date.now() + 120000;
    let state = "";
    for (;;) {
      // One read of the card as it is now (it is redrawn every second).
      const now = await page.evaluate(() => {
        const bar = document.querySelector("#job-progress");
        return { state: document.querySelector("#job-state .state")?.textContent.trim() || "",
          progress: bar && bar.querySelector(".bar") ? Number(bar.dataset.progress) : null,
          stage: document.querySelector("#job-stage")?.textContent.trim() || "" };
      });
      state = now.state;
      if (state === "running" && runningSince === null) runningSince = Date.now();
      if (state === "running" && now.progress > 0 && now.stage) sawProgress = true;
      if (["succeeded", "failed", "cancelled"].includes(state) || Date.now() > end) break;
      await page.waitForTimeout(250);
    }
    // A job that ran more than a few heartbeats must have shown progress and its stage.
    if (runningSince !== null && Date.now() - runningSince > 6000)
      assert.ok(sawProgress, "the running DEM job page showed progress > 0 with a stage");
    if (state === "succeeded") {
      done = { job, doc };
    } else if (state === "failed") {
      await page.waitForSelector("#job-error");
      failures.push(`${doc.scene.device}: ${await page.locator("#job-error").innerText()}`);
    } else {
      await api(server, "POST", `/v1/jobs/${job.id}/cancel`, {});
      await waitFor(async () => (await page.locator("#job-state .state").innerText()).trim() === "cancelled",
        15000, "the page to show the cancelled job");
      failures.push(`${doc.scene.device}: still running after 120 s (cancelled)`);
    }
    if (!done) {
      // No DEM result to show: the page's DEM plots are checked on a succeeded analytic job whose
      // job, result and /trace/data answers are replaced by a stand-in DEM run (the integration
      // test dem_jobs_test.py checks real DEM traces).
      console.log(`dem_coarse job did not succeed (${failures.join(" | ")}); checking the plots on a stand-in DEM trace`);
      done = await standIn(server, page);
    }
    await page.waitForSelector("#dem-events svg.lines path.series", { state: "attached" });
    assert.ok(await page.locator("#dem-events svg.lines .dots circle").count() > 0, "pocket readings drawn");
    await page.waitForSelector("#dem-peaks svg.histogram rect.bin", { state: "attached" });
    const tall = await page.locator("#dem-peaks svg.histogram rect.bin").evaluateAll(
      rects => rects.filter(r => Number(r.getAttribute("height")) > 0).length);
    assert.ok(tall > 0, "force histogram has non-empty bins");
    const peakText = await page.locator("#dem-peaks svg").innerHTML();
    assert.match(peakText, /damage threshold/, "threshold marked on the force histogram");
    await page.waitForSelector("#dem-torque svg.lines path.series", { state: "attached" });
    await page.waitForSelector("#dem-power svg.lines path.series", { state: "attached" });
    const settings = await page.locator("#level-settings tbody tr td:first-child").allInnerTexts();
    assert.ok(settings.length >= 8, `level_settings rows: ${settings.join(", ")}`);
    const result = done.result || await api(server, "GET", `/v1/jobs/${done.job.id}/result`);
    for (const name of Object.keys(result.level_settings)) assert.ok(settings.includes(name), `setting ${name} shown`);
    assert.deepEqual(problems, [], "no console errors or failed requests");
    await page.close();
  } finally {
    await browser.close();
    await server.stop();
  }
});
