// Screenshots of every screen of the participant testbed (and the admin page, and the "please use a computer"
// page of a desktop-only study) at a desktop size (1280×800) and a phone size (390×844), for docs/screens/:
//   TAVA_BIN=build/apps/tava/tava node tests/e2e/screens.mjs [out folder, default docs/screens]
// Uses the test study of lib.mjs (3 sites per mission) against the real server; pngquant, when installed,
// makes the files smaller. Also reports any screen that scrolls sideways. Not part of `make test` (a few minutes).
import { mkdirSync, writeFileSync, readdirSync, rmSync, statSync } from "node:fs";
import { join, resolve } from "node:path";
import { execFileSync } from "node:child_process";
import { REPO, startServer, launch, driveUntil, screen, sideOverflow, droneBatteryStudy, openAdmin, DESKTOP, PHONE } from "./lib.mjs";

const OUT = resolve(process.argv[2] || join(REPO, "docs", "screens"));
const SIZES = [
  ["desktop", DESKTOP],
  ["phone", PHONE],
];
// What each screen is (the driver's names; where one name covers several screens, one title each, in order).
const TITLES = {
  consent: ["Consent"],
  "q-demographics": ["Before the missions: about you (demographics)"],
  "q-ipip": ["Before the missions: personality (Mini-IPIP, 5-point; page 1 of 3)"],
  "q-propensity": ["Before the missions: propensity to trust automation (5-point)"],
  instructions: ["Instructions"],
  practice_intro: ["Practice site: introduction"],
  choice: ["Practice site: the recommendation and the choice", "Site 1 of mission 1: the recommendation and the choice"],
  outcome: ["Practice site: the outcome", "Site 1 of mission 1: the outcome"],
  trust: ["Practice site: the trust report with the recap (clock paused)", "Site 1 of mission 1: the trust report"],
  comprehension: ["Comprehension check"],
  slider: ["Mission start: preference between health and time", "Mission start: trust before the mission"],
  mission_end: ["The mission's end: health, time, threats met and score, as stored"],
  "q-muir": ["After the mission: Muir trust (sliders)"],
  "q-reliance": ["After the mission: reliance intentions (7-point Likert)"],
  "q-tlx": ["After the mission: NASA-TLX workload (sliders)"],
  debrief: ["Debrief with the completion redirect"],
  declined: ["Declined consent"],
  site40: ["A site of a mission of 40 sites (the map)"],
  desktop_only: ['A desktop-only study on a phone: "please use a computer"'],
  admin: ["Admin dashboard"],
  "task-allocation": ["Three objectives (drone-battery.toml): the preference as 100 points to allocate"],
  "task-site": ["Three objectives and three actions (drone-battery.toml): the recommendation and the choice"],
  "task-outcome": ["Three objectives and three actions (drone-battery.toml): the outcome with the site's costs"],
};
const title = (name, k) => {
  const t = TITLES[name] || [name];
  return t[k - 1] || `${t[t.length - 1]} (${k})`;
};
const KEEP = { instructions: 8, choice: 2, outcome: 2, trust: 2, slider: 2 };

function optimise(file) {
  try {
    execFileSync("pngquant", ["--force", "--skip-if-larger", "--quality=70-90", "--strip", "--output", file, file], { stdio: "ignore" });
  } catch (e) {
    /* not installed, or no gain: keep the file as it is */
  }
}

const rows = [];
const wide = [];
async function snap(page, size, name, k) {
  await page.waitForTimeout(250); // transitions (health bar, halo) settle
  const file = `${size}-${String(rows.filter((r) => r.size === size).length + 1).padStart(2, "0")}-${name}${k > 1 ? `-${k}` : ""}.png`;
  await page.screenshot({ path: join(OUT, file), fullPage: true });
  optimise(join(OUT, file));
  const over = await sideOverflow(page);
  if (over > 0) wide.push(`${file}: ${over} px wider than the screen`);
  rows.push({ size, name, k, file });
}

mkdirSync(OUT, { recursive: true });
for (const f of readdirSync(OUT)) if (f.endsWith(".png")) rmSync(join(OUT, f));

const server = await startServer({ sites: 3 });
const desktopOnly = await startServer({ sites: 3, testbed: 'devices = "desktop"' });
const big = await startServer({ sites: 40 });
const task = await startServer({ toml: droneBatteryStudy({ sites: 3, slower: 10 }), study: "drone-battery" });
const browser = await launch();
try {
  for (const [size, device] of SIZES) {
    const ctx = await browser.newContext(device);
    const page = await ctx.newPage();
    await page.goto(`${server.base}/s/${server.study}?PROLIFIC_PID=screens-${size}&STUDY_ID=s&SESSION_ID=x`);
    const seen = {};
    let last = "";
    let lastKey = "";
    await driveUntil(
      page,
      async (s, p) => {
        if (["loading", "busy", "retry", "debrief"].includes(s)) return false; // the debrief: once its button is there
        const key = `${s}|${await p.evaluate(() => (document.querySelector(".jspsych-content") || document.body).innerText.slice(0, 200))}`;
        if (key === lastKey) return false;
        lastKey = key;
        const st = await p.evaluate(() => (window.tavaState ? window.tavaState() : null));
        // the sites of the first mission only (and the practice site)
        if (["choice", "outcome", "trust"].includes(s) && st && st.mission > 1) return false;
        if (s === last && !["instructions", "slider"].includes(s)) return false;
        last = s;
        seen[s] = (seen[s] || 0) + 1;
        if (seen[s] <= (KEEP[s] || 1)) await snap(p, size, s, seen[s]);
        return false;
      },
      { shots: false }
    );
    if ((await screen(page)) === "debrief") {
      await page.getByRole("button", { name: /return to the recruitment site/i }).waitFor();
      await snap(page, size, "debrief", 1);
    }
    await ctx.close();

    const declined = await browser.newContext(device);
    const dp = await declined.newPage();
    await dp.goto(`${server.base}/s/${server.study}`);
    await dp.getByRole("button", { name: "I do not wish to take part" }).click();
    await dp.waitForSelector('[data-screen="declined"]');
    await snap(dp, size, "declined", 1);
    await declined.close();

    // the map of a real mission's 40 sites
    const bctx = await browser.newContext(device);
    const bp = await bctx.newPage();
    await bp.goto(`${big.base}/s/${big.study}?PROLIFIC_PID=screens-40-${size}&STUDY_ID=s&SESSION_ID=x`);
    await driveUntil(bp, async (s, p) => s === "choice" && (await p.evaluate(() => window.tavaState().step)) === "site", { shots: false });
    await snap(bp, size, "site40", 1);
    await bctx.close();

    if (size === "phone") {
      const dctx = await browser.newContext(device);
      const dpage = await dctx.newPage();
      await dpage.goto(`${desktopOnly.base}/s/${desktopOnly.study}`);
      await dpage.waitForSelector('[data-screen="desktop_only"]');
      await snap(dpage, size, "desktop_only", 1);
      await dctx.close();
    }

    // a task other than the paper's: the allocation, the site with three actions and its outcome
    const tctx = await browser.newContext(device);
    const tp = await tctx.newPage();
    await tp.goto(`${task.base}/s/${task.study}?PROLIFIC_PID=screens-task-${size}&STUDY_ID=s&SESSION_ID=x`);
    await driveUntil(tp, async (s) => s === "allocation", { shots: false });
    const inputs = tp.locator(".pref-alloc input");
    for (const [k, v] of [50, 30].entries()) await inputs.nth(k).fill(String(v));
    await snap(tp, size, "task-allocation", 1); // 20 points still to allocate
    await inputs.nth(2).fill("20");
    await driveUntil(tp, async (s, p) => s === "choice" && (await p.evaluate(() => window.tavaState().step)) === "site", { shots: false });
    await snap(tp, size, "task-site", 1);
    await tp.locator('.choice-btn[data-action="1"]').click();
    await tp.waitForSelector(".outcome-next");
    await snap(tp, size, "task-outcome", 1);
    await tctx.close();

    const actx = await browser.newContext(device);
    const apage = await actx.newPage();
    await openAdmin(apage, server);
    await apage.locator("#participants tbody tr", { hasText: `screens-${size}` }).locator(".show-trust").click();
    await apage.waitForSelector("#trust-charts figure");
    await snap(apage, size, "admin", 1);
    await actx.close();
  }
} finally {
  await browser.close();
  await server.stop();
  await desktopOnly.stop();
  await big.stop();
  await task.stop();
}

let md = `# Screens of the participant testbed and the admin page

Every screen a participant meets, in study order, at a desktop size (1280×800) and a phone size (390×844,
touch), with the 3-site test study of \`tests/e2e/lib.mjs\` (a real study has 40 sites per mission). Made by
\`TAVA_BIN=build/apps/tava/tava node tests/e2e/screens.mjs\` (a few minutes; pngquant makes the files smaller
when installed); run it again after changing \`web/\`.

| screen | desktop (1280×800) | phone (390×844) |
|---|---|---|
`;
const names = [];
for (const r of rows) if (!names.some((n) => n.name === r.name && n.k === r.k)) names.push(r);
for (const n of names) {
  const cell = (size) => {
    const r = rows.find((x) => x.size === size && x.name === n.name && x.k === n.k);
    return r ? `[${r.file}](${r.file})` : "—";
  };
  md += `| ${title(n.name, n.k)} | ${cell("desktop")} | ${cell("phone")} |\n`;
}
md += `\nThe "please use a computer" page is what a phone or tablet sees of a study with \`[testbed] devices = "desktop"\`
(before it enrols: nothing is stored); a desktop sees the consent page.\n`;
writeFileSync(join(OUT, "README.md"), md);
const total = readdirSync(OUT).filter((f) => f.endsWith(".png")).reduce((a, f) => a + statSync(join(OUT, f)).size, 0);
console.log(`screens: ${rows.length} screenshots, ${(total / 1e6).toFixed(2)} MB in ${OUT}`);
if (wide.length) {
  console.log(`screens wider than the screen:\n  ${wide.join("\n  ")}`);
  process.exitCode = 1;
}
