// (3) The admin dashboard lists the participant (progress, condition order, trust curves), excludes and
// includes, separates pilot from real participants (who come through a pilot link it made), its downloads hold
// the expected rows, and its agent keys create agents until revoked.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { serverAndBrowser, driveUntil, participantState, shot, sideOverflow, parseCsv, openAdmin, PHONE } from "./lib.mjs";

const env = serverAndBrowser({ sites: 3 });

const csvRows = parseCsv;

async function download(page, name) {
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click(`[data-csv="${name}"]`)]);
  return readFileSync(await dl.path(), "utf8");
}

test("the admin page lists the participant and its downloads hold the expected rows", { timeout: 300000 }, async () => {
  // one real participant who finishes, one pilot participant who only consents
  const pctx = await env.browser.newContext();
  const p = await pctx.newPage();
  await p.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-admin-1`);
  const adminCtx = await env.browser.newContext({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const admin = await adminCtx.newPage();
  const errors = [];
  admin.on("pageerror", (e) => errors.push(e.message));
  await openAdmin(admin, env.server);
  assert.ok(!admin.url().includes("login="), "the login link's code leaves the address bar");
  assert.equal(await admin.evaluate(() => sessionStorage.getItem("tava.admin.token")), null, "no script-readable copy of the token");
  assert.ok(!(await admin.evaluate(() => document.cookie)).includes("tava_admin"), "the session cookie is HttpOnly");

  // live: the admin page follows the participant while they go through mission 1
  await driveUntil(p, async (s, pg) => {
    const st = await participantState(pg);
    return st && st.step === "site" && st.mission === 1 && st.site === 3;
  });
  const id = (await participantState(p)).participant;
  const row = admin.locator(`#participants tbody tr[data-id="${id}"]`);
  await row.waitFor();
  await admin.waitForFunction((pid) => /mission 1\/3, site 3/.test(document.querySelector(`tr[data-id="${pid}"]`)?.innerText || ""), id, { timeout: 30000 });
  const order = await row.locator(".strat").allInnerTexts();
  assert.equal(order.length, 3);
  for (const s of ["non-learner", "non-adaptive-learner", "adaptive-learner"]) assert.ok(order.some((o) => o.includes(s)), s);

  // trust curves: two reports of mission 1 so far, refreshed by the event stream
  await row.locator(".show-trust").click();
  await admin.waitForFunction(() => document.querySelectorAll("#trust-charts .repdot").length >= 2, null, { timeout: 30000 });
  // the x-axis runs to N (3 sites), not to the last site reported
  const xTicks = await admin.$$eval("#trust-charts figure:first-child svg text.ax[text-anchor=middle]", (ts) =>
    ts.map((t) => t.textContent).filter((t) => t !== "site")
  );
  assert.deepEqual(xTicks, ["0", "2", "3"]);

  await driveUntil(p, async () => false); // to the debrief
  await admin.waitForFunction((pid) => /finished/.test(document.querySelector(`tr[data-id="${pid}"]`)?.innerText || ""), id, { timeout: 30000 });
  await admin.waitForFunction(() => document.querySelectorAll("#trust-charts .repdot").length === 9, null, { timeout: 30000 });
  assert.equal(await admin.locator("#trust-charts figure").count(), 3);

  // a pilot participant comes through a pilot link made on the admin page, and appears only under the pilot filter
  await admin.fill("#pilot-label", "e2e pilot round");
  await admin.click('#pilot-form button[type="submit"]');
  await admin.locator("#pilot-new .the-secret").waitFor();
  const pilotLink = await admin.locator("#pilot-new .the-secret").innerText();
  assert.match(pilotLink, new RegExp(`^${env.server.base}/s/${env.server.study}\\?pilot=[0-9a-f]{32}$`));
  await admin.waitForFunction(() => /e2e pilot round/.test(document.querySelector("#pilot-links")?.innerText || ""), null, { timeout: 30000 });
  assert.ok(!(await admin.locator("#pilot-links").innerText()).includes(pilotLink.split("=")[1]), "the list never shows the code");
  const pilotCtx = await env.browser.newContext();
  const pilot = await pilotCtx.newPage();
  await pilot.goto(pilotLink);
  await pilot.getByRole("button", { name: "I agree to take part" }).click();
  await pilot.waitForSelector(".q-form[data-questionnaire=\"demographics\"]");
  const pilotId = (await participantState(pilot)).participant;
  await admin.waitForFunction(() => window.tavaAdmin.participants().length === 2, null, { timeout: 30000 });
  assert.equal(await admin.locator(`tr[data-id="${pilotId}"]`).count(), 0);
  await admin.check('input[name="kind"][value="pilot"]');
  assert.equal(await admin.locator(`tr[data-id="${pilotId}"]`).count(), 1);
  assert.equal(await admin.locator(`tr[data-id="${id}"]`).count(), 0);
  await admin.check('input[name="kind"][value="all"]');
  assert.equal(await admin.locator("#participants tbody tr").count(), 2);
  await shot(admin, "admin");
  await admin.check('input[name="kind"][value="real"]');

  // downloads (real data): 3 missions, 9 trials, questionnaires with every item of the three missions
  const missions = csvRows(await download(admin, "missions")).filter((r) => r.participant === id);
  assert.equal(missions.length, 3);
  assert.deepEqual(missions.map((r) => r.mission).sort(), ["1", "2", "3"]);
  for (const r of missions) assert.equal(r.source, "human");
  assert.deepEqual(new Set(missions.map((r) => r.strategy)), new Set(["non-learner", "non-adaptive-learner", "adaptive-learner"]));
  const trials = csvRows(await download(admin, "trials")).filter((r) => r.participant === id);
  assert.equal(trials.length, 9);
  for (const r of trials) {
    assert.ok(+r.trust_report >= 0 && +r.trust_report <= 1, "trust_report in [0, 1]");
    assert.ok(["0", "1"].includes(r.action));
  }
  const q = csvRows(await download(admin, "questionnaires")).filter((r) => r.participant === id);
  const count = (inst) => q.filter((r) => r.instrument === inst).length;
  assert.equal(count("muir"), 27);
  assert.equal(count("reliance"), 18);
  assert.equal(count("tlx"), 15);
  assert.equal(count("preference"), 3);
  assert.ok(count("demographics") >= 6);
  assert.ok(q.filter((r) => r.instrument === "reliance").every((r) => +r.response >= 1 && +r.response <= 7));
  assert.equal(csvRows(await download(admin, "trials")).filter((r) => r.participant === pilotId).length, 0);
  const people = csvRows(await download(admin, "participants"));
  assert.deepEqual(people.map((r) => r.participant), [id], "participants.csv: the real participant only");
  assert.equal(people[0].recruitment_platform, "prolific");
  assert.ok(people[0].completed_at.endsWith("Z"), "completed_at");
  assert.ok(["0", "1"].includes(people[0].flag_fast));
  // the pilot link's participant is counted on the admin page
  await admin.reload();
  await admin.waitForFunction(() => /e2e pilot round\s+\S.*\s+1\s+valid/.test(document.querySelector("#pilot-links")?.innerText || ""), null, { timeout: 30000 });

  // agent keys: made on the admin page (shown once), they create agents until revoked
  await admin.fill("#key-label", "e2e unity");
  await admin.fill("#key-agents", "5");
  await admin.click('#key-form button[type="submit"]');
  await admin.locator("#key-new .the-secret").waitFor();
  const agentKey = await admin.locator("#key-new .the-secret").innerText();
  const agentBody = JSON.stringify({ study: env.server.study, strategy: "non-learner", initial_trust: 0.5, participant: "e2e-agent" });
  const createAgent = (key) =>
    fetch(`${env.server.base}/api/agent/sessions`, {
      method: "POST",
      headers: { "Content-Type": "application/json", ...(key ? { Authorization: `Bearer ${key}` } : {}) },
      body: agentBody,
    });
  assert.equal((await createAgent("")).status, 401, "no key: 401");
  assert.equal((await createAgent(agentKey)).status, 201, "the new key creates an agent");
  await admin.reload();
  const keyRow = admin.locator("#agent-keys tr", { hasText: "e2e unity" });
  await keyRow.waitFor();
  assert.match(await keyRow.innerText(), /1 of 5/);
  assert.ok(!(await admin.locator("#agent-keys").innerText()).includes(agentKey), "the list never shows a key");
  admin.once("dialog", (d) => d.accept());
  await keyRow.locator(".revoke-key").click();
  await admin.waitForFunction(() => /revoked/.test([...document.querySelectorAll("#agent-keys tr")].find((r) => /e2e unity/.test(r.innerText))?.innerText || ""), null, { timeout: 30000 });
  assert.equal((await createAgent(agentKey)).status, 401, "a revoked key: 401");
  await shot(admin, "admin-access");

  // exclude, then include again
  admin.once("dialog", (d) => d.accept());
  await row.locator(".toggle-ex").click();
  await admin.waitForFunction((pid) => document.querySelector(`tr[data-id="${pid}"]`)?.classList.contains("excluded"), id, { timeout: 30000 });
  assert.equal(csvRows(await download(admin, "missions")).filter((r) => r.participant === id).length, 0, "excluded data leave the export");
  await row.locator(".toggle-ex").click();
  await admin.waitForFunction((pid) => !document.querySelector(`tr[data-id="${pid}"]`)?.classList.contains("excluded"), id, { timeout: 30000 });

  // the report link opens the report
  const [report] = await Promise.all([adminCtx.waitForEvent("page"), admin.click("#report-link")]);
  await report.waitForLoadState();
  await report.waitForFunction(() => document.body && document.body.innerText.length > 0, null, { timeout: 60000 });
  assert.deepEqual(errors, []);
  await Promise.all([pctx.close(), pilotCtx.close(), adminCtx.close()]);
});

test("the admin page fits a phone: only its tables scroll sideways, in their own box", { timeout: 60000 }, async () => {
  const ctx = await env.browser.newContext(PHONE);
  const admin = await ctx.newPage();
  await openAdmin(admin, env.server);
  await admin.locator("#participants tbody tr .show-trust").first().click(); // the real participant, who finished
  await admin.locator("#trust-charts figure").first().waitFor();
  assert.equal(await sideOverflow(admin), 0);
  const table = await admin.$eval("#participants", (t) => ({ table: t.scrollWidth, box: t.parentElement.clientWidth }));
  assert.ok(table.box <= 390, `the table's box fits: ${JSON.stringify(table)}`);
  await ctx.close();
});
