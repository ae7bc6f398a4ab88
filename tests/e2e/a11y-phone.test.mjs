// (issue 23, points 4 and 5) A whole run at each phone size, 390×844 and 360×640 (touch, a phone's user agent):
// on every distinct screen axe-core finds nothing (WCAG 2.0/2.1 A and AA and the best practices), there is one h1,
// the keyboard focus ring has at least 3:1 contrast (the first controls), and every tap target is at least
// 44 × 44 px (lib.mjs smallTargets: buttons, fields, sliders, the labels of radio buttons).
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, a11yRun, PHONE } from "./lib.mjs";

const env = serverAndBrowser({ sites: 1, deployWaitS: 0.3 });

for (const viewport of [
  { width: 390, height: 844 },
  { width: 360, height: 640 },
]) {
  test(`every screen at ${viewport.width}×${viewport.height}: axe, one h1, visible focus, tap targets ≥ 44 px`, { timeout: 200000 }, async () => {
    const ctx = await env.browser.newContext({ ...PHONE, viewport });
    const page = await ctx.newPage();
    await page.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=a11y-${viewport.height}&STUDY_ID=s&SESSION_ID=a${viewport.height}`);
    // the focus ring's style does not depend on the size (a11y.test.mjs tabs through every control at 1280×800)
    const { problems, checked } = await a11yRun(page, { targets: true, tabs: 2 });
    for (const s of ["consent", "q-demographics", "q-ipip", "instructions", "practice_intro", "comprehension", "slider", "choice", "outcome", "trust", "mission_end", "q-muir", "q-reliance", "q-tlx", "debrief"])
      assert.ok(checked.has(s), `${s} was checked (${[...checked].join(" ")})`);
    assert.deepEqual(problems, []);
    await ctx.close();
  });
}
