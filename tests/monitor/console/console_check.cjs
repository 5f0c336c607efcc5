// The console in a real browser: playwright-core drives Debian's headless chromium to the page
// lunar-monitor serves, while a bench run flies.
//   node console_check.cjs URL_FILE SCREENSHOT.png OUT.json
// URL_FILE is where the test writes the console's URL (with #token=...) once the bench prints it:
// the browser starts first, beside the bench, so the page opens before the ignition. Checks, in
// order: the page connects; its plots get
// points and redraw; the phase changes from COAST to BRAKING (the short scenario's ignition, at
// 20 s in the test); the reference trajectory planned at BRAKING entry is drawn, starting within 2 km
// of the flown path; abort asks for confirmation, "no" sends nothing, "yes" sends it and the reply
// says accepted; guidance's phase becomes ABORT; the stream's latency (plant -> page) was measured
// from the monitor's probes; no error on the page. Saves a screenshot at the end.
"use strict";
const fs = require("fs");
const { chromium } = require("playwright-core");

function die(msg) {
  console.error(`console_check: ${msg}`);
  process.exit(1);
}
/** A failed check inside the browser session: thrown, so the session's record is written (with the
 *  page's errors so far) and the browser closed before the exit. */
class CheckFailed extends Error {}
function fail(msg) {
  throw new CheckFailed(msg);
}

/** The URL the test writes into urlFile (up to 120 s). */
async function urlFrom(urlFile) {
  for (let i = 0; i < 1200; i++) {
    if (fs.existsSync(urlFile)) {
      const url = fs.readFileSync(urlFile, "utf8").trim();
      if (url.length > 0) return url; // the test writes it whole (a rename)
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  die(`no URL in ${urlFile} after 120 s`);
}

async function main(urlFile, screenshot, outFile) {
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
  let failed = null;
  let page = null;
  try {
    page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    page.on("pageerror", (e) => out.errors.push(`pageerror: ${e.stack || e.message}`));
    page.on("console", (m) => {
      if (m.type() === "error") out.errors.push(`console: ${m.text()}`);
    });
    page.on("request", (r) => out.requests.push(r.url()));
    const url = await urlFrom(urlFile);
    await page.goto(url, { waitUntil: "load", timeout: 30000 });
    await page.waitForFunction(() => document.querySelector("#connection")?.textContent === "connected", null,
      { timeout: 30000 });
    const phaseNow = async () => (await page.textContent("#phase")).trim();
    out.phases.push(await phaseNow()); // at the connection
    // The plots update: points come and they are redrawn.
    await page.waitForFunction(() => {
      const c = window.lunarConsole;
      return c && c.points["plot-alt-downrange"] > 5 && c.points["plot-speed"] > 5 && c.redraws > 2;
    }, null, { timeout: 60000 });
    const first = await page.evaluate(() => ({ ...window.lunarConsole.points }));
    // The phase changes from COAST to BRAKING: the page's own log of the transition (a loaded page
    // may take seconds between two looks at #phase).
    await page.waitForFunction(() => /phase COAST → BRAKING/.test(document.querySelector("#messages").textContent),
      null, { timeout: 60000 }).catch(() => fail(`no COAST → BRAKING in the page's messages (phase at the ` +
        `connection: ${out.phases[0]}; the page must open before the ignition)`));
    out.phases.push(await phaseNow());
    // The reference trajectory, planned by the monitor at BRAKING entry, is drawn from where the
    // flown path entered BRAKING.
    await page.waitForFunction(() => (window.lunarConsole.reference?.points ?? 0) > 20, null, { timeout: 20000 })
      .catch(async () => fail(`no reference trajectory drawn: ${JSON.stringify(await page.evaluate(() => window.lunarConsole.reference))}`));
    out.reference = await page.evaluate(() => ({ ...window.lunarConsole.reference }));
    if (!out.reference.ok || !(out.reference.startToTruthKm < 2)) fail(`reference trajectory: ${JSON.stringify(out.reference)}`);
    // the plots go on growing (polled: the phase may change within a tick of the first look)
    await page.waitForFunction((n) => window.lunarConsole.points["plot-alt-downrange"] > n,
      first["plot-alt-downrange"], { timeout: 20000 }).catch(async () => {
      const later = await page.evaluate(() => ({ ...window.lunarConsole.points }));
      fail(`the altitude plot did not grow in 20 s: ${JSON.stringify(first)} -> ${JSON.stringify(later)}`);
    });
    // Abort asks first: "no" sends nothing.
    await page.click("#btn-abort");
    await page.waitForSelector("#confirm-abort", { state: "visible", timeout: 20000 });
    await page.click("#confirm-abort-no");
    await page.waitForSelector("#confirm-abort", { state: "hidden", timeout: 20000 });
    const before = (await page.textContent("#command-status")).trim();
    await page.waitForTimeout(500);
    if ((await phaseNow()) === "ABORT") fail("the phase is ABORT after the operator said no");
    // "yes" sends it, the reply says accepted, guidance enters its abort phase.
    await page.click("#btn-abort");
    await page.waitForSelector("#confirm-abort", { state: "visible", timeout: 20000 });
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
    // The stream's latency, plant -> this page, from the monitor's probes.
    out.latency = await page.evaluate(() => ({ total: window.lunarConsole.latency, parts: window.lunarConsole.latencyParts }));
    const lt = out.latency.total;
    if (!lt || !(lt.n > 0) || !(lt.p50 > 0) || !Number.isFinite(lt.max) || !(out.latency.parts.dds.p50 >= 0)) {
      fail(`no latency measured from the probes: ${JSON.stringify(out.latency)}`);
    }
    out.messages = (await page.textContent("#messages")).slice(0, 2000);
    await page.screenshot({ path: screenshot });
    const foreign = out.requests.filter((u) => !/^(http|ws):\/\/127\.0\.0\.1:\d+\//.test(u) && !u.startsWith("data:"));
    if (foreign.length) fail(`the page asked for something not on 127.0.0.1: ${foreign.slice(0, 5).join(", ")}`);
    if (out.errors.length) fail(`errors on the page: ${out.errors.slice(0, 5).join(" | ")}`);
  } catch (e) {
    failed = e instanceof CheckFailed ? e.message : String(e.stack || e); // a wait that timed out, too
    if (page) out.messages = ((await page.textContent("#messages").catch(() => "")) || "").slice(0, 2000);
  } finally {
    fs.writeFileSync(outFile, JSON.stringify(out, null, 1));
    await browser.close();
  }
  if (failed) {
    const errs = out.errors.length ? ` | errors on the page: ${out.errors.slice(0, 5).join(" | ")}` : "";
    die(`${failed}${errs} | page messages: ${(out.messages || "").slice(0, 600)}`);
  }
  console.log(JSON.stringify({ phases: out.phases, commandStatus: out.commandStatus, points: out.points,
    reference: out.reference, latency: out.latency }));
}

const [urlFile, screenshot, outFile] = process.argv.slice(2);
if (!outFile) die("usage: console_check.cjs URL_FILE SCREENSHOT.png OUT.json");
main(urlFile, screenshot, outFile).catch((e) => die(e.stack || String(e)));
