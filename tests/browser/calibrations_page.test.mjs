// The calibrations page of a live server: a small pickup-finger dem_coarse calibration (2^2 over
// splint length and planter speed plus a centre point, one held-back point, 20 spacings a run)
// runs through the real workers and is fitted; the list shows it with its held-back error, its
// page shows the fitted surface (one row per fill parameter), the held-back table with its
// error interval, the design points, the analytic-against-DEM plot with one point per design
// and held-back point (redrawn for another rate) and every job it came from; no console errors.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { api, launchBrowser, sourceDir, startServer, waitFor, watchConsole } from "./harness.mjs";

const SPLINT = "/scene/geometry/splint_length_mm";
const SPEED = "/scene/operating/planter_speed_kmh";

test("calibrations page shows the fit, the held-back errors and the jobs", async () => {
  const server = await startServer({ workers: 2 });
  const browser = await launchBrowser();
  try {
    const base = JSON.parse(readFileSync(join(sourceDir, "schemas", "examples", "pickup_finger_potato.json"), "utf8"));
    delete base.fidelity;
    delete base.replicates;
    base.seed = 5;
    base.scene.sample = { spacings_per_replicate: 20 };
    const cal = await api(server, "POST", "/v1/calibrations", {
      name: "browser pickup calibration",
      base,
      factors: [{ name: "splint", pointer: SPLINT, low: 62, high: 82 },
        { name: "speed", pointer: SPEED, low: 4.6, high: 7.4 }],
      design: { type: "full_factorial_2", center_points: 1 },
      held_back: [{ [SPLINT]: 70, [SPEED]: 5.5 }],
    });
    assert.equal(cal.n_runs, 6);
    await waitFor(async () => (await api(server, "GET", `/v1/calibrations/${cal.id}`)).state !== "running",
      150000, "the calibration to be fitted");
    const done = await api(server, "GET", `/v1/calibrations/${cal.id}`);
    assert.equal(done.state, "completed", JSON.stringify(done.fit_error));
    const params = done.fit.surface.parameters.length;
    const designPoints = done.fit.fit.points.length;
    assert.ok(params >= 2 && designPoints === 5, JSON.stringify(done.fit.surface));

    const page = await browser.context.newPage();
    const problems = watchConsole(page);
    await page.goto(`${server.url}/#/calibrations`);
    const link = `#calibration-list a[href="#/calibrations/${cal.id}"]`;
    await page.waitForSelector(link);
    assert.match(await page.locator("#calibration-list tbody tr").first().innerText(),
      /pickup_finger[\s\S]*completed[\s\S]*single \d/);
    await page.click(link);
    await page.waitForSelector("#agreement-plot svg.intervals");
    assert.equal(await page.locator("#calibration-surface tbody tr").count(), params);
    assert.equal(await page.locator("#held-back-table tbody tr").count(), 1);
    assert.match(await page.locator("#held-back-table tbody tr").innerText(), /-?\d+\.\d \[-?\d+\.\d, -?\d+\.\d\]/);
    assert.equal(await page.locator("#design-table tbody tr").count(), designPoints);
    assert.equal(await page.locator("#agreement-plot .design-points circle.point").count(), designPoints);
    assert.equal(await page.locator("#agreement-plot .held-back-points circle.point").count(), 1);
    assert.equal(await page.locator("#calibration-runs tbody tr").count(), 6);
    assert.match(await page.locator("#calibration-source").innerText(), /fitted to 5 dem_coarse design points/);
    assert.match(await page.locator("#held-back-summary").innerText(), /held back: 1 points/);

    await page.selectOption("#calibration-rate", "multiple_pct");
    await page.waitForFunction(() => (document.querySelector("#agreement-plot svg") || {}).innerHTML?.includes("multiple_pct"));
    // A job of the calibration opens its job page.
    await page.locator("#calibration-runs a").first().click();
    await page.waitForFunction(() => location.hash.startsWith("#/jobs/"));
    assert.deepEqual(problems, [], "no console errors or failed requests");
    await page.close();
  } finally {
    await browser.close();
    await server.stop();
  }
});
