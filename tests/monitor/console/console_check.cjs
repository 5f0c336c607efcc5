// The console in a real browser: playwright-core drives Debian's headless chromium to the page
// lunar-monitor serves, while a bench run flies.
//   node console_check.cjs URL SCREENSHOT.png OUT.json
// URL is the console's, with #token=... . Checks, in order: the page connects; its plots get
// points and redraw; the phase changes from COAST to BRAKING (the short scenario's ignition at
// 10 s); abort asks for confirmation, "no" sends nothing, "yes" sends it and the reply says
// accepted; guidance's phase becomes ABORT; no error on the page. Saves a screenshot at the end.
"use strict";
const fs = require("fs");
const { chromium } = require("playwright-core");

function die(msg) {
  console.error(`console_check: ${msg}`);
  process.exit(1);
}

async function main(url, screenshot, outFile) {
  const browser = await chromium.launch({
    executablePath: process.env.LUNAR_CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: [
      "--no-sandbox", // as root in CI
      // Loopback only: no name resolves but 127.0.0.1, no background traffic of the browser.
      "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-domain-reliability",
      "--disable-sync",
      "--no-first-run",
      "--no-pings",
    ],
  });
  const out = { errors: [], requests: [], phases: [], counts: null, points: null };
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    page.on("pageerror", (e) => out.errors.push(`pageerror: ${e.stack || e.message}`));
    page.on("console", (m) => {
      if (m.type() === "error") out.errors.push(`console: ${m.text()}`);
    });
    page.on("request", (r) => out.requests.push(r.url()));
    await page.goto(url, { waitUntil: "load", timeout: 30000 });
    await page.waitForFunction(() => document.querySelector("#connection")?.textContent === "connected", null,
      { timeout: 30000 });
    // The plots update: points come and they are redrawn.
    await page.waitForFunction(() => {
      const c = window.lunarConsole;
      return c && c.points["plot-alt-downrange"] > 5 && c.points["plot-speed"] > 5 && c.redraws > 2;
    }, null, { timeout: 60000 });
    const first = await page.evaluate(() => ({ ...window.lunarConsole.points }));
    const phaseNow = async () => (await page.textContent("#phase")).trim();
    out.phases.push(await phaseNow());
    await page.waitForFunction(() => document.querySelector("#phase").textContent.trim() === "BRAKING", null,
      { timeout: 60000 });
    out.phases.push(await phaseNow());
    const later = await page.evaluate(() => ({ ...window.lunarConsole.points }));
    if (!(later["plot-alt-downrange"] > first["plot-alt-downrange"])) {
      die(`the altitude plot did not grow: ${JSON.stringify(first)} -> ${JSON.stringify(later)}`);
    }
    // Abort asks first: "no" sends nothing.
    await page.click("#btn-abort");
    await page.waitForSelector("#confirm-abort", { state: "visible", timeout: 5000 });
    await page.click("#confirm-abort-no");
    await page.waitForSelector("#confirm-abort", { state: "hidden", timeout: 5000 });
    const before = (await page.textContent("#command-status")).trim();
    await page.waitForTimeout(500);
    if ((await phaseNow()) === "ABORT") die("the phase is ABORT after the operator said no");
    // "yes" sends it, the reply says accepted, guidance enters its abort phase.
    await page.click("#btn-abort");
    await page.waitForSelector("#confirm-abort", { state: "visible", timeout: 5000 });
    await page.click("#confirm-abort-yes");
    await page.waitForFunction((b) => {
      const t = document.querySelector("#command-status").textContent;
      return t !== b && /accepted/.test(t);
    }, before, { timeout: 20000 });
    out.commandStatus = (await page.textContent("#command-status")).trim();
    await page.waitForFunction(() => document.querySelector("#phase").textContent.trim() === "ABORT", null,
      { timeout: 30000 });
    out.phases.push(await phaseNow());
    await page.waitForTimeout(1000); // a second of the abort in the plots
    out.counts = await page.evaluate(() => ({ ...window.lunarConsole.counts }));
    out.points = await page.evaluate(() => ({ ...window.lunarConsole.points }));
    out.messages = (await page.textContent("#messages")).slice(0, 2000);
    await page.screenshot({ path: screenshot });
    const foreign = out.requests.filter((u) => !/^(http|ws):\/\/127\.0\.0\.1:\d+\//.test(u) && !u.startsWith("data:"));
    if (foreign.length) die(`the page asked for something not on 127.0.0.1: ${foreign.slice(0, 5).join(", ")}`);
    if (out.errors.length) die(`errors on the page: ${out.errors.slice(0, 5).join(" | ")}`);
  } finally {
    fs.writeFileSync(outFile, JSON.stringify(out, null, 1));
    await browser.close();
  }
  console.log(JSON.stringify({ phases: out.phases, commandStatus: out.commandStatus, points: out.points }));
}

const [url, screenshot, outFile] = process.argv.slice(2);
if (!outFile) die("usage: console_check.cjs URL SCREENSHOT.png OUT.json");
main(url, screenshot, outFile).catch((e) => die(e.stack || String(e)));
