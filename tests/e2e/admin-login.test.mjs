// The dashboard's sign-in with accounts (docs/api.md, "Admin accounts"): a researcher signs in with the one-time
// password an owner made, must choose a password, sees the participants and can exclude, signs out; a viewer's
// page has no exclude button and the server refuses the exclusion (403) all the same; a wrong password is told.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, adminAccount, signIn } from "./lib.mjs";

const env = serverAndBrowser({ sites: 3 });

test("a researcher signs in, sees the participants, excludes one and signs out", { timeout: 120000 }, async () => {
  const enrolled = await (await fetch(`${env.server.base}/api/studies/${env.server.study}/enroll`, {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ recruitment: { PROLIFIC_PID: "e2e-login-1" } }),
  })).json();
  const once = await adminAccount(env.server, "rosa", "researcher");
  const ctx = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await ctx.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));

  await page.goto(`${env.server.base}/admin`);
  await page.fill("#login-name", "rosa");
  await page.fill("#login-password", "not the password");
  await page.click("#login-form button[type=submit]");
  await page.locator("#login-error", { hasText: "The name or the password is wrong." }).waitFor();

  await signIn(page, env.server, "rosa", once, "a password of my own choosing");
  assert.match(await page.textContent("#whoami-name"), /rosa \(researcher\)/);
  const row = page.locator("#participants tbody tr", { hasText: "e2e-login-1" });
  await row.waitFor();
  page.once("dialog", (d) => d.accept());
  await row.locator(".toggle-ex").click();
  await page.locator("#participants tbody tr.excluded", { hasText: "e2e-login-1" }).waitFor();
  assert.ok(!(await page.evaluate(() => document.cookie)).includes("tava_admin"), "the session cookie is HttpOnly");

  await page.click("#logout");
  await page.locator("#login:not([hidden])").waitFor();
  assert.ok(await page.locator("#dash").isHidden());
  const after = await page.evaluate(async () => (await fetch("/api/admin/participants")).status);
  assert.equal(after, 401, "signed out: the session is gone");

  const audit = await (await fetch(`${env.server.base}/api/admin/audit`, { headers: { Authorization: `Bearer ${env.server.adminToken}` } })).json();
  const exclusion = audit.entries.find((e) => e.action === `POST /api/admin/participants/${enrolled.participant}/exclude?study=${env.server.study}`); // the page names the study it shows
  assert.ok(exclusion, JSON.stringify(audit));
  assert.equal(exclusion.actor, "rosa");
  assert.equal(exclusion.status, 200);
  assert.ok(audit.entries.some((e) => e.action === "POST /api/admin/logout" && e.actor === "rosa"));
  assert.deepEqual(errors, []);
  await ctx.close();
});

test("a viewer's dashboard has no exclude button, and the server refuses the exclusion", { timeout: 120000 }, async () => {
  const once = await adminAccount(env.server, "vera", "viewer");
  const ctx = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await ctx.newPage();
  await signIn(page, env.server, "vera", once, "viewer password, long enough");
  assert.match(await page.textContent("#whoami-name"), /vera \(viewer\)/);
  const row = page.locator("#participants tbody tr").first();
  await row.waitFor();
  assert.equal(await page.locator(".toggle-ex").count(), 0, "no exclude button");
  assert.ok(await page.locator("#pilot-form").isHidden(), "no pilot link form");
  const id = await row.getAttribute("data-id");
  const refusal = await page.evaluate(async (pid) => {
    const me = await (await fetch("/api/admin/session")).json();
    const r = await fetch(`/api/admin/participants/${encodeURIComponent(pid)}/exclude`, {
      method: "POST", headers: { "Content-Type": "application/json", "X-CSRF-Token": me.csrf }, body: JSON.stringify({ excluded: false }),
    });
    return { status: r.status, body: await r.json() };
  }, id);
  assert.equal(refusal.status, 403);
  assert.match(refusal.body.error, /needs the role researcher; 'vera' is a viewer/);
  await ctx.close();
});
