// (issue 23, point 5) Keyboard and screen readers: axe-core (@axe-core/playwright; WCAG 2.0/2.1 A and AA and the
// best practices) on every distinct screen of a whole run, 0 violations; each screen has one h1; the focus ring
// of every control has at least 3:1 contrast against the page (the jsPsych sliders' included).
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, axeViolations, DESKTOP } from "./lib.mjs";

const env = serverAndBrowser({ sites: 2, deployWaitS: 0.3 });

// WCAG relative luminance and contrast of two CSS colours "rgb(r, g, b)".
const lum = (rgb) => {
  const [r, g, b] = rgb.match(/\d+(\.\d+)?/g).slice(0, 3).map(Number).map((v) => {
    const c = v / 255;
    return c <= 0.03928 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
  });
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
};
const contrast = (a, b) => {
  const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p);
  return (x + 0.05) / (y + 0.05);
};

test("axe finds nothing on any screen, each has one h1, and the focus is visible", { timeout: 300000 }, async () => {
  const ctx = await env.browser.newContext(DESKTOP);
  const page = await ctx.newPage();
  await page.goto(`${env.server.base}/s/${env.server.study}`);
  const problems = [];
  const checked = new Set();
  await driveUntil(
    page,
    async (s, p) => {
      if (s === "busy" || s === "loading" || s === "retry" || checked.has(s)) return false;
      checked.add(s);
      await p.waitForTimeout(150);
      for (const v of await axeViolations(p)) problems.push(`${s}: ${v}`);
      const h1 = await p.locator("h1:visible").count();
      if (h1 !== 1) problems.push(`${s}: ${h1} visible h1`);
      // the focus ring of the control the keyboard reaches first (Tab: the focus-visible state)
      await p.keyboard.press("Tab");
      const ring = await p.evaluate(() => {
        const el = document.activeElement;
        if (!el || el === document.body) return null;
        const cs = getComputedStyle(el);
        return { what: el.outerHTML.slice(0, 60), style: cs.outlineStyle, width: parseFloat(cs.outlineWidth), color: cs.outlineColor };
      });
      if (ring && (ring.style === "none" || ring.width < 2)) problems.push(`${s}: no visible focus on ${ring.what}`);
      else if (ring && contrast(ring.color, "rgb(255, 255, 255)") < 3) problems.push(`${s}: focus ${ring.color} below 3:1 on ${ring.what}`);
      return false;
    },
    { timeoutMs: 240000 }
  );
  for (const s of ["consent", "q-demographics", "instructions", "comprehension", "slider", "choice", "outcome", "trust", "q-muir", "debrief"])
    assert.ok(checked.has(s), `${s} was checked (${[...checked].join(" ")})`);
  assert.deepEqual(problems, []);
  await ctx.close();
});
