// (1) A whole participant run through a short test study (3 sites per mission) against the real server:
// consent, demographics, instructions + practice + comprehension check, three missions, questionnaires,
// debrief with the completion redirect shown only once the server confirmed the completion.
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  serverAndBrowser,
  driveUntil,
  screen,
  participantState,
  shot,
  trustContinueBoxes,
  eventsCsv,
  exportCsv,
  hideTab,
  COMPLETION_URL,
  DEPLOY_WAIT_S,
} from "./lib.mjs";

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
  let orderChecked = false;
  let hiddenAt = null;
  const summaries = {}; // mission → the mission-end summary's rows as shown
  const end = await driveUntil(page, async (s, p) => {
    seen.add(s);
    if (s === "mission_end") {
      const rows = await p.$$eval(".mission-end tr", (trs) => trs.map((tr) => [tr.querySelector("th").innerText, tr.querySelector("td").innerText]));
      summaries[(await participantState(p)).mission] = Object.fromEntries(rows);
    }
    if (s === "comprehension" && !orderChecked) {
      // the options in the server's order for this participant (GET /api/state), not the page's own
      orderChecked = true;
      const shown = await p.$$eval(".jspsych-survey-multi-choice-question", (qs) =>
        qs.map((q) => [...q.querySelectorAll(".jspsych-survey-multi-choice-option label")].map((l) => l.innerText.trim()))
      );
      const server = (await participantState(p)).config.comprehension.map((q) => q.options);
      assert.deepEqual(shown, server, "the comprehension options appear in the server's order");
    }
    if (s === "choice" && hiddenAt == null) {
      const st = await participantState(p);
      if (st.mission === 1 && st.site === 2) {
        hiddenAt = { mission: st.mission, site: st.site };
        await hideTab(p, 400);
      }
    }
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
  assert.ok(orderChecked, "the comprehension check was seen");
  assert.ok(hiddenAt, "the tab was hidden once at mission 1, site 2");
  assert.equal(end, "debrief");
  await shot(page, "debrief");
  for (const s of ["consent", "q-demographics", "q-ipip", "q-propensity", "instructions", "practice_intro", "comprehension", "slider", "choice", "outcome", "trust", "mission_end", "q-muir", "q-reliance", "q-tlx"])
    assert.ok(seen.has(s), `screen ${s} was shown`);

  // each mission's summary before its questionnaires shows what the server stored (missions.csv, trials.csv)
  const me = (await participantState(page)).participant;
  const missionsCsv = (await exportCsv(env.server, "missions.csv")).filter((r) => r.participant === me);
  const trialsCsv = (await exportCsv(env.server, "trials.csv")).filter((r) => r.participant === me);
  assert.equal(missionsCsv.length, 3);
  const clock = (x) => `${Math.floor(Math.round(x) / 60)}:${String(Math.round(x) % 60).padStart(2, "0")}`;
  for (const row of missionsCsv) {
    const shown = summaries[row.mission];
    assert.ok(shown, `the summary of mission ${row.mission} was shown`);
    const threats = trialsCsv.filter((t) => t.mission === row.mission && t.threat === "1").length;
    assert.deepEqual(shown, {
      "Health left": `${+row.end_health} / 100`,
      "Mission time used": clock(+row.time_used_s),
      "Threats met": `${threats} of 3 sites`,
      Score: `${Math.round(+row.performance)} of 100`,
    });
  }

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

  // the server's events: each site shown, chosen and reported; the page's load, its screens, and the tab hidden
  // then visible again (with the time it was hidden) at mission 1, site 2
  const id = st.participant;
  let events = [];
  for (let k = 0; k < 50; k++) {
    events = (await eventsCsv(env.server)).filter((e) => e.participant === id);
    if (events.some((e) => e.event === "visible")) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  const has = (name, m, i) => events.some((e) => e.event === name && e.mission === String(m) && e.site === String(i));
  for (let m = 1; m <= 3; m++) {
    for (let i = 1; i <= 3; i++) for (const name of ["shown", "choice", "trust"]) assert.ok(has(name, m, i), `${name} ${m}/${i} stored`);
  }
  const at = (name) => events.findIndex((e) => e.event === name);
  assert.ok(has("hidden", 1, 2) && has("visible", 1, 2), "hidden and visible at mission 1, site 2");
  assert.ok(at("hidden") < at("visible"), "hidden before visible");
  const visible = events[at("visible")];
  assert.ok(JSON.parse(visible.detail).hidden_ms >= 400, `the hidden time (${visible.detail})`);
  assert.ok(+visible.client_ms > +events[at("hidden")].client_ms, "the page's clock moves on");
  const load = events.find((e) => e.event === "load");
  assert.ok(load, "the page's load event");
  assert.deepEqual(JSON.parse(load.detail), { device: "desktop", width: 1280, height: 800 });
  assert.ok(events.some((e) => e.event === "page" && JSON.parse(e.detail).screen === "consent"), "the consent screen's page event");
  // a page event for every screen, the Likert questionnaires included (each questionnaire page by its id)
  const screensSeen = new Set(events.filter((e) => e.event === "page").map((e) => JSON.parse(e.detail).screen));
  for (const name of ["consent", "instructions", "comprehension", "choice", "outcome", "trust", "q-demographics", "q-ipip", "q-reliance", "q-muir", "q-tlx"])
    assert.ok(screensSeen.has(name), `a page event for ${name} (${[...screensSeen].join(" ")})`);
  const attempts = events.filter((e) => e.event === "answer" && JSON.parse(e.detail).answer === "instructions");
  assert.equal(attempts.length, 1, "one comprehension attempt, right the first time");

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
