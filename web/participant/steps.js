/* tava — the participant page's step screens, each registered under the server's step names (page.js:
 * register(names, timeline); app.js runs them in one loop that asks GET /api/state after every answer): consent,
 * demographics, instructions with the practice site and the comprehension check, mission start, site/trust (the
 * site plugin and its host), the post-mission questionnaires, debrief/done, declined. Classic script. */
(function () {
  "use strict";
  const S = window.TavaSession;
  const { esc } = S;
  const { HttpError } = window.TavaNet;
  const { register, at, cfg, sliderStep, onSliderStep, world, timing, task, missionInfo, missionCount, fill, card, labelSlider } =
    window.TavaPage;
  const { questionnairePages, beforeBox, sendAnswers, answersOf, forgetAnswers, count } = window.TavaPage;

  // ---------- the site's host: what the site plugin asks of the server ----------
  let lastTrust = null;
  const host = {
    get texts() {
      return S.texts;
    },
    world,
    timing,
    task,
    missionCount,
    getSite: (m, i) => S.api("GET", `/api/missions/${m}/sites/${i}`),
    async postChoice(m, i, body, prompt) {
      const r = await S.api("POST", `/api/missions/${m}/sites/${i}/choice`, body);
      S.store.set(`choice.${m}.${i}`, { action: body.action, outcome: r });
      return r;
    },
    async recoverChoice(m, i, prompt) {
      const cur = (S.state && S.state.current) || {};
      const src = Object.assign({}, cur.outcome || {}, cur.choice && typeof cur.choice === "object" ? cur.choice : {}, cur);
      let action = src.action != null ? +src.action : typeof cur.choice === "number" ? cur.choice : null;
      let outcome = src.threat != null ? src : null;
      const cached = S.store.get(`choice.${m}.${i}`);
      if (cached) {
        if (action == null) action = cached.action;
        if (!outcome) outcome = cached.outcome;
      }
      if (!outcome && action != null) {
        try {
          outcome = await S.api("POST", `/api/missions/${m}/sites/${i}/choice`, { action, decision_ms: 0 });
        } catch (e) {
          outcome = null;
        }
      }
      return { action, outcome };
    },
    async postTrust(m, i, value) {
      const body = { trust_report: onSliderStep(value) / 100 };
      for (;;) {
        try {
          const r = await S.api("POST", `/api/missions/${m}/sites/${i}/trust`, body);
          S.store.del(`choice.${m}.${i}`);
          return r;
        } catch (e) {
          // the server's clock says the wait is not over yet (this page's clock ran a little fast): its rest
          if (!(e instanceof HttpError && e.code === "too_early")) throw e;
          await window.TavaNet.sleep(Math.max(50, +e.body.ms_left || 0));
        }
      }
    },
    // The ms left of the stored choice's real wait when the page loaded at the trust step (server clock).
    waitLeft() {
      const cur = (S.state && S.state.current) || {};
      return Math.max(0, +cur.wait_ms_left || 0);
    },
    lastTrust() {
      const cur = (S.state && S.state.current) || {};
      let v = lastTrust;
      if (v == null && cur.last_trust_report != null) v = cur.last_trust_report * 100;
      if (v == null) v = S.store.get(`trust.${S.state.mission}`);
      if (v == null) v = 50;
      return onSliderStep(v);
    },
    sliderStep,
    setLastTrust(v) {
      lastTrust = v;
      if (S.state) S.store.set(`trust.${S.state.mission}`, v);
    },
  };

  // Who runs the study ([testbed] contact, institution, ethics_approval), under the consent text.
  const researcher = () => {
    const c = cfg();
    const rows = [
      [S.texts.researcher.institution, c.institution],
      [S.texts.researcher.contact, c.contact],
      [S.texts.researcher.ethics, c.ethics_approval],
    ].filter(([, v]) => v);
    return rows.length
      ? `<dl class="tava-researcher">${rows.map(([k, v]) => `<dt>${esc(k)}</dt><dd>${esc(v)}</dd>`).join("")}</dl>`
      : "";
  };
  // consent
  register(["consent"], [
    {
      type: jsPsychHtmlButtonResponse,
      stimulus: () => card(`${S.takeNotice()}<h1>${esc(S.texts.consent.heading)}</h1>${S.texts.consent.body}${researcher()}`, "consent"),
      choices: () => [S.texts.consent.accept, S.texts.consent.decline],
      button_html: (choice, i) => `<button class="tava-btn ${i === 0 ? "primary" : ""}">${esc(choice)}</button>`,
      data: { tava: "consent" },
      on_finish: (d) => S.send("/api/consent", { accept: d.response === 0 }),
    },
  ]);

  // pre-experiment questionnaires (the demographics step)
  register(["demographics"], [
    questionnairePages("pre-experiment", (q, page) => `${beforeBox("questions", page)}${page === 0 ? S.takeNotice() : ""}`),
    sendAnswers("pre-experiment", () => "/api/demographics"),
  ]);

  // instructions, practice site, comprehension check
  let comprehensionWrong = null;
  let practiceDone = false;
  // The practice site runs on the page only. A task other than the paper's: the threat is there, and what the site
  // costs is left to the mission's sites (the page has no cost tables).
  const practiceData = () => {
    const w = world();
    const tk = task();
    if (!tk.paper) {
      const budgets = Object.fromEntries(tk.objectives.map((o) => [o.id, o.display === "bar" ? o.budget : 0]));
      return { prompt: { after_scan: 0.7, recommendation: tk.actions.length - 1, world: budgets }, outcomes: tk.actions.map(() => ({ threat: 1 })) };
    }
    return {
      prompt: {
        after_scan: 0.7,
        recommendation: 1,
        search_time_s: { alone: w.search_time_s, armored: w.search_time_s + w.deploy_time_s },
        health: w.start_health,
        time_s: 0,
      },
      outcomes: {
        1: { threat: 1, health: w.start_health, time_s: w.search_time_s + w.deploy_time_s, health_lost: 0, time_taken_s: w.search_time_s + w.deploy_time_s },
        0: { threat: 1, health: w.start_health - w.health_loss, time_s: w.search_time_s, health_lost: w.health_loss, time_taken_s: w.search_time_s },
      },
    };
  };
  register(["instructions"], [
    {
      type: jsPsychInstructions,
      pages: () => {
        const pages = S.texts.instructions.map((p) => fill(p));
        if (comprehensionWrong) {
          const nums = comprehensionWrong
            .map((id) => S.texts.comprehension.findIndex((q) => q.id === id) + 1)
            .filter((k) => k > 0);
          const which = nums.length ? ` (question${nums.length > 1 ? "s" : ""} ${nums.join(" and ")})` : "";
          pages[0] = `<p class="tava-notice" role="alert">${esc(S.texts.comprehension_wrong.replace(/\.\s/, `${which}. `))}</p>` + pages[0];
        }
        return pages.map((p, k) => card(beforeBox("instructions", k, pages.length) + p));
      },
      show_clickable_nav: true,
      allow_backward: true,
      allow_keys: false,
      button_label_previous: "Back",
      button_label_next: "Next",
      data: { tava: "instructions" },
    },
    {
      conditional_function: () => !practiceDone,
      timeline: [
        {
          type: jsPsychHtmlButtonResponse,
          stimulus: () => card(beforeBox("practice") + fill(task().paper ? S.texts.practice_intro : S.texts.practice_intro_task), "practice_intro"),
          choices: ["Start the practice"],
          button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
        },
        {
          type: window.TavaSitePlugin,
          practice: true,
          mission: 0,
          site: 1,
          n: 6,
          seed: 7,
          practice_data: practiceData,
          host: () => host,
          on_finish: () => {
            practiceDone = true;
            lastTrust = null;
          },
        },
      ],
    },
    {
      type: jsPsychSurveyMultiChoice,
      preamble: () =>
        card(`${beforeBox("check")}<h1>Quick check</h1><p>Please answer these ${count(S.texts.comprehension.length)} questions. They make sure the task is clear.</p>`),
      questions: () =>
        S.texts.comprehension.map((q) => ({ prompt: q.prompt, name: q.id, options: q.options.map((o) => o.label), required: true })),
      button_label: "Check my answers",
      data: { tava: "comprehension" },
      on_finish: async (d) => {
        const answers = {};
        for (const q of S.texts.comprehension) {
          const label = d.response[q.id];
          const o = q.options.find((x) => x.label === label);
          answers[q.id] = o ? o.value : label;
        }
        const r = await S.send("/api/instructions", { comprehension: answers });
        comprehensionWrong = r && r.correct === false ? r.wrong || [] : null;
      },
    },
  ]);

  // mission start: the pre-mission questionnaires, the preference (preference.js), the pre-mission trust report
  register(["mission_start"], [
    questionnairePages("pre-mission", (q, page) => (page === 0 ? `<h1>Mission ${S.state.mission} of ${missionCount()}</h1>` : "")),
    ...window.TavaPreference.nodes,
    {
      type: jsPsychHtmlSliderResponse,
      stimulus: () => card(`<h1>Mission ${S.state.mission} of ${missionCount()}</h1>${S.texts.initial_trust.prompt}`),
      // as the trust slider after each site: its ends, and between them the value it shows (not a "50" label)
      labels: () => [
        "0 — " + S.texts.initial_trust.left,
        '<output class="range-out" for="jspsych-html-slider-response-response">50</output>',
        S.texts.initial_trust.right + " — 100",
      ],
      min: 0,
      max: 100,
      step: () => sliderStep(),
      slider_start: 50,
      require_movement: true,
      slider_width: 520,
      button_label: "Start the mission",
      data: { tava: "initial_trust" },
      on_load: labelSlider("Trust in the agent's recommendations, 0 to 100"),
      on_finish: async (d) => {
        const m = S.state.mission;
        lastTrust = d.response;
        S.store.set(`trust.${m}`, d.response);
        await S.send(
          `/api/missions/${m}/start`,
          Object.assign(window.TavaPreference.body(), { initial_trust: d.response / 100, questionnaires: answersOf("pre-mission") })
        );
        window.TavaPreference.forget();
        forgetAnswers("pre-mission", m);
      },
    },
  ]);

  // one search site
  register(["site", "trust"], [
    {
      type: window.TavaSitePlugin,
      mission: () => S.state.mission,
      site: () => S.state.site,
      n: () => missionInfo(S.state.mission).sites,
      seed: () => missionInfo(S.state.mission).layout_seed,
      resume: () => S.state.step,
      host: () => host,
      data: { tava: "site" },
      on_finish: () => S.refresh(),
    },
  ]);

  // post-mission questionnaires. Where the participant is: the mission, the question page, and the whole study's
  // progress (each mission an equal share: its sites 85 %, its question pages together 15 %; the pages before the
  // first mission not counted).
  function progressBox(page, pages) {
    const M = missionCount();
    const m = Math.min(Math.max(+S.state.mission || 1, 1), M);
    const pct = Math.round((100 * (m - 1 + 0.85 + (0.15 * page) / Math.max(pages, 1))) / M);
    return `<div class="tava-progress">
        <p class="tava-progress-where"><b>Mission ${m} of ${M}</b> · questions about this mission, page ${page + 1} of ${pages}</p>
        <div class="tava-progress-bar" role="progressbar" aria-label="Your progress through the whole study" aria-valuemin="0"
          aria-valuemax="100" aria-valuenow="${pct}" aria-valuetext="about ${pct}% done"><div style="width:${pct}%"></div></div>
        <p class="tava-progress-pct">Whole study: about ${pct}% done</p>
      </div>`;
  }
  // The mission's end before its questionnaires: what the server stored (GET /api/state: current.mission_end, as
  // missions.csv has it), once per mission (kept in this browser when Continue is pressed).
  const missionEnd = () => (S.state && S.state.current && S.state.current.mission_end) || null;
  const endKey = () => `ended.${S.state.mission}`;
  function missionEndHtml() {
    const e = missionEnd();
    const tk = task();
    const rows = tk.objectives
      .filter((o) => e.end && e.end[o.id] != null)
      .map((o) => {
        const what = o.display === "bar" ? `${o.label} left` : o.display === "clock" && tk.paper ? "Mission time used" : `${o.label} used`;
        return `<tr><th scope="row">${esc(what)}</th><td>${esc(window.TavaTask.meterText(o, e.end[o.id]))}</td></tr>`;
      });
    rows.push(`<tr><th scope="row">Threats met</th><td>${esc(`${e.threats} of ${e.sites} sites`)}</td></tr>`);
    rows.push(`<tr><th scope="row">Score</th><td>${esc(`${Math.round(e.performance)} of 100`)}</td></tr>`);
    const weighs = tk.paper ? "the health you kept and the mission time you saved" : `what you kept of ${window.TavaTask.namesText(tk)}`;
    return `<h1>Mission ${S.state.mission} of ${missionCount()} complete</h1><p>${esc(S.texts.mission_end.intro)}</p>
      <table class="recap mission-end" aria-label="How the mission went">${rows.join("")}</table>
      <p class="tava-muted">${esc(`The score weighs ${weighs} by what you said mattered to you before the mission (100: nothing lost, no time used).`)}</p>
      <p>${esc(S.texts.mission_end.next)}</p>`;
  }
  register(["questionnaire"], [
    {
      conditional_function: () => missionEnd() != null && !S.store.get(endKey()),
      timeline: [
        {
          type: jsPsychHtmlButtonResponse,
          stimulus: () => card(missionEndHtml(), "mission_end"),
          choices: () => [S.texts.mission_end.button],
          button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
          data: { tava: "mission_end" },
          on_finish: () => S.store.set(endKey(), 1),
        },
      ],
    },
    questionnairePages(
      "post-mission",
      (q, page, pages) =>
        `${progressBox(page, pages)}${page === 0 ? `${S.takeNotice()}<h1>Mission ${S.state.mission} of ${missionCount()} complete</h1>` : ""}`
    ),
    sendAnswers("post-mission", () => `/api/missions/${S.state.mission}/questionnaire`),
  ]);

  // debrief, completion redirect, and the terminal screens
  let redirectUrl = null;
  let completionCode = null;
  const codeBox = () =>
    completionCode
      ? `<div class="tava-code" role="status"><p>${esc(S.texts.completion_code)}</p><p class="tava-code-value"><b>${esc(completionCode)}</b></p></div>`
      : "";
  register(["debrief", "done"], [
    questionnairePages("end", () => "", () => at("debrief")),
    {
      type: jsPsychCallFunction,
      async: true,
      func: (done) => {
        S.api("POST", "/api/complete", at("debrief") ? answersOf("end") : {})
          .then((r) => {
            forgetAnswers("end", 0);
            redirectUrl = (r && r.redirect_url) || null;
            completionCode = (r && r.completion_code) || null;
            return S.refresh().catch(() => {});
          })
          .catch(() => {
            redirectUrl = null;
          })
          .then(() => done());
      },
    },
    {
      type: jsPsychHtmlButtonResponse,
      stimulus: () =>
        card(`${S.texts.debrief}${codeBox()}${redirectUrl ? "" : `<p class="tava-muted">${esc(S.texts.debrief_close)}</p>`}`, "debrief"),
      choices: () => (redirectUrl ? [S.texts.debrief_redirect] : []),
      button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
      on_finish: () => {
        if (redirectUrl) location.href = redirectUrl;
      },
    },
  ]);
  // Declined (the consent, or screened out by [testbed] comprehension_attempts: current.screened_out): the
  // screened-out code and its completion URL when the study has them (the server gives them only at this step).
  const declinedEnd = () => (S.state && S.state.current) || {};
  register(["declined"], [
    {
      type: jsPsychHtmlButtonResponse,
      stimulus: () => {
        completionCode = declinedEnd().completion_code || null;
        return card(`${declinedEnd().screened_out ? S.texts.screened_out : S.texts.declined}${codeBox()}`, "declined");
      },
      choices: () => (declinedEnd().redirect_url ? [S.texts.debrief_redirect] : []),
      button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
      on_finish: () => {
        if (declinedEnd().redirect_url) location.href = declinedEnd().redirect_url;
      },
    },
  ]);
})();
