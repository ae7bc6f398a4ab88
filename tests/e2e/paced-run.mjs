// A whole run of the exp2 preset (3 missions of 40 sites, the server's real waits) in headless Chromium at a
// normal participant's pace, and its wall time beside the duration `tava serve` computes from the study:
//   TAVA_BIN=build/apps/tava/tava node tests/e2e/paced-run.mjs [--wpm 230] [--item-s 3] [--decide-s 6-9]
//     [--trust-s 3] [--outcome-s 1.5] [--choose 0.5|follow] [--seed 1] [--web DIR]
// The pace: every text read at --wpm words a minute (the screen's visible words, buttons included), --item-s per
// questionnaire item and per comprehension question, a site's recommendation read and chosen in --decide-s
// (uniform, seeded), its outcome glanced at for --outcome-s, the trust slider moved in --trust-s; the choice:
// the armored robot when the drone's chance of threat is at least --choose (or "follow": the agent's recommendation).
// Prints the wall time of each part and of the whole run (≈ 40–50 min, mostly idle).
// Not part of `make test` (tests/e2e/README.md).
import { startServer, launch, screen, act, DESKTOP } from "./lib.mjs";

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const k = args.indexOf(`--${name}`);
  return k >= 0 && args[k + 1] != null ? args[k + 1] : dflt;
};
const num = (name, dflt, lo, hi) => {
  const v = +opt(name, dflt);
  if (!Number.isFinite(v) || v < lo || v > hi) {
    console.error(`paced-run: --${name} ${opt(name, dflt)}: give a number from ${lo} to ${hi}`);
    process.exit(2);
  }
  return v;
};
const WPM = num("wpm", 230, 50, 1000);
const ITEM_S = num("item-s", 3, 0, 60);
const TRUST_S = num("trust-s", 3, 0, 60);
const OUTCOME_S = num("outcome-s", 1.5, 0, 60);
const SEED = num("seed", 1, 0, 2 ** 31);
const decide = String(opt("decide-s", "6-9")).split("-").map(Number);
if (decide.length !== 2 || !decide.every((x) => Number.isFinite(x) && x >= 0 && x <= 120) || decide[0] > decide[1]) {
  console.error(`paced-run: --decide-s ${opt("decide-s", "")}: give LOW-HIGH seconds, 0 <= LOW <= HIGH <= 120`);
  process.exit(2);
}
// the choice: "follow" the agent's recommendation, or a threshold: the armored robot when the drone's chance of
// threat is at least it (a participant's own judgement)
const CHOOSE = String(opt("choose", "0.5"));
if (CHOOSE !== "follow" && !(+CHOOSE >= 0 && +CHOOSE <= 1)) {
  console.error(`paced-run: --choose ${CHOOSE}: give "follow" or a chance of threat from 0 to 1`);
  process.exit(2);
}
if (opt("web", null)) process.env.TAVA_WEB = opt("web", null);

// a seeded uniform draw (mulberry32) for the decision times: the same seed, the same pace
let rng = SEED >>> 0;
const uniform = () => {
  rng = (rng + 0x6d2b79f5) >>> 0;
  let t = rng;
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const words = (text) => (String(text).match(/[A-Za-z0-9]+/g) || []).length;
const readMs = (text) => (60000 * words(text)) / WPM;

const server = await startServer({ toml: 'base = "exp2"\n', study: "exp2-uninformed" });
const computed = (server.log().match(/about \d+ min[^\n]*/) || ["(tava serve printed no expected duration)"])[0];
console.log(`tava serve computed: ${computed}`);
const browser = await launch();
const marks = []; // [label, ms since the consent]
let robot = 0, sites = 0;
try {
  const ctx = await browser.newContext(DESKTOP);
  const page = await ctx.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(`${server.base}/s/${server.study}`);
  const t0 = Date.now();
  let lastKey = "";
  let lastMission = 0;
  const choose = (p) =>
    p.evaluate((how) => {
      if (how !== "follow") return parseFloat(document.querySelector(".scan-value").innerText) / 100 >= +how ? "1" : "0";
      const rec = document.querySelector(".agent-value").innerText.trim();
      const b = [...document.querySelectorAll(".choice-btn")].find((x) => x.innerText.trim() === rec);
      return b ? b.dataset.action : "0";
    }, CHOOSE);
  for (;;) {
    if (Date.now() - t0 > 3 * 3600e3) throw new Error("paced-run: not finished after 3 h");
    const s = await screen(page);
    if (s === "loading" || s === "busy") {
      await sleep(100);
      continue;
    }
    const st = await page.evaluate(() => (window.tavaState ? window.tavaState() : null));
    if (st && st.step === "mission_start" && st.mission !== lastMission) {
      lastMission = st.mission;
      marks.push([`mission ${st.mission} starts`, Date.now() - t0]);
      console.log(`${marks[marks.length - 1][0]} at ${((Date.now() - t0) / 60000).toFixed(1)} min`);
    }
    if (s === "debrief") {
      marks.push(["debrief", Date.now() - t0]);
      await sleep(readMs(await page.locator(".jspsych-content").innerText()));
      break;
    }
    const text = await page.evaluate(() => (document.querySelector(".jspsych-content") || document.body).innerText);
    const key = `${s}|${text.slice(0, 400)}`;
    if (key !== lastKey) {
      // a new screen: the participant reads and answers it before acting
      lastKey = key;
      let ms;
      if (s === "choice") ms = 1000 * (decide[0] + (decide[1] - decide[0]) * uniform());
      else if (s === "outcome") ms = 1000 * OUTCOME_S;
      else if (s === "trust") ms = 1000 * TRUST_S;
      else if (s.startsWith("q-"))
        ms = 1000 * ITEM_S * (await page.locator(".q-form .q-item").count()) + readMs(await page.locator("#jspsych-survey-html-form-preamble").innerText());
      else if (s === "comprehension") ms = readMs(text) + 1000 * ITEM_S * (await page.locator(".jspsych-survey-multi-choice-question").count());
      else if (s === "slider") ms = readMs(text) + 1000 * ITEM_S;
      else ms = readMs(text);
      await sleep(ms);
    }
    let rec = null;
    const r = await act(page, {
      expect: s,
      shots: false,
      action: async (p) => (rec = await choose(p)),
    });
    if (r === "choice" && rec != null && st && st.step === "site") {
      sites++;
      if (rec === "1") robot++;
    }
  }
  if (errors.length) console.log(`page errors: ${errors.join("; ")}`);
  await ctx.close();
} finally {
  await browser.close();
  await server.stop();
}
const min = (ms) => (ms / 60000).toFixed(1);
const total = marks[marks.length - 1][1];
console.log(
  `paced run of exp2 (reading ${WPM} words/min, ${ITEM_S} s per item, ${decide.join("–")} s per site decision, ` +
    `${OUTCOME_S} s per outcome, ${TRUST_S} s per trust report, ` +
    `${CHOOSE === "follow" ? "the agent's recommendation followed" : `the armored robot when the drone's chance of threat is at least ${CHOOSE}`}, seed ${SEED}):`
);
let prev = 0;
for (const [label, ms] of marks) {
  console.log(`  ${label.padEnd(18)} at ${min(ms).padStart(5)} min (+${min(ms - prev)})`);
  prev = ms;
}
console.log(`  ${sites} mission sites, the armored robot at ${robot} (${Math.round((100 * robot) / Math.max(sites, 1))} %)`);
console.log(`wall time from the consent to the debrief: ${min(total)} min`);
console.log(`tava serve computed: ${computed}`);
