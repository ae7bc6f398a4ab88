// (issue 25, point 5) A participant whose comprehension check is wrong at the last of the study's
// comprehension_attempts (1 here) is screened out: the page says the check ended the study (not that they
// declined) and shows the screened-out code; a reload shows the same end.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, shot } from "./lib.mjs";

const env = serverAndBrowser({
  sites: 3,
  testbed: 'comprehension_attempts = 1\nscreened_out_code = "SCREENED1"',
});

test("a wrong comprehension check at the last attempt screens the participant out", { timeout: 180000 }, async () => {
  const ctx = await env.browser.newContext({ viewport: { width: 1280, height: 800 } });
  const p = await ctx.newPage();
  const errors = [];
  p.on("pageerror", (e) => errors.push(e.message));
  await p.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-screen-out-1`);
  assert.equal(await driveUntil(p, (s) => s === "comprehension"), "comprehension");
  // Every question answered with an option that is not its answer.
  const questions = p.locator(".jspsych-survey-multi-choice-question");
  for (let k = 0; k < (await questions.count()); k++) {
    const q = questions.nth(k);
    const text = await q.locator("p.jspsych-survey-multi-choice-text").innerText();
    const wrong = /scan/.test(text) ? "Where the next site is" : "The drone";
    await q.getByLabel(wrong, { exact: true }).check();
  }
  await p.click("#jspsych-survey-multi-choice-next");
  const end = p.locator('[data-screen="declined"]');
  await end.waitFor({ timeout: 30000 });
  assert.match(await end.innerText(), /quick check were not right/);
  assert.doesNotMatch(await end.innerText(), /You chose not to take part/);
  assert.match(await end.innerText(), /SCREENED1/);
  await shot(p, "screened-out");
  await p.reload();
  await p.locator('[data-screen="declined"]').waitFor({ timeout: 30000 });
  assert.match(await p.locator('[data-screen="declined"]').innerText(), /SCREENED1/);
  // The test study's completion_url has no {completion_code}: a screened-out participant is not sent there (it
  // would complete their submission).
  assert.equal(await p.locator('[data-screen="declined"] button').count(), 0);
  assert.deepEqual(errors, []);
  await ctx.close();
});
