// (5) A study file with its own questionnaires (every response type, a reverse-coded item, subscales, a
// randomised order, one in each placement) run to the debrief in Chromium at desktop and phone size: every
// questionnaire page fits the screen, and the exports hold exactly what was answered, in the order shown.
import { test } from "node:test";
import assert from "node:assert/strict";
import { serverAndBrowser, driveUntil, sideOverflow, parseCsv, DESKTOP, PHONE } from "./lib.mjs";

const QUESTIONNAIRES = `
[[questionnaire]]
id = "ipip"
remove = true

[[questionnaire]]
id = "propensity"
remove = true

[[questionnaire]]
id = "mood"
title = "Before the mission"
placement = "pre-mission"
randomize = true
[[questionnaire.item]]
id = "calm"
text = "I feel calm."
type = "likert"
points = 5
anchors = ["Not at all", "A little", "Somewhat", "Very", "Extremely"]
[[questionnaire.item]]
id = "tense"
text = "How tense do you feel?"
type = "slider"
min = 0.0
max = 10.0
step = 0.5
anchors = ["Not at all", "Very"]
reverse = true
[[questionnaire.item]]
id = "sleep"
text = "Hours slept last night"
type = "number"
min = 0.0
max = 24.0
step = 0.5
[[questionnaire.score]]
id = "calm"
items = ["calm", "tense"]

[[questionnaire]]
id = "feedback"
title = "At the end"
placement = "end"
[[questionnaire.item]]
id = "best"
text = "Which mission did you like best?"
type = "choice"
options = ["the first", "the second", "the third"]
[[questionnaire.item]]
id = "comment"
text = "Anything else you would like to tell us?"
type = "text"
max_length = 300
`;

const env = serverAndBrowser({ sites: 2, testbed: QUESTIONNAIRES });

async function exportCsv(name) {
  const r = await fetch(`${env.server.base}/api/admin/export/${name}.csv`, {
    headers: { Authorization: `Bearer ${env.server.adminToken}` },
  });
  assert.equal(r.status, 200);
  return parseCsv(await r.text());
}

for (const [size, options] of [["desktop", DESKTOP], ["phone", PHONE]]) {
  test(`a custom questionnaire set runs to the debrief at ${size} size and is exported exactly`, { timeout: 240000 }, async () => {
    const ctx = await env.browser.newContext(options);
    const page = await ctx.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(`${env.server.base}/s/${env.server.study}?PROLIFIC_PID=e2e-q-${size}`);
    const answered = [];
    const wide = [];
    const shownMissions = [];
    const end = await driveUntil(
      page,
      async (s, p) => {
        if (s.startsWith("q-")) {
          const over = await sideOverflow(p);
          if (over > 0) wide.push(`${s}: ${over} px`);
          if (s === "q-mood") shownMissions.push((await p.evaluate(() => window.tavaState())).mission);
        }
        return false;
      },
      { answered }
    );
    assert.equal(end, "debrief");
    await page.getByRole("button", { name: /return to the recruitment site/i }).waitFor();
    assert.deepEqual(wide, [], "no questionnaire page scrolls sideways");
    assert.deepEqual(errors, []);
    const ids = answered.map((a) => a.id);
    assert.deepEqual(ids, ["demographics", "mood", "muir", "reliance", "tlx", "mood", "muir", "reliance", "tlx", "mood", "muir", "reliance", "tlx", "feedback"]);
    assert.deepEqual(shownMissions, [1, 2, 3]);

    const st = await page.evaluate(() => window.tavaState());
    const me = (rows) => rows.filter((r) => r.participant === st.participant);
    // questionnaires.csv: every answer as given, with the place it was shown at
    const q = me(await exportCsv("questionnaires"));
    let mission = 0;
    for (const a of answered) {
      if (a.id === "mood") mission++;
      const m = a.id === "demographics" || a.id === "feedback" ? "" : String(mission);
      a.order.forEach((item, k) => {
        const row = q.find((r) => r.instrument === a.id && r.item === item && r.mission === m);
        assert.ok(row, `${a.id}.${item} (mission ${m}) exported`);
        assert.equal(row.response, String(a.answers[item]), `${a.id}.${item}`);
        assert.equal(row.position, String(k + 1), `${a.id}.${item} shown at ${k + 1}`);
      });
    }
    assert.equal(q.filter((r) => r.instrument !== "preference").length, answered.reduce((n, a) => n + a.order.length, 0));
    // missions.csv: the mood score per mission, mean of calm and the reverse-coded tense (0 + 10 − x)
    const missions = me(await exportCsv("missions"));
    assert.equal(missions.length, 3);
    const moods = answered.filter((a) => a.id === "mood");
    missions.forEach((row, k) => {
      const a = moods[+row.mission - 1].answers;
      assert.equal(+row.mood_calm, (a.calm + (10 - a.tense)) / 2, `mood_calm of mission ${row.mission}`);
      assert.ok(row.tlx_mental !== "" && row.muir_trust !== "", "the battery's scores are there too");
    });
    // participants.csv: the pre-experiment and end answers in their columns
    const people = me(await exportCsv("participants"));
    assert.equal(people.length, 1);
    const demo = answered[0].answers, fb = answered[answered.length - 1].answers;
    assert.equal(people[0].demographics_age, String(demo.age));
    assert.equal(people[0].demographics_nationality, demo.nationality);
    assert.equal(people[0].feedback_best, fb.best);
    assert.equal(people[0].feedback_comment, fb.comment);
    assert.equal(people[0].device, size === "phone" ? "phone" : "desktop");
    await ctx.close();
  });
}
