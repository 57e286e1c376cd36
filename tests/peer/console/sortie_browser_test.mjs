// The console of a real `sortie run --monitor 0 --realtime 4` of missions/pick_place.mission in
// Debian's Chromium (playwright-core): see the active state change, press Takeoff and then
// Abort, see the transitions and the safe state in the page, then in the trial database the run
// writes. Keeps a screenshot as the test's artifact.
//
//   node sortie_browser_test.mjs SORTIE SOURCE_DIR WORK_DIR [CHROMIUM=/usr/bin/chromium]
import { spawn, execFileSync } from "node:child_process";
import { mkdirSync, rmSync } from "node:fs";
import assert from "node:assert/strict";
import path from "node:path";
import { chromium } from "playwright-core";

const [sortie, sourceDir, workDir, browserPath = "/usr/bin/chromium"] = process.argv.slice(2);
if (!sortie || !sourceDir || !workDir) {
  console.error("usage: node sortie_browser_test.mjs SORTIE SOURCE_DIR WORK_DIR [CHROMIUM]");
  process.exit(2);
}
mkdirSync(workDir, { recursive: true });
const db = path.join(workDir, "console_browser.db");
const screenshot = path.join(workDir, "sortie_console.png");
rmSync(db, { force: true });
const run = spawn(sortie, ["run", path.join(sourceDir, "missions/pick_place.mission"), "--monitor", "0",
  "--realtime", "4", "--db", db, "--max-time", "120", "--seed", "1"], { stdio: ["ignore", "pipe", "inherit"] });
let output = "";
run.stdout.on("data", (chunk) => { output += chunk; });
const exited = new Promise((resolve) => run.on("exit", resolve));
let browser = null;
const killTimer = setTimeout(() => fail(new Error("no verdict within 150 s")), 150000);

async function fail(error) {
  console.error(`FAIL: ${error.stack ?? error}\n--- sortie run's output:\n${output}`);
  run.kill();
  if (browser) await browser.close().catch(() => {});
  process.exit(1);
}

try {
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error("sortie run printed no console URL")), 30000);
    const poll = setInterval(() => {
      const match = /console: (\S+)/.exec(output);
      if (match) { clearInterval(poll); clearTimeout(timer); resolve(match[1]); }
    }, 20);
  });
  browser = await chromium.launch({ executablePath: browserPath, args: ["--no-sandbox"] });
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(String(error)));
  await page.goto(url);
  const wait = { timeout: 30000 };
  await page.waitForSelector('#active-state[data-state="Landed"]', wait);
  await page.waitForSelector("#machine svg g.node.active", wait);
  for (const event of ["Takeoff", "Abort", "ManualOverride", "StartPicking"]) {
    await page.waitForSelector(`form[data-event="${event}"] button`, wait);
  }
  await page.click('form[data-event="Takeoff"] button');
  // TakingOff lasts about 0.75 s of mission time (under 0.2 s of wall time at --realtime 4): on a
  // loaded machine the page may never paint it as the active state, so the transition it received
  // is what is checked, not a momentary display.
  await page.waitForFunction(() => window.sortieConsole.transitions.some(
    (t) => t.event === "Takeoff" && t.to === "TakingOff"), null, wait);
  // The machine moves on its own: the altitude is reached and TakingOff completes into Hovering.
  await page.waitForSelector('#active-state[data-state="Hovering"]', wait);
  await page.click('form[data-event="Abort"] button');
  await page.waitForFunction(() => window.sortieConsole.transitions.some(
    (t) => t.event === "Abort" && t.to === "Hovering"), null, wait);
  await page.waitForSelector('#active-state[data-state="Hovering"][data-safe="true"]', wait);
  const transitions = await page.locator("#transitions").innerText();
  assert.match(transitions, /Landed --Takeoff--> TakingOff/);
  assert.match(transitions, /TakingOff --Completed--> Hovering/);
  assert.match(transitions, /Hovering --Abort--> Hovering/);
  await page.waitForFunction(() => (window.sortieConsole.received["/sortie/health"] ?? 0) > 0, null, wait);
  await page.screenshot({ path: screenshot, fullPage: true });
  assert.deepEqual(errors, []);
  await browser.close();
  browser = null;

  // The trial rests in the safe state and ends; the database has the operator's events.
  await exited;
  const rows = execFileSync("sqlite3", [db,
    "SELECT from_state || ' --' || event || '--> ' || to_state FROM transitions " +
    "WHERE kind = 'fired' AND event IN ('Takeoff', 'Abort') ORDER BY sequence"]).toString().trim().split("\n");
  assert.deepEqual(rows, ["Landed --Takeoff--> TakingOff", "Hovering --Abort--> Hovering"]);
  console.log(`screenshot: ${screenshot}`);
  console.log("1 passed, 0 failed");
  clearTimeout(killTimer);
  process.exit(0);
} catch (error) {
  await fail(error);
}
