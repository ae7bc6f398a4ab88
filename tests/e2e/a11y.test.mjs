// (issue 23, point 5) Keyboard and screen readers: axe-core (@axe-core/playwright; WCAG 2.0/2.1 A and AA and the
// best practices) on every distinct screen of a whole run at 1280×800, on the "continues in another tab" take-over
// overlay and on the admin dashboard (at 1280×800 and 390×844), 0 violations; each screen has one h1; the focus
// ring of every control has at least 3:1 contrast against the page (the jsPsych sliders' included).
// The phone sizes' whole runs: a11y-phone.test.mjs.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, a11yRun, a11yProblems, openAdmin, DESKTOP, PHONE } from "./lib.mjs";

const env = serverAndBrowser({ sites: 2, deployWaitS: 0.3 });

test("axe finds nothing on any screen, each has one h1, and the focus is visible", { timeout: 300000 }, async () => {
  const ctx = await env.browser.newContext(DESKTOP);
  const page = await ctx.newPage();
  await page.goto(`${env.server.base}/s/${env.server.study}`);
  const { problems, checked } = await a11yRun(page);
  for (const s of ["consent", "q-demographics", "instructions", "comprehension", "slider", "choice", "outcome", "trust", "mission_end", "q-muir", "debrief"])
    assert.ok(checked.has(s), `${s} was checked (${[...checked].join(" ")})`);
  assert.deepEqual(problems, []);
  await ctx.close();
});

test("the take-over overlay and the admin dashboard: axe finds nothing, the focus is visible", { timeout: 120000 }, async () => {
  const problems = [];
  for (const [size, device] of [
    ["desktop", DESKTOP],
    ["phone", PHONE],
  ]) {
    // two tabs of one browser: the older one's answer is refused and it shows the take-over overlay
    const ctx = await env.browser.newContext(device);
    const a = await ctx.newPage();
    await a.goto(`${env.server.base}/s/${env.server.study}`);
    await a.waitForSelector('[data-screen="consent"]');
    const b = await ctx.newPage();
    await b.goto(`${env.server.base}/s/${env.server.study}`);
    await b.waitForSelector('[data-screen="consent"]');
    await a.getByRole("button", { name: "I agree to take part" }).click();
    await a.waitForSelector("#tava-other-tab");
    assert.equal(await a.evaluate(() => document.getElementById("tava-root").inert), true, "the page under the overlay is inert");
    await a.waitForTimeout(150);
    problems.push(...(await a11yProblems(a, `${size} other_tab`, { targets: size === "phone" })));
    const reachable = await a.evaluate(() =>
      [...document.querySelectorAll("button, input, select, textarea, a[href]")].filter((el) => !el.closest("#tava-other-tab") && !el.closest("[inert]")).length
    );
    assert.equal(reachable, 0, "no control under the overlay can take the focus");
    await ctx.close();

    // the admin dashboard with a participant's trust chart open
    const actx = await env.browser.newContext(device);
    const admin = await actx.newPage();
    await openAdmin(admin, env.server);
    await admin.locator("#participants tbody tr .show-trust").first().click();
    await admin.waitForSelector("#trust-charts figure, #trust-charts p");
    await admin.waitForTimeout(150);
    problems.push(...(await a11yProblems(admin, `${size} admin`)));
    await actx.close();
  }
  assert.deepEqual(problems, []);
});
