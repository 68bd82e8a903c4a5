// The served OpenAPI document passes an industry linter (Redocly CLI's recommended ruleset,
// pinned in package.json) with no error: every $ref resolves inside the document, every operation
// declares its security and its 4XX answers. The one warning allowed is the missing licence,
// which is the owners' decision, not the API's.
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { existsSync, mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { startServer } from "./harness.mjs";

const redocly = new URL("./node_modules/.bin/redocly", import.meta.url).pathname;

test("the served OpenAPI document lints clean", { skip: !existsSync(redocly) && "redocly missing (run deploy/install_deps.sh)" }, async () => {
  const server = await startServer({ workers: 0 });
  const dir = mkdtempSync(join(tmpdir(), "sowsim-openapi-"));
  try {
    const doc = await (await fetch(`${server.url}/v1/openapi.json`)).text();
    const file = join(dir, "openapi.json");
    writeFileSync(file, doc);
    const run = spawnSync(redocly, ["lint", file, "--format=json"], { encoding: "utf8", timeout: 120000 });
    const report = JSON.parse(run.stdout);
    const errors = report.problems.filter(p => p.severity === "error");
    const warnings = report.problems.filter(p => p.severity === "warn" && p.ruleId !== "info-license");
    assert.deepEqual(errors.map(p => `${p.ruleId}: ${p.message}`), [], "lint errors");
    assert.deepEqual(warnings.map(p => `${p.ruleId}: ${p.message}`), [], "lint warnings");
    assert.ok(Object.keys(JSON.parse(doc).paths).length >= 30, "the document lists the routes");
  } finally {
    rmSync(dir, { recursive: true, force: true });
    await server.stop();
  }
});
