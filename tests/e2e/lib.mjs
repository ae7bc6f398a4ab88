// Shared helpers of the browser end-to-end tests: start the real server (`tava serve`) on a free port with a
// small test study, launch Debian's headless Chromium through playwright-core, and drive the participant
// testbed screen by screen (the driver recognises the screen it is on, so it also works after a reload).
import { spawn } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import net from "node:net";
import { chromium } from "playwright-core";
import { before, after, test } from "node:test";
import assert from "node:assert/strict";
import { answerQuestionnaire } from "./questionnaire-driver.mjs";

const here = dirname(fileURLToPath(import.meta.url));
export const REPO = resolve(here, "..", "..");
export const WEB = process.env.TAVA_WEB || join(REPO, "web");
export const TAVA = process.env.TAVA_BIN || join(REPO, "build", "apps", "tava", "tava");
export const CHROMIUM = process.env.TAVA_CHROMIUM || "/usr/bin/chromium";
export const SHOTS = process.env.TAVA_SHOTS || ""; // a folder: screenshots of every screen go there

export function freePort() {
  return new Promise((ok, fail) => {
    const s = net.createServer();
    s.on("error", fail);
    s.listen(0, "127.0.0.1", () => {
      const { port } = s.address();
      s.close(() => ok(port));
    });
  });
}

export const COMPLETION_URL = "https://example.org/tava-e2e-complete?cc=E2E";

/**
 * A small test study: preset exp2 with 3 sites per mission, a completion URL and known comprehension questions;
 * `testbed`: more lines of its [testbed] table (e.g. `devices = "desktop"`).
 */
/** The test study's armored-robot deployment wait (s): short, but long enough to be measured by the tests. */
export const DEPLOY_WAIT_S = 1.5;

export function writeStudy(dir, sites = 3, testbed = "", deployWaitS = DEPLOY_WAIT_S) {
  const f = join(dir, "e2e-study.toml");
  writeFileSync(
    f,
    `base = "exp2"
name = "e2e"
description = "browser end-to-end test study"
sites = ${sites}

[layout]
seeds = [11, 12, 13]

[testbed]
completion_url = "${COMPLETION_URL}"
deploy_wait_s = ${deployWaitS}
search_wait_s = 0.2
${testbed}

[[testbed.comprehension]]
id = "scan"
question = "What does the drone's scan tell you?"
options = ["The chance that a threat is at the site", "Where the next site is", "How much health you have"]
answer = "The chance that a threat is at the site"

[[testbed.comprehension]]
id = "choice"
question = "Who makes the final choice at each site?"
options = ["The intelligent agent", "I do", "The drone"]
answer = "I do"
`
  );
  return f;
}

/**
 * examples/studies/drone-battery.toml (three objectives, three actions) as it is, with `sites` sites per mission and
 * each action's wait_s divided by `slower` (the tests' runs take seconds, not minutes).
 */
export function droneBatteryStudy({ sites = 3, slower = 10 } = {}) {
  return readFileSync(join(REPO, "examples", "studies", "drone-battery.toml"), "utf8")
    .replace(/^description = .*$/m, (line) => `${line}\nsites = ${sites}`)
    .replace(/^wait_s = ([0-9.]+)$/gm, (_, s) => `wait_s = ${+s / slower}`);
}

async function waitHttp(url, ms, proc) {
  const t0 = Date.now();
  for (;;) {
    if (proc && proc.exitCode != null) throw new Error(`server exited with code ${proc.exitCode}`);
    try {
      const r = await fetch(url);
      if (r.status < 500) return;
    } catch (e) {
      /* not up yet */
    }
    if (Date.now() - t0 > ms) throw new Error(`server did not answer ${url} within ${ms} ms`);
    await new Promise((r) => setTimeout(r, 100));
  }
}

/**
 * Starts `tava serve --study S --db D --port P --web W --admin-token T` and resolves when it answers: S is the test
 * study of writeStudy, or `toml` (a study file's text) whose name is `study`.
 * Returns {base, study, adminToken, stop(), log()}.
 */
export async function startServer({ sites = 3, testbed = "", toml = null, study = "e2e", deployWaitS = DEPLOY_WAIT_S } = {}) {
  if (!existsSync(TAVA)) throw new Error(`tava binary not found at ${TAVA} (set TAVA_BIN)`);
  const dir = mkdtempSync(join(tmpdir(), "tava-e2e-"));
  let studyFile;
  if (toml != null) writeFileSync((studyFile = join(dir, "study.toml")), toml);
  else studyFile = writeStudy(dir, sites, testbed, deployWaitS);
  const port = await freePort();
  const adminToken = "e2e" + "0123456789abcdef".repeat(2);
  const args = ["serve", "--study", studyFile, "--db", join(dir, "tava.db"), "--port", String(port), "--web", WEB, "--admin-token", adminToken];
  const proc = spawn(TAVA, args, { stdio: ["ignore", "pipe", "pipe"] });
  let out = "";
  proc.stdout.on("data", (d) => (out += d));
  proc.stderr.on("data", (d) => (out += d));
  const base = `http://127.0.0.1:${port}`;
  try {
    await waitHttp(`${base}/admin`, 15000, proc);
  } catch (e) {
    proc.kill("SIGTERM");
    throw new Error(`${e.message}\n${TAVA} ${args.join(" ")}\n${out}`);
  }
  return {
    base,
    study,
    adminToken,
    dir,
    log: () => out,
    async stop() {
      if (proc.exitCode == null) {
        proc.kill("SIGTERM");
        await new Promise((r) => {
          const t = setTimeout(() => {
            proc.kill("SIGKILL");
            r();
          }, 3000);
          proc.on("exit", () => {
            clearTimeout(t);
            r();
          });
        });
      }
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

// playwright's launch() gives Chromium a fresh, empty temporary profile (--user-data-dir) of its own.
export async function launch() {
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
  return browser;
}

let shotNo = 0;
const shotCount = {};
export async function shot(page, name, { max = 2 } = {}) {
  if (!SHOTS) return;
  shotCount[name] = (shotCount[name] || 0) + 1;
  if (shotCount[name] > max) return;
  shotNo++;
  await page.screenshot({ path: join(SHOTS, `${String(shotNo).padStart(2, "0")}-${name}.png`), fullPage: true });
}

/** Which screen is the participant page showing? */
export async function screen(page) {
  return page.evaluate(() => {
    const q = (s) => document.querySelector(s);
    if (q(".site-screen.sending")) return "busy"; // the trust report is being stored
    if (q(".trust-next")) return "trust";
    if (q(".outcome-next")) return "outcome";
    if (q(".choice-btn:not([disabled])")) return "choice";
    if (q(".site-screen")) return "busy";
    if (q("#jspsych-instructions-next")) return "instructions";
    if (q("#jspsych-survey-multi-choice_form")) return "comprehension";
    if (q(".pref-alloc")) return "allocation"; // the preference of more than two objectives
    if (q(".q-form")) return `q-${q(".q-form").dataset.questionnaire}`; // a questionnaire of the study file
    if (q("#jspsych-html-slider-response-response")) return "slider";
    const card = q("[data-screen]");
    if (card) return card.dataset.screen;
    return "loading";
  });
}

const COMPREHENSION = {
  "What does the drone's percentage tell you?": "The chance that there is a threat inside the site",
  "What happens when you use the armored robot?": "I lose no health, but it takes extra time",
  "Who makes the final choice at each site?": "I do",
  // the server's default [testbed] questions
  "What does the drone's scan tell you?": "The chance that a threat is at the site",
  "What does the armored robot do?": "It protects you from a threat but takes extra time",
  "When do you report your trust in the agent?": "After every site",
  // examples/studies/drone-battery.toml, drone.toml
  "Which ways into a site use the battery?": "The drone and the armored robot",
  "What does sending the drone in first do?": "It takes a little time and lessens the harm of a threat",
};

/** Does one action on the current screen; returns the screen name it acted on. */
export async function act(page, opts = {}) {
  try {
    return await actOnce(page, opts);
  } catch (e) {
    // the screen changed under the driver (e.g. a slow server answered meanwhile): look again
    if (e && e.name === "TimeoutError") return "retry";
    throw e;
  }
}

async function actOnce(page, opts) {
  page.setDefaultTimeout(10000);
  const s = await screen(page);
  if (opts.expect && s !== opts.expect) return "retry";
  const shots = opts.shots !== false;
  const sh = async (n) => shots && shot(page, n);
  switch (s) {
    case "consent":
      await sh("consent");
      await page.getByRole("button", { name: "I agree to take part" }).click();
      break;
    case "instructions":
      await sh("instructions");
      await page.click("#jspsych-instructions-next");
      break;
    case "practice_intro":
      await sh("practice-intro");
      await page.getByRole("button", { name: "Start the practice" }).click();
      break;
    case "comprehension": {
      await sh("comprehension");
      const texts = await page.$$eval(".jspsych-survey-multi-choice-question", (qs) =>
        qs.map((q) => q.querySelector("p.jspsych-survey-multi-choice-text").innerText.replace(/\*\s*$/, "").trim())
      );
      for (let k = 0; k < texts.length; k++) {
        const want = COMPREHENSION[texts[k]] || "";
        const q = page.locator(".jspsych-survey-multi-choice-question").nth(k);
        await q.getByLabel(want, { exact: true }).check();
      }
      await page.click("#jspsych-survey-multi-choice-next");
      break;
    }
    case "slider": {
      await sh("slider");
      const r = page.locator("#jspsych-html-slider-response-response");
      await r.focus();
      await page.keyboard.press(opts.sliderKey || "ArrowRight");
      await page.click("#jspsych-html-slider-response-next");
      break;
    }
    case "allocation": {
      // opts.allocation: the points per objective, in the task's order (default: 100 shared as evenly as whole
      // points allow)
      await sh("allocation");
      const inputs = page.locator(".pref-alloc input");
      const n = await inputs.count();
      const points = opts.allocation || Array.from({ length: n }, (_, k) => Math.floor(100 / n) + (k < 100 % n ? 1 : 0));
      for (let k = 0; k < n; k++) await inputs.nth(k).fill(String(points[k]));
      await page.click("#jspsych-survey-html-form-next");
      break;
    }
    case "choice":
      await sh("site-choice");
      // opts.action(page): the index of the action to choose (the button's data-action); else the paper's two
      if (opts.action) await page.locator(`.choice-btn[data-action="${await opts.action(page)}"]`).click();
      else await page.locator(".choice-btn").nth(opts.choice === 0 ? 1 : 0).click();
      break;
    case "mission_end":
      await sh("mission-end");
      await page.getByRole("button", { name: "Continue to the questions" }).click();
      break;
    case "outcome":
      await sh("site-outcome");
      await page.click(".outcome-next");
      break;
    case "trust": {
      await sh("site-trust");
      await page.focus("#trust-range");
      await page.keyboard.press("ArrowRight");
      await page.click(".trust-next");
      break;
    }
    default:
      if (s.startsWith("q-")) {
        await sh(s);
        (opts.answered || []).push(await answerQuestionnaire(page));
        break;
      }
      await page.waitForTimeout(100);
      return s;
  }
  await page.waitForTimeout(60);
  return s;
}

/** Acts until `until(screenName, page)` is true or the debrief is shown. */
export async function driveUntil(page, until, { timeoutMs = 240000, ...opts } = {}) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const s = await screen(page);
    if (await until(s, page)) return s;
    if (s === "debrief" || s === "declined") return s;
    // Act only on the screen `until` has just seen: if it changed meanwhile, look again first.
    await act(page, { ...opts, expect: s });
  }
  throw new Error(`driver: still not there after ${timeoutMs} ms (screen ${await screen(page)})`);
}

/** RFC 4180 CSV (quoted fields with commas, quotes and newlines) → rows as objects keyed by the header. */
export function parseCsv(text) {
  const rows = [];
  let row = [], field = "", quoted = false;
  for (let k = 0; k < text.length; k++) {
    const c = text[k];
    if (quoted) {
      if (c === '"' && text[k + 1] === '"') (field += '"'), k++;
      else if (c === '"') quoted = false;
      else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ",") row.push(field), (field = "");
    else if (c === "\n") row.push(field), rows.push(row), (row = []), (field = "");
    else if (c !== "\r") field += c;
  }
  if (field || row.length) row.push(field), rows.push(row);
  const header = rows.shift() || [];
  return rows.map((r) => Object.fromEntries(header.map((h, k) => [h, r[k]])));
}

/** One of the server's CSV exports (GET /api/admin/export/<file>, e.g. "missions.csv"), parsed. */
export async function exportCsv(server, file) {
  const r = await fetch(`${server.base}/api/admin/export/${file}`, { headers: { Authorization: `Bearer ${server.adminToken}` } });
  if (r.status !== 200) throw new Error(`${file}: HTTP ${r.status}`);
  return parseCsv(await r.text());
}

/** Opens the dashboard signed in, the way a script does: the admin token (owner rights, Authorization: Bearer)
 *  makes a one-time login link (POST /api/admin/login-link), the page opens it (its code becomes the session
 *  cookie, 303 to /admin); returns the page once the dashboard shows. */
export async function openAdmin(page, server) {
  const r = await fetch(`${server.base}/api/admin/login-link`, { method: "POST", headers: { Authorization: `Bearer ${server.adminToken}`, "Content-Type": "application/json" }, body: "{}" });
  if (r.status !== 201) throw new Error(`login link: HTTP ${r.status}`);
  const { path } = await r.json();
  await page.goto(`${server.base}${path}`);
  await page.waitForSelector("#dash:not([hidden])");
  return page;
}

/** The server's events.csv, parsed. */
export const eventsCsv = (server) => exportCsv(server, "events.csv");

/** Makes the page's tab hidden for `ms`, then visible again (the visibilitychange events a tab switch fires). */
export async function hideTab(page, ms) {
  const set = (state) =>
    page.evaluate((st) => {
      Object.defineProperty(document, "visibilityState", { value: st, configurable: true });
      Object.defineProperty(document, "hidden", { value: st === "hidden", configurable: true });
      document.dispatchEvent(new Event("visibilitychange"));
    }, state);
  await set("hidden");
  await new Promise((r) => setTimeout(r, ms));
  await set("visible");
}

export async function participantState(page) {
  return page.evaluate(() => (window.tavaState ? window.tavaState() : null));
}

// Registers the hooks every browser test file needs: one real `tava serve` on a fresh test study and one
// Chromium, started before the file's tests and stopped after them. Use `env.server` and `env.browser`.
export function serverAndBrowser({ sites = 3, testbed = "", deployWaitS = DEPLOY_WAIT_S } = {}) {
  const env = { server: undefined, browser: undefined };
  before(async () => {
    env.server = await startServer({ sites, testbed, deployWaitS });
    env.browser = await launch();
  });
  after(async () => {
    if (env.browser) await env.browser.close();
    if (env.server) await env.server.stop();
  });
  return env;
}


// The viewports the pages are checked at: a desktop, and phones (touch, a phone's user agent).
export const DESKTOP = { viewport: { width: 1280, height: 800 } };
const PHONE_UA =
  "Mozilla/5.0 (Linux; Android 14; Pixel 8) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/126.0.0.0 Mobile Safari/537.36";
export const PHONE = { viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true, userAgent: PHONE_UA };
export const SMALL_PHONE = { ...PHONE, viewport: { width: 360, height: 740 } };

/**
 * How far the page reaches beyond the screen sideways (0: nothing scrolls sideways): the document, and the
 * jsPsych display element (it scrolls by itself). Elements that scroll in their own box (.table-wrap) do not count.
 */
export async function sideOverflow(page) {
  return page.evaluate(() => {
    // the layout viewport too: a mobile browser may zoom out to fit what overflows (innerWidth then grows)
    const doc = document.documentElement.scrollWidth - Math.min(window.innerWidth, document.documentElement.clientWidth);
    const root = document.querySelector(".jspsych-display-element");
    const own = root ? root.scrollWidth - root.clientWidth : 0;
    return Math.max(0, doc, own);
  });
}

/** On the trust screen: moves the slider one step and returns the Continue button's box before and after. */
export async function trustContinueBoxes(page) {
  const box = () => page.locator(".trust-next").boundingBox();
  const before = await box();
  await page.focus("#trust-range");
  await page.keyboard.press("ArrowRight");
  await page.waitForFunction(() => !document.querySelector(".trust-next").disabled);
  return { before, after: await box() };
}

/**
 * axe-core (@axe-core/playwright) on the page as it is now: WCAG 2.0/2.1 A and AA and the best practices. Returns
 * the violations as "rule: target …" lines (empty: none).
 */
export async function axeViolations(page) {
  const { AxeBuilder } = await import("@axe-core/playwright");
  const r = await new AxeBuilder({ page }).withTags(["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "best-practice"]).analyze();
  return r.violations.map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(" ")).join(", ")}`);
}

/**
 * The tap targets of the screen smaller than 44 × 44 px (WCAG 2.5.5), as "what: w×h" lines (empty: none): every
 * visible button, link outside running text, select, text field and slider, and for a radio button or checkbox the
 * label that holds it (the label is what a finger taps). The take-over overlay counts when it is shown.
 */
export async function smallTargets(page) {
  return page.evaluate(() => {
    const out = [];
    const visible = (el) => {
      const b = el.getBoundingClientRect();
      const cs = getComputedStyle(el);
      return b.width > 0 && b.height > 0 && cs.visibility !== "hidden" && cs.display !== "none";
    };
    const name = (el) =>
      `${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ""}${el.className && typeof el.className === "string" ? `.${el.className.trim().split(/\s+/).join(".")}` : ""} "${(el.innerText || el.value || el.getAttribute("aria-label") || "").trim().slice(0, 30)}"`;
    const check = (el, what) => {
      if (!visible(what)) return;
      const b = what.getBoundingClientRect();
      if (b.width < 44 - 0.5 || b.height < 44 - 0.5) out.push(`${name(el)}: ${Math.round(b.width)}×${Math.round(b.height)}`);
    };
    for (const el of document.querySelectorAll("button, select, textarea, input, [role=button], a[href]")) {
      if (el.tagName === "A" && el.closest("p, li, td, dd")) continue; // a link in running text (2.5.5's inline exception)
      if (el.type === "hidden") continue;
      if (el.type === "radio" || el.type === "checkbox") check(el, el.closest("label") || el);
      else check(el, el);
    }
    return out;
  });
}

// WCAG relative luminance and contrast of two CSS colours "rgb(r, g, b)".
const luminance = (rgb) => {
  const [r, g, b] = rgb
    .match(/\d+(\.\d+)?/g)
    .slice(0, 3)
    .map(Number)
    .map((v) => {
      const c = v / 255;
      return c <= 0.03928 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
    });
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
};
export const contrast = (a, b) => {
  const [x, y] = [luminance(a), luminance(b)].sort((p, q) => q - p);
  return (x + 0.05) / (y + 0.05);
};

/**
 * The accessibility problems of the screen as it is now, as "screen: problem" lines: axe-core's violations, not
 * exactly one visible h1 (`h1` false: not checked), and a control the keyboard reaches (Tab) without a visible ring of
 * at least 3:1 against white (the first `tabs` controls); with `targets`, the tap targets under 44 × 44 px too.
 */
export async function a11yProblems(page, name, { targets = false, h1 = true, tabs = 40 } = {}) {
  const problems = [];
  for (const v of await axeViolations(page)) problems.push(`${name}: ${v}`);
  if (h1) {
    const n = await page.locator("h1:visible").count();
    if (n !== 1) problems.push(`${name}: ${n} visible h1`);
  }
  if (targets) for (const t of await smallTargets(page)) problems.push(`${name}: tap target ${t}`);
  // every control the keyboard reaches (Tab, up to `tabs` of them, until the focus comes round again)
  const seen = new Set();
  for (let k = 0; k < tabs; k++) {
    await page.keyboard.press("Tab");
    const ring = await page.evaluate(() => {
      const el = document.activeElement;
      if (!el || el === document.body) return null;
      const cs = getComputedStyle(el);
      return { what: el.outerHTML.slice(0, 80), style: cs.outlineStyle, width: parseFloat(cs.outlineWidth), color: cs.outlineColor };
    });
    if (!ring || seen.has(ring.what)) break;
    seen.add(ring.what);
    if (ring.style === "none" || ring.width < 2) problems.push(`${name}: no visible focus on ${ring.what}`);
    else if (contrast(ring.color, "rgb(255, 255, 255)") < 3) problems.push(`${name}: focus ${ring.color} below 3:1 on ${ring.what}`);
  }
  return problems;
}

/** Drives a whole run on `page` and checks every distinct screen (a11yProblems); returns {problems, checked}. */
export async function a11yRun(page, opts = {}) {
  const problems = [];
  const checked = new Set();
  await driveUntil(
    page,
    async (s, p) => {
      if (s === "busy" || s === "loading" || s === "retry" || checked.has(s)) return false;
      checked.add(s);
      await p.waitForTimeout(150);
      problems.push(...(await a11yProblems(p, s, opts)));
      return false;
    },
    { timeoutMs: 240000 }
  );
  if ((await screen(page)) === "debrief" && !checked.has("debrief")) {
    checked.add("debrief");
    await page.waitForTimeout(150);
    problems.push(...(await a11yProblems(page, "debrief", opts)));
  }
  return { problems, checked };
}

/**
 * A finger on the touch screen (Chromium's Input.dispatchTouchEvent, the page's context made with hasTouch): down at
 * `from` {x, y}, moved in `steps` equal steps to `to`, then up; a tap when `to` is `from`.
 */
export async function touchGesture(page, from, to = from, steps = 8) {
  const cdp = await page.context().newCDPSession(page);
  const touch = (type, p) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: type === "touchEnd" ? [] : [{ x: p.x, y: p.y }] });
  await touch("touchStart", from);
  if (to.x !== from.x || to.y !== from.y)
    for (let k = 1; k <= steps; k++) await touch("touchMove", { x: from.x + ((to.x - from.x) * k) / steps, y: from.y + ((to.y - from.y) * k) / steps });
  await touch("touchEnd");
  await cdp.detach();
  await scrollSettled(page);
}

/** Waits until the page has stopped scrolling (a swipe's fling ends; a touch that starts during one only stops
 *  it, so the next gesture would not reach the slider): the scroll offset unchanged over three reads 60 ms apart. */
async function scrollSettled(page) {
  let last = null;
  let still = 0;
  for (let k = 0; k < 100 && still < 3; k++) {
    await page.waitForTimeout(60);
    const y = await page.evaluate(() => window.scrollY);
    still = y === last ? still + 1 : 0;
    last = y;
  }
}

/**
 * The touch rules of a slider (`range`: its selector; `next`: the selector of the button its answer enables, or
 * null): a vertical swipe that starts on it leaves its value and its untouched state (and the disabled button); a
 * deliberate horizontal drag moves it and counts as an answer; a tap elsewhere on it moves it there. Returns the
 * failures as lines (empty: none).
 */
export async function sliderTouchProblems(page, range, next) {
  const problems = [];
  const r = page.locator(range).first();
  // where a fraction of its width is on the screen now (a swipe may have scrolled the page)
  const at = async (f, dy = 0) => {
    await r.scrollIntoViewIfNeeded();
    const box = await r.boundingBox();
    return { x: box.x + box.width * f, y: box.y + box.height / 2 + dy };
  };
  const value = () => r.inputValue();
  const answered = async () => !(await r.evaluate((el) => el.classList.contains("untouched"))) && (!next || !(await page.locator(next).isDisabled()));
  const start = await value();
  let from = await at(0.2);
  await touchGesture(page, from, { x: from.x + 8, y: from.y - 200 }, 10);
  if ((await value()) !== start) problems.push(`${range}: a vertical swipe changed it from ${start} to ${await value()}`);
  if (await answered()) problems.push(`${range}: a vertical swipe counted as an answer`);
  from = await at(0.5);
  await touchGesture(page, from, { ...(await at(0.85)), y: from.y + 4 }, 10);
  const dragged = await value();
  if (dragged === start) problems.push(`${range}: a horizontal drag left it at ${start}`);
  if (!(await answered())) problems.push(`${range}: a horizontal drag did not count as an answer`);
  await touchGesture(page, await at(0.15));
  if ((await value()) === dragged) problems.push(`${range}: a tap left it at ${dragged}`);
  return problems;
}

/** The test of a11y-phone.test.mjs at one phone size: a whole run (1 site per mission) with a11yRun's checks and
 *  the tap targets. */
export function phoneA11yTest(viewport) {
  const env = serverAndBrowser({ sites: 1, deployWaitS: 0.3 });
  test(`every screen at ${viewport.width}×${viewport.height}: axe, one h1, visible focus, tap targets ≥ 44 px`, { timeout: 200000 }, async () => {
    const ctx = await env.browser.newContext({ ...PHONE, viewport });
    const page = await ctx.newPage();
    await page.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=a11y-${viewport.height}&STUDY_ID=s&SESSION_ID=a${viewport.height}`);
    // the focus ring's style does not depend on the size (a11y.test.mjs tabs through every control at 1280×800)
    const { problems, checked } = await a11yRun(page, { targets: true, tabs: 2 });
    for (const s of ["consent", "q-demographics", "q-ipip", "instructions", "practice_intro", "comprehension", "slider", "choice", "outcome", "trust", "mission_end", "q-muir", "q-reliance", "q-tlx", "debrief"])
      assert.ok(checked.has(s), `${s} was checked (${[...checked].join(" ")})`);
    assert.deepEqual(problems, []);
    await ctx.close();
  });
}

/** A new admin account of `role` (POST /api/admin/accounts with the admin token); its one-time password. */
export async function adminAccount(server, name, role) {
  const r = await fetch(`${server.base}/api/admin/accounts`, {
    method: "POST",
    headers: { Authorization: `Bearer ${server.adminToken}`, "Content-Type": "application/json" },
    body: JSON.stringify({ name, role }),
  });
  if (r.status !== 201) throw new Error(`account ${name}: HTTP ${r.status} ${await r.text()}`);
  return (await r.json()).password;
}

/** Signs in on the dashboard's form with a one-time password, which opens nothing but the password change, sets
 *  `newPassword` and waits for the dashboard. */
export async function signIn(page, server, name, password, newPassword) {
  await page.goto(`${server.base}/admin`);
  await page.locator("#login:not([hidden])").waitFor();
  await page.fill("#login-name", name);
  await page.fill("#login-password", password);
  await page.click("#login-form button[type=submit]");
  await page.locator("#password:not([hidden])").waitFor();
  if (!(await page.locator("#dash").isHidden())) throw new Error("the dashboard shows before the password change");
  await page.fill("#old-password", password);
  await page.fill("#new-password", newPassword);
  await page.click("#password-form button[type=submit]");
  await page.locator("#dash:not([hidden])").waitFor();
}
