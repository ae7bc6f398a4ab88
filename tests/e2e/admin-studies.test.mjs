// (issue 25) The dashboard's studies, as an owner signed in with their account's name and password: a second study
// added from its study file on the page, the picker switching between the two (each its own participants), and a
// lifecycle change on the page taking effect for a new arrival (the participant page's "paused" screen), while the
// other study still enrols; a researcher's page has the picker but neither the lifecycle nor "Add a study".
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { serverAndBrowser, adminAccount, signIn } from "./lib.mjs";

const env = serverAndBrowser({ sites: 3 });

async function enroll(study, pid) {
  const r = await fetch(`${env.server.base}/api/studies/${study}/enroll`, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ recruitment: { PROLIFIC_PID: pid } }),
  });
  return { status: r.status, body: await r.json() };
}

const rowIds = (page) => page.$$eval("#participants tbody tr[data-id]", (rows) => rows.map((r) => r.dataset.id));

test("the picker switches between two studies and a paused study shows new arrivals the paused page", { timeout: 180000 }, async () => {
  const adminCtx = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  const admin = await adminCtx.newPage();
  const errors = [];
  admin.on("pageerror", (e) => errors.push(e.message));
  await signIn(admin, env.server, "olga", await adminAccount(env.server, "olga", "owner"), "the owner password of olga");
  assert.match(await admin.locator("#whoami-name").innerText(), /olga \(owner\)/);
  await admin.locator("#study-picker option").first().waitFor({ state: "attached" });
  assert.deepEqual(await admin.$$eval("#study-picker option", (o) => o.map((x) => x.value)), ["e2e"]);

  // a second study, added on the page from a study file (the test study under another name): a draft
  const toml = readFileSync(`${env.server.dir}/e2e-study.toml`, "utf8").replace(/^name = "e2e"$/m, 'name = "e2e-two"');
  await admin.locator("#study-add summary").click();
  await admin.fill("#study-toml", toml);
  await admin.click("#study-form button[type=submit]");
  await admin.waitForFunction(() => window.tavaAdmin.study() === "e2e-two", null, { timeout: 15000 });
  assert.deepEqual(await admin.$$eval("#study-picker option", (o) => o.map((x) => x.value)), ["e2e", "e2e-two"]);
  assert.equal(await admin.inputValue("#study-state"), "draft");
  assert.equal((await enroll("e2e-two", "two-0")).body.code, "study_not_open");
  await admin.selectOption("#study-state", "live");
  await admin.click("#study-state-set");
  await admin.waitForFunction(() => /\(live\)/.test(document.querySelector("#study-picker option[value='e2e-two']").textContent));

  // each study lists its own participants
  const a = await enroll("e2e", "one-1");
  const b1 = await enroll("e2e-two", "two-1");
  const b2 = await enroll("e2e-two", "two-2");
  for (const r of [a, b1, b2]) assert.equal(r.status, 200, JSON.stringify(r.body));
  await admin.waitForFunction(() => document.querySelectorAll("#participants tbody tr[data-id]").length === 2, null, { timeout: 15000 });
  assert.deepEqual((await rowIds(admin)).sort(), [b1.body.participant, b2.body.participant].sort());
  await admin.selectOption("#study-picker", "e2e");
  await admin.waitForFunction(() => document.querySelectorAll("#participants tbody tr[data-id]").length === 1, null, { timeout: 15000 });
  assert.deepEqual(await rowIds(admin), [a.body.participant]);
  assert.equal(await admin.inputValue("#study-state"), "live");

  // paused on the page: a new arrival at e2e's link gets the paused screen; e2e-two still enrols
  await admin.selectOption("#study-state", "paused");
  await admin.click("#study-state-set");
  await admin.waitForFunction(() => /\(paused\)/.test(document.querySelector("#study-picker option[value='e2e']").textContent));
  const pctx = await env.browser.newContext({ viewport: { width: 1280, height: 800 } });
  const p = await pctx.newPage();
  await p.goto(`${env.server.base}/s/e2e?PROLIFIC_PID=e2e-late-arrival`);
  await p.getByRole("heading", { name: "This study is paused" }).waitFor({ timeout: 15000 });
  assert.equal((await enroll("e2e", "late-2")).body.code, "study_paused");
  assert.equal((await enroll("e2e-two", "two-3")).status, 200);
  const p2 = await pctx.newPage();
  await p2.goto(`${env.server.base}/s/e2e-two?PROLIFIC_PID=e2e-two-arrival`);
  await p2.waitForFunction(() => window.tavaState && window.tavaState() && window.tavaState().step === "consent", null, { timeout: 15000 });
  assert.deepEqual(errors, []);
  await pctx.close();

  const rctx = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  const researcher = await rctx.newPage();
  await signIn(researcher, env.server, "rosa", await adminAccount(env.server, "rosa", "researcher"), "the researcher password");
  await researcher.locator("#study-picker option").nth(1).waitFor({ state: "attached" });
  assert.ok(await researcher.locator("#study-lifecycle").isHidden(), "no lifecycle controls for a researcher");
  assert.ok(await researcher.locator("#study-add").isHidden(), "no 'Add a study' for a researcher");
  await rctx.close();
  await adminCtx.close();
});
