// The console page in a real browser: Debian's Chromium driven by playwright-core opens the
// console of console_peer_server (the fixture mission, paced 1x against the wall clock), sees the
// active state change, presses Takeoff and then Abort, and sees the transitions and the safe state
// in the page and in the run's trace. Keeps a screenshot as the test's artifact.
//
//   node browser_test.mjs PATH/TO/console_peer_server SCREENSHOT.png [CHROMIUM=/usr/bin/chromium]
import { spawn } from "node:child_process";
import assert from "node:assert/strict";
import { chromium } from "playwright-core";

const [serverPath, screenshotPath, browserPath = "/usr/bin/chromium"] = process.argv.slice(2);
if (!serverPath || !screenshotPath) {
  console.error("usage: node browser_test.mjs PATH/TO/console_peer_server SCREENSHOT.png [CHROMIUM]");
  process.exit(2);
}
const MISSION_SECONDS = 20;  // the server exits after this much mission time (1x: wall seconds)
const server = spawn(serverPath, ["--seconds", String(MISSION_SECONDS), "--factor", "1"],
  { stdio: ["ignore", "pipe", "inherit"] });
let output = "";
server.stdout.on("data", (chunk) => { output += chunk; });
const exited = new Promise((resolve) => server.on("exit", resolve));
let browser = null;
const killTimer = setTimeout(() => fail(new Error("no verdict within 90 s")), 90000);

async function fail(error) {
  console.error(`FAIL: ${error.stack ?? error}`);
  server.kill();
  if (browser) await browser.close().catch(() => {});
  process.exit(1);
}

try {
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error("the server printed no URL")), 15000);
    const poll = setInterval(() => {
      const match = /console: (\S+)/.exec(output);
      if (match) { clearInterval(poll); clearTimeout(timer); resolve(match[1]); }
    }, 20);
  });
  browser = await chromium.launch({ executablePath: browserPath, args: ["--no-sandbox"] });
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(String(error)));
  const requests = [];
  page.on("request", (request) => requests.push(request.url()));
  await page.goto(url);

  const state = page.locator("#active-state");
  const wait = { timeout: 15000 };
  await page.waitForSelector('#active-state[data-state="Landed"]', wait);
  await page.waitForSelector("#machine svg g.node.active", wait);  // the machine, lit
  await page.waitForSelector('form[data-event="Abort"] button', wait);
  await page.waitForSelector('form[data-event="ManualOverride"] button', wait);
  assert.equal(await page.locator('form[data-event="PositionGoal"] input').count(), 2);

  await page.click('form[data-event="Takeoff"] button');
  await page.waitForSelector('#active-state[data-state="TakingOff"]', wait);
  // The machine moves on its own: TakingOff times out into Hovering after 2 s of mission time.
  await page.waitForSelector('#active-state[data-state="Hovering"]', wait);
  await page.waitForFunction(() => window.sortieConsole.received["/sortie/pose"] > 20, null, wait);
  await page.click('form[data-event="Abort"] button');
  await page.waitForSelector('#active-state[data-state="Landed"][data-safe="true"]', wait);
  const transitions = await page.locator("#transitions").innerText();
  assert.match(transitions, /Landed --Takeoff--> TakingOff/);
  assert.match(transitions, /TakingOff --Done--> Hovering/);
  assert.match(transitions, /Hovering --Abort--> Landed/);
  assert.equal(await page.locator("#machine g.node.active title").textContent(), "Landed");
  assert.ok(await page.locator("#machine g.edge.recent").count() >= 1);
  assert.match(await page.locator("#trace").innerText(), /Hovering --Abort--> Landed/);
  await page.screenshot({ path: screenshotPath, fullPage: true });
  // Everything came from the console itself: nothing fetched from elsewhere.
  const origin = new URL(url).origin;
  assert.deepEqual(requests.filter((r) => !r.startsWith(origin) && !r.startsWith("data:")), []);
  assert.deepEqual(errors, []);
  await browser.close();
  browser = null;

  // The run's own trace (printed when it ends) has the operator's Takeoff and Abort.
  const code = await exited;
  assert.equal(code, 0);
  const trace = output.split("\n").filter((l) => l.startsWith("trace: "));
  assert.ok(trace.some((l) => /fired .*Landed --Takeoff--> TakingOff/.test(l)), trace.join("\n"));
  assert.ok(trace.some((l) => /fired .*Hovering --Abort--> Landed/.test(l)), trace.join("\n"));
  console.log(`screenshot: ${screenshotPath}`);
  console.log("1 passed, 0 failed");
  clearTimeout(killTimer);
  process.exit(0);
} catch (error) {
  await fail(error);
}
