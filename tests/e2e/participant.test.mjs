// (1) A whole participant run through a short test study (3 sites per mission) against the real server:
// consent, demographics, instructions + practice + comprehension check, three missions, questionnaires,
// debrief with the completion redirect shown only once the server confirmed the completion.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, screen, participantState, shot, trustContinueBoxes, COMPLETION_URL, DEPLOY_WAIT_S } from "./lib.mjs";

const env = serverAndBrowser({ sites: 3 });

test("a participant goes through the whole study and reaches the debrief", { timeout: 300000 }, async () => {
  const page = await env.browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  const posted = [];
  page.on("request", (r) => {
    if (r.method() === "POST" && r.url().includes("/api/")) posted.push(new URL(r.url()).pathname);
  });
  await page.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-full-1&STUDY_ID=s1&SESSION_ID=x1`);
  const seen = new Set();
  let trustChecked = false;
  let waitChecked = false;
  const end = await driveUntil(page, async (s, p) => {
    seen.add(s);
    if (s === "choice" && !waitChecked) {
      // the deployment lasts the study's deploy_wait_s (from /api/state), with its progress on the page
      waitChecked = true;
      const t0 = Date.now();
      await p.getByRole("button", { name: "Use the armored robot" }).click();
      const lane = p.locator(".outcome-lane.with-robot");
      assert.equal(await lane.evaluate((el) => el.style.getPropertyValue("--robot-ms")), `${DEPLOY_WAIT_S * 1000}ms`);
      await p.locator(".outcome-next").waitFor({ state: "visible", timeout: 20000 });
      const waited = Date.now() - t0;
      assert.ok(waited >= DEPLOY_WAIT_S * 1000, `the outcome came after the deployment wait (${waited} ms)`);
    }
    if (s === "trust" && !trustChecked) {
      trustChecked = true;
      const { before, after } = await trustContinueBoxes(p);
      assert.deepEqual(after, before, "the trust screen's Continue button stays where it was when the slider is first moved");
    }
    return false;
  });
  assert.ok(trustChecked);
  assert.ok(waitChecked, "an armored-robot deployment was seen");
  assert.equal(end, "debrief");
  await shot(page, "debrief");
  for (const s of ["consent", "demographics", "instructions", "practice_intro", "comprehension", "slider", "choice", "outcome", "trust", "sliders", "likert"])
    assert.ok(seen.has(s), `screen ${s} was shown`);

  // the redirect button appears only after POST /api/complete answered
  const btn = page.getByRole("button", { name: /return to the recruitment site/i });
  await btn.waitFor();
  assert.ok(posted.includes("/api/complete"), "completion was posted");
  const st = await participantState(page);
  assert.equal(st.step, "done");

  // every site's choice and trust report were posted one by one (with the site index in the path)
  for (let m = 1; m <= 3; m++) {
    assert.ok(posted.includes(`/api/missions/${m}/start`));
    assert.ok(posted.includes(`/api/missions/${m}/questionnaire`));
    for (let i = 1; i <= 3; i++) {
      assert.ok(posted.includes(`/api/missions/${m}/sites/${i}/choice`), `choice ${m}/${i}`);
      assert.ok(posted.includes(`/api/missions/${m}/sites/${i}/trust`), `trust ${m}/${i}`);
    }
  }

  // the button leads to the study's completion URL (intercepted: no network here)
  await page.route("https://example.org/**", (route) => route.fulfill({ status: 200, contentType: "text/html", body: "<p>done</p>" }));
  await Promise.all([page.waitForURL(COMPLETION_URL), btn.click()]);
  assert.deepEqual(errors, []);

  // the same recruitment id cannot take the study again
  const again = await env.browser.newPage();
  await again.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-full-1`);
  await again.waitForSelector('[data-screen="already_completed"]');
  await again.close();
});

test("declining consent ends politely", { timeout: 60000 }, async () => {
  const ctx = await env.browser.newContext();
  const page = await ctx.newPage();
  await page.goto(`${env.server.base}/s/${env.server.study}`);
  await page.getByRole("button", { name: "I do not wish to take part" }).click();
  await page.waitForSelector('[data-screen="declined"]');
  assert.equal((await participantState(page)).step, "declined");
  await shot(page, "declined");
  await page.reload();
  await page.waitForSelector('[data-screen="declined"]');
  await ctx.close();
});
