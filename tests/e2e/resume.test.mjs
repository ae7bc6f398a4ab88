// (2) A reload in the middle of a mission resumes at the same site: once before the choice (the prompt is the
// same) and once after the choice (the stored outcome again, then the trust slider with the same recap); the
// token lives in localStorage.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, participantState, act, screen } from "./lib.mjs";

const env = serverAndBrowser({ sites: 3 });

const status = (page) => page.locator(".site-status").innerText();
const waitScreen = (page, name) => page.waitForFunction(
  (n) => (n === "choice" ? !!document.querySelector(".choice-btn:not([disabled])") : !!document.querySelector(".trust-next")),
  name,
  { timeout: 30000 }
);

test("a reload in the middle of a mission resumes at the same site", { timeout: 240000 }, async () => {
  const ctx = await env.browser.newContext({ viewport: { width: 1024, height: 768 } });
  const page = await ctx.newPage();
  await page.goto(`${env.server.base}/s/${env.server.study}`);
  // the token is stored once the join request has answered, which may be after the page's load event
  const key = `tava.token.${env.server.study}`;
  await page.waitForFunction((k) => !!localStorage.getItem(k), key, { timeout: 30000 }).catch(() => {});
  const token = await page.evaluate((k) => localStorage.getItem(k), key);
  assert.match(token || "", /^[0-9a-f]{32,}$/, "the participant token is kept in localStorage");

  // mission 1, site 2, before the choice
  await driveUntil(page, async (s, p) => {
    if (s !== "choice") return false;
    const st = await participantState(p);
    return st.mission === 1 && st.site === 2 && st.step === "site";
  });
  const scanBefore = await page.locator(".scan-value").innerText();
  const recBefore = await page.locator(".agent-value").innerText();
  assert.match(await status(page), /Mission 1 of 3[\s\S]*Site 2 of 3/);

  await page.reload();
  await waitScreen(page, "choice");
  assert.match(await status(page), /Mission 1 of 3[\s\S]*Site 2 of 3/);
  assert.equal(await page.locator(".scan-value").innerText(), scanBefore);
  assert.equal(await page.locator(".agent-value").innerText(), recBefore);
  const st = await participantState(page);
  assert.deepEqual([st.step, st.mission, st.site], ["site", 1, 2]);

  // choose, see the outcome, then reload while the trust slider is open
  await page.locator(".choice-btn", { hasText: "Go in alone" }).click();
  await page.waitForSelector(".outcome-next", { timeout: 30000 });
  const outcome = await page.locator(".outcome-line").innerText();
  await page.click(".outcome-next");
  await waitScreen(page, "trust");
  const recap = await page.locator(".recap").innerText();

  await page.reload();
  // a reloaded page shows the stored outcome again (the wait is over), then the slider
  await page.waitForSelector(".outcome-next", { timeout: 30000 });
  assert.equal(await page.locator(".outcome-line").innerText(), outcome, "the stored outcome, after the reload too");
  await page.click(".outcome-next");
  await waitScreen(page, "trust");
  assert.match(await status(page), /Mission 1 of 3[\s\S]*Site 2 of 3/);
  const recapAfter = await page.locator(".recap").innerText();
  assert.equal(recapAfter, recap, "the recap of the site is the same after the reload");
  assert.match(recapAfter, /Your choice\s+Go in alone/);
  assert.match(recapAfter, new RegExp(`Threat present\\s+${/threat was found/i.test(outcome) ? "Yes" : "No"}`));
  const atTrust = await participantState(page);
  assert.equal(atTrust.step, "trust");
  // the slider moves in the study's steps, which the server sends (config.trust_slider_step, 0..1)
  assert.equal(+(await page.locator("#trust-range").getAttribute("step")), Math.round(atTrust.config.trust_slider_step * 100 * 1e9) / 1e9);
  assert.ok(atTrust.steps.some((s) => s.step === "trust"), "the page has the step names from the server");
  // the slider must be moved before Continue works; the mission clock shows it is paused
  assert.equal(await page.locator(".trust-next").isDisabled(), true);
  assert.equal(await page.locator(".clock-paused").isVisible(), true);
  await page.focus("#trust-range");
  await page.keyboard.press("ArrowLeft");
  assert.equal(await page.locator(".trust-next").isDisabled(), false);
  await page.click(".trust-next");

  // on to site 3
  await waitScreen(page, "choice");
  assert.match(await status(page), /Site 3 of 3/);
  await ctx.close();
});
