// (6) A task other than the paper's: examples/studies/drone-battery.toml (objectives health "bar", time "clock",
// battery "bar"; actions alone, drone, armored robot) with 3 sites per mission and a tenth of its waits. One
// participant at 1280×800 and one at 390×844 (touch) go through every mission to the debrief, choosing all three
// actions and allocating 50/30/20 points: the site screen shows one button per action, one meter per objective,
// the action's description while it plays out and the site's cost per objective from the study's world costs;
// Continue on the allocation only at exactly 100 points; a reload after the allocation does not ask it again, one on
// a trust screen shows the same recap and meters; no screen scrolls sideways. Then the exports: missions.csv's
// preference_<id> = 0.5/0.3/0.2, trials' `action` the buttons clicked, each trial's amounts and the missions'
// end_<id> the budgets less the world costs of the chosen actions and outcomes.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { droneBatteryStudy, startServer, launch, driveUntil, screen, sideOverflow, exportCsv, shot, DESKTOP, PHONE } from "./lib.mjs";

const TOML = droneBatteryStudy({ sites: 3, slower: 10 });

// The task's tables from the study file: [[objective]] id, budget, display, world_cost[outcome][action]; [[action]]
// id, label, description.
const blocks = (kind) => TOML.split(/^\[\[/m).filter((b) => b.startsWith(`${kind}]]`));
const field = (b, k) => {
  const m = b.match(new RegExp(`^${k} = (.*)$`, "m"));
  return m && JSON.parse(m[1]);
};
const OBJECTIVES = blocks("objective").map((b) => ({
  id: field(b, "id"),
  label: field(b, "label"),
  budget: field(b, "budget"),
  display: field(b, "display"),
  world_cost: field(b, "world_cost"),
}));
const ACTIONS = blocks("action").map((b) => ({ id: field(b, "id"), label: field(b, "label"), description: field(b, "description") }));
const ALLOCATION = [50, 30, 20];

let server, browser;
before(async () => {
  assert.deepEqual(
    OBJECTIVES.map((o) => o.id),
    ["health", "time", "battery"]
  );
  assert.deepEqual(
    ACTIONS.map((a) => a.id),
    ["alone", "drone", "armored_robot"]
  );
  server = await startServer({ toml: TOML, study: "drone-battery" });
  browser = await launch();
});
after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

/** What the cost list of an outcome should say for each objective (task.js costText), from the world costs. */
function costTexts(threat, action) {
  const unit = { health: " points", time: " s", battery: "%" };
  return OBJECTIVES.map((o) => {
    const c = o.world_cost[threat][action];
    return o.display === "clock" ? `${c}${unit[o.id]} used` : c > 0 ? `lost ${c}${unit[o.id]}` : "none lost";
  });
}

/** One participant through the whole study; returns the choices made at the missions' sites. */
async function run(device, pid, { tap, reload }) {
  const ctx = await browser.newContext(device);
  const page = await ctx.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(`${server.base}/s/${server.study}?PROLIFIC_PID=${pid}&STUDY_ID=s&SESSION_ID=${pid}`);
  const clicks = []; // {mission, site, action}
  const wide = [];
  const seen = new Set();
  let practiceSeen = false;
  let reloaded = false;
  let reloadedAtTrust = false;
  const press = (loc) => (tap ? loc.tap() : loc.click());
  const end = await driveUntil(
    page,
    async (s, p) => {
      seen.add(s);
      const over = await sideOverflow(p);
      if (over > 0) wide.push(`${s}: ${over} px`);
      if (s === "allocation") {
        await shot(p, `${pid}-allocation`, { max: 1 });
        const inputs = p.locator(".pref-alloc input");
        assert.equal(await inputs.count(), OBJECTIVES.length, "one number per objective");
        const labels = await p.$$eval(".alloc-row label", (ls) => ls.map((l) => l.innerText.trim()));
        assert.deepEqual(labels, OBJECTIVES.map((o) => o.label));
        const next = p.locator("#jspsych-survey-html-form-next");
        assert.ok(await next.isDisabled(), "Continue waits for the 100 points");
        // 40 + 30 + 20 = 90: 10 left, still not allowed; − and + move by 5
        await inputs.nth(0).fill("40");
        await inputs.nth(1).fill("30");
        await inputs.nth(2).fill("20");
        assert.match(await p.locator(".alloc-left").innerText(), /^10 of 100 points left/);
        assert.ok(await next.isDisabled());
        await press(p.locator(".alloc-plus").nth(0));
        await press(p.locator(".alloc-plus").nth(0));
        await press(p.locator(".alloc-plus").nth(0));
        assert.match(await p.locator(".alloc-left").innerText(), /^5 points too many/);
        assert.ok(await next.isDisabled());
        await press(p.locator(".alloc-minus").nth(0));
        assert.equal(await inputs.nth(0).inputValue(), String(ALLOCATION[0]));
        assert.equal(await p.locator(".alloc-left").innerText(), "All 100 points allocated.");
        assert.ok(!(await next.isDisabled()), "Continue at exactly 100 points");
        await press(next);
        if (reload && !reloaded) {
          // the allocation is kept in this browser until the trust report sends it: a reload does not ask again
          await p.waitForSelector("#jspsych-html-slider-response-response");
          reloaded = true;
          await p.reload();
          await p.waitForFunction(() => !document.querySelector(".tava-loading"));
          await p.waitForSelector("#jspsych-html-slider-response-response, .pref-alloc");
          assert.equal(await screen(p), "slider", "after a reload the allocation is not asked again");
        }
        return false;
      }
      if (s === "trust" && reload && !reloadedAtTrust) {
        const st = await p.evaluate(() => window.tavaState());
        if (st.mission !== 2 || !["site", "trust"].includes(st.step)) return false; // "site" until the trust is sent
        // a reload on the trust screen shows the stored outcome again, then the same recap (the site's costs from
        // /api/state) and meters
        const look = () =>
          p.evaluate(() => [document.querySelector(".recap").innerText, document.querySelector(".site-status").innerText]);
        const shown = await look();
        assert.match(shown[0], /Battery at this site/);
        reloadedAtTrust = true;
        await p.reload();
        await p.waitForSelector(".outcome-next");
        await p.click(".outcome-next");
        await p.waitForSelector(".trust-next");
        assert.deepEqual(await look(), shown);
        return false;
      }
      if (s === "choice") {
        const st = await p.evaluate(() => window.tavaState());
        const inMission = st.step === "site";
        const buttons = await p.$$eval(".choice-btn", (bs) => bs.map((b) => [b.innerText.trim(), +b.dataset.action]));
        assert.deepEqual(buttons, ACTIONS.map((a, k) => [a.label, k]), "one button per action, in the task's order");
        const meters = await p.$$eval(".status-meter .status-label", (ls) => ls.map((l) => l.innerText.trim()));
        assert.deepEqual(meters, OBJECTIVES.map((o) => o.label), "one meter per objective");
        assert.equal(await p.locator(".status-meter.meter-clock").count(), 1);
        if (inMission && st.mission === 1 && st.site === 1) await shot(p, `${pid}-site`, { max: 1 });
        // every action at least once per mission: site k takes action k − 1 (the practice the armored robot)
        const action = inMission ? (st.site - 1 + st.mission - 1) % ACTIONS.length : ACTIONS.length - 1;
        await press(p.locator(`.choice-btn[data-action="${action}"]`));
        const status = await p.locator(".outcome-status").innerText();
        assert.ok(status.startsWith(ACTIONS[action].description), `the action's description while it plays out: ${status}`);
        if (inMission) clicks.push({ mission: st.mission, site: st.site, action });
        else practiceSeen = true;
        // the outcome: the site's cost per objective (the practice has none)
        await p.waitForSelector(".outcome-next");
        const threat = /A threat was found/.test(await p.locator(".outcome-line").innerText()) ? 1 : 0;
        const costs = await p.$$eval(".cost-list li", (ls) => ls.map((l) => [l.querySelector("span").innerText, l.querySelector("b").innerText]));
        assert.deepEqual(
          costs,
          inMission ? OBJECTIVES.map((o, k) => [o.label, costTexts(threat, action)[k]]) : []
        );
        return false;
      }
      return false;
    },
    { timeoutMs: 400000 }
  );
  assert.equal(end, "debrief");
  assert.ok(practiceSeen, "the practice site");
  for (const s of ["instructions", "practice_intro", "comprehension", "allocation", "slider", "choice", "outcome", "trust"])
    assert.ok(seen.has(s), `screen ${s} seen`);
  assert.deepEqual(wide, [], "no screen scrolls sideways");
  assert.equal(reloadedAtTrust, !!reload);
  assert.deepEqual(errors, []);
  const participant = (await page.evaluate(() => window.tavaState())).participant;
  await ctx.close();
  return { participant, clicks };
}

/** The exports of one participant against the clicks and the study's world costs. */
async function checkExports(who) {
  const missions = (await exportCsv(server, "missions.csv")).filter((r) => r.participant === who.participant);
  const trials = (await exportCsv(server, "trials.csv")).filter((r) => r.participant === who.participant);
  assert.equal(missions.length, 3);
  assert.equal(trials.length, 9);
  for (const m of missions) {
    OBJECTIVES.forEach((o, k) => assert.equal(+m[`preference_${o.id}`], ALLOCATION[k] / 100, `preference_${o.id}`));
    const sites = trials.filter((t) => t.mission === m.mission).sort((a, b) => +a.site - +b.site);
    assert.equal(sites.length, 3);
    const left = Object.fromEntries(OBJECTIVES.map((o) => [o.id, o.budget]));
    for (const t of sites) {
      const click = who.clicks.find((c) => c.mission === +t.mission && c.site === +t.site);
      assert.ok(click, `a click for mission ${t.mission}, site ${t.site}`);
      assert.equal(+t.action, click.action, `trials.csv action of mission ${t.mission}, site ${t.site}`);
      for (const o of OBJECTIVES) {
        left[o.id] = Math.max(0, left[o.id] - o.world_cost[+t.threat][click.action]);
        assert.ok(Math.abs(+t[o.id] - left[o.id]) < 1e-9, `trials.csv ${o.id} after mission ${t.mission}, site ${t.site}: ${t[o.id]} ≠ ${left[o.id]}`);
      }
    }
    for (const o of OBJECTIVES) assert.ok(Math.abs(+m[`end_${o.id}`] - left[o.id]) < 1e-9, `end_${o.id}: ${m[`end_${o.id}`]} ≠ ${left[o.id]}`);
  }
  // all three actions were taken
  assert.deepEqual([...new Set(trials.map((t) => +t.action))].sort(), [0, 1, 2]);
}

test("drone-battery: a whole run at 1280×800 with reloads after the allocation and on a trust screen", { timeout: 500000 }, async () => {
  const who = await run(DESKTOP, "e2e-task-desktop", { tap: false, reload: true });
  await checkExports(who);
});

test("drone-battery: a whole run at 390×844 (touch)", { timeout: 500000 }, async () => {
  const who = await run(PHONE, "e2e-task-phone", { tap: true, reload: false });
  await checkExports(who);
});
