// (issue 23) The server's clock holds the waits and one tab holds the participant: a reload during the robot's
// deployment resumes the countdown the server tells and then shows the stored outcome (a trust report sent
// early is refused); a second tab takes the participant, the first tab's answer is refused with "this study
// continues in another tab" and nothing stored, and the first tab can take over, showing the stored outcome.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, participantState, exportCsv, eventsCsv, DESKTOP } from "./lib.mjs";

const DEPLOY_S = 3; // the robot's deployment of this file's study (and 0.2 s of search)
const env = serverAndBrowser({ sites: 3, deployWaitS: DEPLOY_S });

const atChoice = (m, i) => async (s, p) => {
  if (s !== "choice") return false;
  const st = await participantState(p);
  return st.step === "site" && st.mission === m && st.site === i;
};
const token = (page) => page.evaluate((k) => localStorage.getItem(k), `tava.token.${env.server.study}`);

test("a reload during the robot's deployment resumes the countdown, then shows the outcome", { timeout: 240000 }, async () => {
  const ctx = await env.browser.newContext(DESKTOP);
  const page = await ctx.newPage();
  await page.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=WAIT-1&STUDY_ID=s&SESSION_ID=w1`);
  await driveUntil(page, atChoice(1, 1));
  const t0 = Date.now();
  await page.locator('.choice-btn[data-action="1"]').click();
  await page.waitForSelector(".outcome-lane", { timeout: 10000 });
  await page.waitForTimeout(700);

  // a script sending the report now is refused: the server's wait is not over
  const early = await page.evaluate(
    async (t) =>
      (await fetch("/api/missions/1/sites/1/trust", {
        method: "POST",
        headers: { "Content-Type": "application/json", Authorization: `Bearer ${t}` },
        body: JSON.stringify({ trust_report: 0.5 }),
      }).then(async (r) => [r.status, await r.json()])),
    await token(page)
  );
  assert.equal(early[0], 409);
  assert.equal(early[1].code, "too_early");
  assert.ok(early[1].ms_left > 0 && early[1].ms_left <= (DEPLOY_S + 0.2) * 1000, JSON.stringify(early[1]));

  await page.reload();
  // the countdown resumes where the server's clock has it: the robot still moving, then the outcome
  await page.waitForSelector(".outcome-lane", { timeout: 10000 });
  const st = await participantState(page);
  assert.equal(st.step, "trust");
  assert.ok(st.current.wait_ms_left > 0, `wait left after the reload: ${st.current.wait_ms_left}`);
  assert.equal(await page.locator(".outcome-next").count(), 0, "no outcome before the wait is over");
  assert.match(await page.locator(".outcome-status").innerText(), /armored robot is moving|Searching/);
  await page.waitForSelector(".outcome-next", { timeout: 15000 });
  const waited = Date.now() - t0;
  assert.ok(waited >= DEPLOY_S * 1000, `the outcome came after the whole wait (${waited} ms)`);
  assert.match(await page.locator(".outcome-line").innerText(), /threat/i);
  await page.click(".outcome-next");
  await page.waitForSelector(".trust-next", { timeout: 10000 });
  assert.match(await page.locator(".recap").innerText(), /Your choice\s+Use the armored robot/);
  await page.focus("#trust-range");
  await page.keyboard.press("ArrowRight");
  await page.click(".trust-next");
  await driveUntil(page, atChoice(1, 2));

  const trials = await exportCsv(env.server, "trials.csv");
  const mine = trials.filter((r) => r.site === "1" && r.mission === "1");
  assert.equal(mine.length, 1);
  assert.equal(mine[0].action, "1");
  assert.equal(mine[0].reloads, "1");
  assert.equal(mine[0].wait_interrupted, "1");
  await ctx.close();
});

test("two tabs: the newest holds the participant, the older one is refused and can take over", { timeout: 240000 }, async () => {
  const ctx = await env.browser.newContext(DESKTOP);
  const a = await ctx.newPage();
  await a.goto(`${env.server.base}/s/${env.server.study}`);
  await driveUntil(a, atChoice(1, 1));
  // tab B: the same browser (the same stored token) opens the study again
  const b = await ctx.newPage();
  await b.goto(`${env.server.base}/s/${env.server.study}`);
  await driveUntil(b, atChoice(1, 1));

  // tab A answers: refused, nothing stored, and A says the study continues in another tab
  await a.locator('.choice-btn[data-action="0"]').click();
  await a.waitForSelector("#tava-other-tab", { timeout: 10000 });
  assert.match(await a.locator("#tava-other-tab h1").innerText(), /continues in another tab/);
  assert.equal((await participantState(b)).step, "site");
  const state = await b.evaluate(async (t) => (await fetch("/api/state", { headers: { Authorization: `Bearer ${t}` } })).json(), await token(b));
  assert.equal(state.step, "site", "the refused choice stored nothing");

  // tab B chooses the robot and sees its outcome; then tab A takes over and shows that stored outcome
  await b.locator('.choice-btn[data-action="1"]').click();
  await b.waitForSelector(".outcome-next", { timeout: 15000 });
  await a.click("#tava-other-tab button");
  await a.waitForSelector(".outcome-next", { timeout: 15000 });
  assert.match(await a.locator(".panel-title").innerText(), /armored robot/, "the stored choice, not the one tab A clicked");
  await a.click(".outcome-next");
  await a.waitForSelector(".trust-next", { timeout: 10000 });
  assert.match(await a.locator(".recap").innerText(), /Your choice\s+Use the armored robot/);
  // now tab B is the older one
  await b.click(".outcome-next");
  await b.waitForSelector(".trust-next", { timeout: 10000 });
  await b.focus("#trust-range");
  await b.keyboard.press("ArrowLeft");
  await b.click(".trust-next");
  await b.waitForSelector("#tava-other-tab", { timeout: 10000 });
  await a.focus("#trust-range");
  await a.keyboard.press("ArrowRight");
  await a.click(".trust-next");
  await driveUntil(a, atChoice(1, 2));

  const id = (await participantState(a)).participant;
  const events = (await eventsCsv(env.server)).filter((e) => e.participant === id).map((e) => e.event);
  assert.ok(events.includes("tab_taken_over"), events.join(" "));
  assert.ok(!events.includes("reload"), "tab events, no reload events");
  const row = (await exportCsv(env.server, "participants.csv")).find((p) => p.participant === id);
  assert.equal(row.tab_conflicts, "2", "tab A's choice and tab B's trust report were refused");
  await ctx.close();
});
