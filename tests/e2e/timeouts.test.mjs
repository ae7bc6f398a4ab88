// Issue 25, point 4 in the browser: a participant silent for longer than the study's timeout_min (a tiny
// fractional one here, 0.25 min = 15 s) sees the "timed out" page at their next request (on Prolific: return
// the submission), a new participant takes the one place, and the admin list shows the time-out and restores it.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, participantState, shot, openAdmin } from "./lib.mjs";

const TIMEOUT_S = 0.25 * 60;
const env = serverAndBrowser({ sites: 3, testbed: "timeout_min = 0.25\nmax_participants = 1" });

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function row(admin, id) {
  const r = admin.locator(`#participants tbody tr[data-id="${id}"]`);
  await r.waitFor({ timeout: 30000 });
  return r;
}

test("a silent participant is timed out: their page says so, their place is freed, the admin sees and restores it", { timeout: 180000 }, async () => {
  const ctx = await env.browser.newContext();
  const p = await ctx.newPage();
  const errors = [];
  p.on("pageerror", (e) => errors.push(e.message));
  await p.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-timeout-1&STUDY_ID=s1&SESSION_ID=x1`);
  await p.getByRole("button", { name: "I agree to take part" }).waitFor();
  const id = (await participantState(p)).participant;

  // The one place is taken: a second participant gets the "study is full" page.
  const other = await (await env.browser.newContext()).newPage();
  await other.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-timeout-2`);
  await other.locator('[data-screen="study_full"]').waitFor();

  // The page sends its queued events (the consent screen's "page" event) within its 5 s flush; from then on the
  // open page sends nothing by itself, and the silence is longer than timeout_min.
  const flushed = p.waitForResponse((r) => r.url().endsWith("/api/events"), { timeout: 10000 }).catch(() => null);
  await p.evaluate(() => window.tavaEvents.flush());
  await flushed;
  await sleep(TIMEOUT_S * 1000 + 1500);
  await p.getByRole("button", { name: "I agree to take part" }).click();
  const page = p.locator('[data-screen="timed_out"]');
  await page.waitFor({ timeout: 30000 });
  assert.match(await page.innerText(), /run out/);
  assert.match(await page.innerText(), /return your submission/);
  await shot(p, "timed-out");
  // A reload (the same Prolific link) shows the same page: the time-out is the server's.
  await p.reload();
  await p.locator('[data-screen="timed_out"]').waitFor({ timeout: 30000 });
  assert.deepEqual(errors, []);

  // The freed place: the second participant now enrols and sees the consent.
  await other.reload();
  await other.getByRole("button", { name: "I agree to take part" }).waitFor({ timeout: 30000 });

  const adminCtx = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  const admin = await adminCtx.newPage();
  await openAdmin(admin, env.server);
  const r = await row(admin, id);
  assert.equal(await r.locator(".timed-out").count(), 1, "the list shows the time-out");
  assert.match(await admin.locator("#counts").innerText(), /1 timed out/);
  await shot(admin, "admin-timed-out");
  admin.on("dialog", (d) => d.accept());
  await r.locator("button.restore").click();
  await admin.waitForFunction(
    (pid) => {
      const tr = document.querySelector(`#participants tr[data-id="${pid}"]`);
      return tr && !tr.querySelector(".timed-out") && !tr.querySelector("button.restore");
    },
    id,
    { timeout: 30000 }
  );
  const listed = await admin.evaluate((pid) => window.tavaAdmin.participants().find((x) => x.id === pid), id);
  assert.equal(listed.status, "active");
});
