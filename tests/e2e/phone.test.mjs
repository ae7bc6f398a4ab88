// (4) Phones: a whole run at 360×740 (touch, a phone's user agent) where no screen scrolls sideways, the Likert
// scale is vertical, the demographics form has one column, the map's numbers are readable, the trust screen's
// Continue button stays put when the slider is first moved, and the questionnaire pages say which mission they
// follow and how far the study is; a desktop-only study ([testbed] devices = "desktop") shows phones the
// "please use a computer" page before anything is stored, and desktops (also narrow windows) the consent page.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import {
  startServer,
  launch,
  driveUntil,
  screen,
  sideOverflow,
  trustContinueBoxes,
  sliderTouchProblems,
  SMALL_PHONE,
  PHONE,
  DESKTOP,
} from "./lib.mjs";

let server, desktopOnly, browser;
before(async () => {
  server = await startServer({ sites: 3 });
  desktopOnly = await startServer({ sites: 3, testbed: 'devices = "desktop"' });
  browser = await launch();
});
after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
  if (desktopOnly) await desktopOnly.stop();
});

test("every screen of a whole run fits a 360 px wide phone", { timeout: 300000 }, async () => {
  const ctx = await browser.newContext(SMALL_PHONE);
  const page = await ctx.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(`${server.base}/s/${server.study}?PROLIFIC_PID=e2e-phone-1&STUDY_ID=s1&SESSION_ID=x1`);
  const wide = [];
  const seen = new Set();
  const progress = [];
  let trustChecked = false;
  const touchProblems = [];
  const end = await driveUntil(page, async (s, p) => {
    if (s === "q-muir" && !seen.has(s)) touchProblems.push(...(await sliderTouchProblems(p, ".q-range", null))); // a questionnaire's slider
    seen.add(s);
    const over = await sideOverflow(p);
    if (over > 0) wide.push(`${s}: ${over} px`);
    if (s === "trust" && !trustChecked) {
      trustChecked = true;
      const { before, after } = await trustContinueBoxes(p);
      assert.deepEqual(after, before, "the trust screen's Continue button stays where it was when the slider is first moved");
    }
    if (s === "q-demographics") {
      // one column: each field spans the form's width, below its label
      const rows = await p.$$eval(".q-form .form-row", (rs) =>
        rs.map((r) => {
          const l = r.querySelector("label").getBoundingClientRect();
          const f = r.querySelector("select, input, textarea").getBoundingClientRect();
          return { below: f.top >= l.bottom - 1, left: Math.abs(f.left - l.left), right: f.right };
        })
      );
      for (const r of rows) {
        assert.ok(r.below && r.left < 2, `one column: ${JSON.stringify(r)}`);
        assert.ok(r.right <= 360, `the field fits the screen: ${JSON.stringify(r)}`);
      }
    }
    if (s === "q-reliance") {
      // vertical: the 7 points of each item in one column, each on its own line
      const items = await p.$$eval(".q-likert .q-opts", (us) =>
        us.map((u) => [...u.querySelectorAll("input[type=radio]")].map((i) => i.getBoundingClientRect()).map((b) => [b.left, b.top]))
      );
      assert.ok(items.length > 0);
      for (const pts of items) {
        assert.equal(pts.length, 7);
        for (let k = 1; k < pts.length; k++) {
          assert.ok(Math.abs(pts[k][0] - pts[0][0]) < 1, "one column");
          assert.ok(pts[k][1] > pts[k - 1][1] + 20, "one point per line");
        }
      }
    }
    if (s === "choice") {
      // the map's site numbers at least 11 px high on the screen
      const heights = await p.$$eval(".site-num", (ts) => ts.map((t) => t.getBoundingClientRect().height));
      assert.ok(heights.length > 0 && Math.min(...heights) >= 11, `map numbers: ${heights}`);
    }
    if (s === "q-muir" || s === "q-reliance" || s === "q-tlx") {
      const text = await p.locator(".tava-progress-where").innerText();
      const pct = +(await p.locator(".tava-progress-bar").getAttribute("aria-valuenow"));
      const st = await p.evaluate(() => window.tavaState());
      assert.match(text, new RegExp(`^Mission ${st.mission} of 3\\b`));
      if (!progress.length || progress[progress.length - 1][1] !== text) progress.push([pct, text]);
    }
    return false;
  });
  assert.equal(end, "debrief");
  assert.ok((await sideOverflow(page)) === 0, "the debrief fits");
  for (const s of ["consent", "q-demographics", "q-ipip", "q-propensity", "instructions", "practice_intro", "comprehension", "slider", "choice", "outcome", "trust", "q-muir", "q-reliance", "q-tlx"])
    assert.ok(seen.has(s), `screen ${s} was shown`);
  assert.deepEqual(wide, [], "no screen scrolls sideways");
  assert.deepEqual(touchProblems, [], "a finger's rules on a questionnaire's slider");
  assert.ok(trustChecked);
  // three question pages after each of the three missions, the overall progress rising from page to page
  assert.equal(progress.length, 9, JSON.stringify(progress));
  for (let k = 1; k < progress.length; k++) assert.ok(progress[k][0] > progress[k - 1][0], JSON.stringify(progress));
  assert.ok(progress[8][0] < 100 && progress[0][0] > 0);
  assert.deepEqual(errors, []);
  await ctx.close();
});

test("a desktop-only study shows phones a page of its own before enrolment, desktops the consent", { timeout: 60000 }, async () => {
  const participants = async () => {
    const r = await fetch(`${desktopOnly.base}/api/admin/participants`, { headers: { Authorization: `Bearer ${desktopOnly.adminToken}` } });
    return (await r.json()).participants.length;
  };
  for (const device of [PHONE, SMALL_PHONE]) {
    const ctx = await browser.newContext(device);
    const page = await ctx.newPage();
    const posted = [];
    page.on("request", (r) => r.method() === "POST" && posted.push(new URL(r.url()).pathname));
    await page.goto(`${desktopOnly.base}/s/${desktopOnly.study}?PROLIFIC_PID=e2e-phone-2&STUDY_ID=s2&SESSION_ID=x2`);
    await page.waitForSelector('[data-screen="desktop_only"]');
    assert.match(await page.locator("h1").innerText(), /please use a computer/i);
    assert.equal(await sideOverflow(page), 0);
    await page.reload();
    await page.waitForSelector('[data-screen="desktop_only"]');
    assert.deepEqual(posted, [], "nothing was sent");
    assert.equal(await page.evaluate(() => Object.keys(localStorage).length), 0, "nothing was kept");
    await ctx.close();
  }
  assert.equal(await participants(), 0, "nobody was enrolled");

  // a desktop, and a narrow desktop window (the window's width does not count), get the consent page
  for (const device of [DESKTOP, { viewport: { width: 360, height: 740 } }]) {
    const ctx = await browser.newContext(device);
    const page = await ctx.newPage();
    await page.goto(`${desktopOnly.base}/s/${desktopOnly.study}`);
    await page.waitForSelector('[data-screen="consent"]');
    assert.equal(await screen(page), "consent");
    await ctx.close();
  }
  assert.equal(await participants(), 2);

  // a study for any device admits the phone
  const ctx = await browser.newContext(PHONE);
  const page = await ctx.newPage();
  await page.goto(`${server.base}/s/${server.study}`);
  await page.waitForSelector('[data-screen="consent"]');
  await ctx.close();
});

// (issue 23) At 390×844 and 360×640: the site's recommendation, the choice buttons and the trust slider's Continue
// are on screen without scrolling; every control of those screens and the comprehension options are at least
// 44 × 44 px; a vertical swipe that starts on the trust slider does not change it.
for (const size of [
  { width: 390, height: 844 },
  { width: 360, height: 640 },
]) {
  test(`the site and trust screens fit ${size.width}×${size.height} without scrolling`, { timeout: 240000 }, async () => {
    const ctx = await browser.newContext({ ...PHONE, viewport: size });
    const page = await ctx.newPage();
    await page.goto(`${server.base}/s/${server.study}?PROLIFIC_PID=e2e-fit-${size.height}&STUDY_ID=s1&SESSION_ID=f${size.height}`);
    const onScreen = async (sel) => {
      const b = await page.locator(sel).first().boundingBox();
      assert.ok(b, `${sel} is shown`);
      const scrolled = await page.evaluate(() => window.scrollY);
      assert.equal(scrolled, 0, `${sel}: the page is not scrolled`);
      assert.ok(b.y >= 0 && b.y + b.height <= size.height, `${sel} on screen at ${size.width}×${size.height}: ${JSON.stringify(b)}`);
      return b;
    };
    const tapTarget = (b, what) => assert.ok(b.height >= 44 && b.width >= 44, `${what}: ${Math.round(b.width)}×${Math.round(b.height)} px`);
    let checkedComprehension = false;
    const touchProblems = [];
    let sliders = 0;
    await driveUntil(page, async (s, p) => {
      if (s === "slider" && sliders < 2) {
        // the preference and the pre-mission trust sliders (jsPsych's): a finger's rules
        sliders++;
        touchProblems.push(...(await sliderTouchProblems(p, "#jspsych-html-slider-response-response", "#jspsych-html-slider-response-next")));
      }
      if (s === "comprehension" && !checkedComprehension) {
        checkedComprehension = true;
        for (const b of await p.$$eval(".jspsych-survey-multi-choice-option label", (ls) => ls.map((l) => l.getBoundingClientRect().toJSON())))
          tapTarget(b, "a comprehension option");
      }
      return s === "choice" && (await p.evaluate(() => window.tavaState().step)) === "site";
    });
    await page.evaluate(() => window.scrollTo(0, 0));
    await onScreen(".rec-agent");
    for (const b of await page.$$eval(".choice-btn", (bs) => bs.map((x) => x.getBoundingClientRect().toJSON()))) {
      assert.ok(b.y + b.height <= size.height, `a choice button on screen: ${JSON.stringify(b)}`);
      tapTarget(b, "a choice button");
    }
    await page.locator(".choice-btn").last().click();
    await page.waitForSelector(".outcome-next", { timeout: 15000 });
    await page.click(".outcome-next");
    await page.waitForSelector(".trust-next");
    await page.evaluate(() => window.scrollTo(0, 0));
    const cont = await onScreen(".trust-next");
    tapTarget(cont, "the trust Continue");
    const slider = await onScreen("#trust-range");
    tapTarget(slider, "the trust slider");
    // a vertical swipe starting on the slider leaves it (and the disabled Continue); a horizontal drag or a tap moves it
    touchProblems.push(...(await sliderTouchProblems(page, "#trust-range", ".trust-next")));
    assert.deepEqual(touchProblems, []);
    assert.equal(sliders, 2, "both sliders before the mission were tried");
    // the keyboard moves it too
    const before = await page.locator("#trust-range").inputValue();
    await page.focus("#trust-range");
    await page.keyboard.press("ArrowRight");
    assert.notEqual(await page.locator("#trust-range").inputValue(), before, "the keyboard moves the slider");
    assert.equal(await page.locator(".trust-next").isDisabled(), false);
    await ctx.close();
  });
}
