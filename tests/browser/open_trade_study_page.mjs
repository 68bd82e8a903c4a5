// Opens a stored trade study's page in headless Chromium and reports what it drew: for a study
// measured by tests/bench/trade/run_trade_study.py with SOWSIM_KEEP_DATA=1, whose own server is
// gone. Starts sowsim-server (no workers) on a copy of that data directory, so the measurement's
// database is left as it was, and exits 1 on a console error, a failed request or a page without
// the Pareto plot.
//
//   BUILD_DIR=build node tests/browser/open_trade_study_page.mjs DATA_DIR [STUDY_ID] [--screenshot F]
//
// Without STUDY_ID the newest study is opened.
import { spawn } from "node:child_process";
import { cpSync, mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { buildDir, launchBrowser, sourceDir, watchConsole } from "./harness.mjs";

const args = process.argv.slice(2);
const shotAt = args.indexOf("--screenshot");
const screenshot = shotAt >= 0 ? args.splice(shotAt, 2)[1] : null;
const [source, wanted] = args;
if (!source) {
  console.error("usage: open_trade_study_page.mjs DATA_DIR [STUDY_ID] [--screenshot FILE]");
  process.exit(2);
}

const dataDir = mkdtempSync(join(tmpdir(), "sowsim-trade-page-"));
cpSync(source, dataDir, { recursive: true });
const proc = spawn(join(buildDir, "bin", "sowsim-server"),
  ["--listen", "127.0.0.1:0", "--data", dataDir, "--workers", "0", "--token-file", join(dataDir, "tokens"),
   "--static-dir", join(sourceDir, "web_static"), "--public-read"], { stdio: ["ignore", "pipe", "pipe"] });
let log = "";
let code = 1;
let browser = null;
try {
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error("server did not start in 20 s:\n" + log)), 20000);
    proc.stdout.on("data", c => {
      log += c;
      const m = log.match(/listening on (http:\/\/[0-9.]+:\d+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    proc.stderr.on("data", c => { log += c; });
    proc.on("exit", c => { clearTimeout(timer); reject(new Error(`server exited (${c}):\n${log}`)); });
  });
  const studies = await (await fetch(`${url}/v1/trade-studies?limit=100`)).json();
  const id = wanted || (studies.items[0] || {}).id;
  if (!id) throw new Error("no trade study in " + source);
  const study = await (await fetch(`${url}/v1/trade-studies/${id}`)).json();
  browser = await launchBrowser();
  const page = await browser.context.newPage();
  const problems = watchConsole(page);
  await page.goto(`${url}/#/trade-studies/${id}`);
  await page.waitForSelector("#pareto-plot svg.intervals", { timeout: 20000 });
  await page.waitForSelector("#ladders .ladder svg.intervals", { timeout: 20000 });
  const drawn = {
    study: id,
    state: study.state,
    rungs_in_table: await page.locator("#trade-table tbody tr").count(),
    points: await page.locator("#pareto-plot circle.point").count(),
    front_points: await page.locator("#pareto-plot .pareto-front circle.point").count(),
    front_in_analysis: ((study.analysis || {}).pareto || {})[(study.analysis || {}).indices?.[0]]?.length ?? null,
    ladders: await page.locator("#ladders .ladder h4").allInnerTexts(),
    partial: (await page.locator("#trade-partial").count()) ? await page.locator("#trade-partial").innerText() : null,
    problems,
  };
  if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });
  console.log(JSON.stringify(drawn, null, 1));
  const ok = problems.length === 0 && drawn.rungs_in_table === study.n_rungs &&
    drawn.front_points === drawn.front_in_analysis;
  code = ok ? 0 : 1;
  if (!ok) console.error("the page is not as the study says (see above)");
} catch (e) {
  console.error(e.message);
} finally {
  if (browser) await browser.close();
  proc.kill("SIGTERM");
  await new Promise(r => { proc.once("exit", r); setTimeout(r, 5000); });
  rmSync(dataDir, { recursive: true, force: true });
}
process.exit(code);
