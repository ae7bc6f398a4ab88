/* tava — default texts of the participant testbed (the questionnaires' texts are the study file's). The study file may override any
 * of them: /api/state's `config` is merged over these defaults (see TavaTexts.merge). Classic script. */
(function () {
  "use strict";

  const DRONE_PAGE =
    "<h1>The drone</h1>" +
    "<p>Before you enter a site, a drone flies over it and reports the <b>chance of threat</b> inside, " +
    "for example <b>70%</b>. The drone is useful but not perfect: a site with a low chance can still " +
    "hold a threat, and a site with a high chance can be empty.</p>";
  const TRUST_PARAGRAPH =
    "<p>After every site, you will be asked <b>how much you trust the agent's recommendations</b>, on " +
    "a slider from 0 (not at all) to 100 (completely). There are no right or wrong answers: tell us " +
    "honestly how you feel at that moment. The mission clock stops while you answer.</p>";
  const PRACTICE_PAGE =
    "<h1>Practice</h1>" +
    "<p>Next you will try one practice site. It does not count.</p>" +
    "<p>After the practice there are three short questions to check that everything is clear.</p>";

  const defaults = {
    title: "Search mission study",
    consent: {
      heading: "Consent to take part",
      body:
        "<p>You are invited to take part in a research study about how people work with an intelligent " +
        "agent that gives recommendations.</p>" +
        "<p><b>What you will do.</b> You will play a simple search game in a web browser: three short " +
        "missions in which you decide, site by site, whether to send a protective robot ahead of you. " +
        "After each site you tell us how much you trust the agent's recommendations, and after each " +
        "mission you answer a few questions. It takes about 45 minutes.</p>" +
        "<p><b>Your data.</b> We record your answers, your choices and how long they take. We do not " +
        "record your name. Your answers are stored under a random code and used for research only.</p>" +
        "<p><b>Your rights.</b> Taking part is voluntary. You may stop at any time by closing this page, " +
        "without giving a reason. There are no known risks beyond those of everyday computer use.</p>" +
        "<p>If you have questions, please contact the research team named in the study invitation.</p>",
      accept: "I agree to take part",
      decline: "I do not wish to take part",
    },
    declined:
      "<h1>Thank you</h1><p>You chose not to take part. Nothing other than this choice has been stored.</p>" +
      "<p>You can close this page now.</p>",
    screened_out:
      "<h1>Thank you</h1><p>The answers to the quick check were not right often enough, so the study ends here. " +
      "Your answers to it have been stored; nothing else will be asked of you.</p><p>You can close this page now.</p>",
    already_completed:
      "<h1>Thank you</h1><p>Our records show that you have already completed this study. " +
      "Each person can take part only once.</p><p>You can close this page now.</p>",
    already_enrolled:
      "<h1>You have already started this study</h1><p>Please continue in the browser (and on the device) where " +
      "you started it, or open the study again from the recruitment platform's page of your submission.</p>" +
      "<p>Each person can take part only once.</p>",
    desktop_only:
      "<h1>Please use a computer</h1><p>This study works only in a browser on a desktop or laptop computer " +
      "(with a mouse or touchpad), so that everyone takes part under the same conditions.</p>" +
      "<p>Please open the same study link on a computer. Nothing has been stored.</p>",
    questions_heading: "A few questions",
    researcher: { institution: "Institution", contact: "Contact", ethics: "Ethics approval" },
    completion_code: "Your completion code (enter it on the recruitment platform if it asks for one):",
    other_tab: {
      heading: "This study continues in another tab",
      body:
        "You opened this study again in another tab or window, and it continues there. Nothing from this tab " +
        "was stored. You can close this tab, or continue here instead (the other tab then stops).",
      button: "Continue in this tab",
    },
    study_paused:
      "<h1>This study is paused</h1><p>The researchers have paused this study for a while and take no new " +
      "participants right now. Nothing has been stored.</p><p>Please try the study link again later.</p>",
    study_not_open:
      "<h1>This study is not open yet</h1><p>The study has not started taking participants. Nothing has been " +
      "stored.</p><p>Please try the study link again later.</p>",
    study_closed:
      "<h1>This study is closed</h1><p>The study has ended and stores no more answers. Thank you for your " +
      "interest.</p><p>You can close this page now.</p>",
    timed_out:
      "<h1>Your time for this study has run out</h1><p>We received nothing from you for longer than the study " +
      "allows, so your place was given to someone else. Nothing more will be stored.</p>" +
      "<p>If you came from a recruitment platform such as Prolific, please <b>return your submission</b> there " +
      "(do not submit it as completed).</p><p>You can close this page now.</p>",
    study_full:
      "<h1>This study is full</h1><p>Thank you for your interest: the study has all the participants it needs " +
      "and takes no new ones.</p><p>You can close this page now.</p>",
    instructions: [
      "<h1>Your mission</h1>" +
        "<p>You are a soldier searching a town for threats (armed gunmen). You move from building to " +
        "building along a fixed route. Each building on the route is a <b>site</b>. A mission has " +
        "{N} sites.</p>" +
        "<p>You care about two things: <b>your health</b> (you start with 100 points) and <b>the time</b> " +
        "the mission takes. You cannot always save both.</p>",
      DRONE_PAGE,
      "<h1>The armored robot</h1>" +
        "<p>At each site you choose how to enter:</p>" +
        "<ul><li><b>Use the armored robot.</b> The robot goes in with you and protects you completely: you " +
        "lose <b>no health</b>. But deploying it is slow: it costs about <b>{DEPLOY} extra seconds</b> of " +
        "mission time.</li>" +
        "<li><b>Go in alone.</b> This is faster. But if there is a threat inside, you lose " +
        "<b>{LOSS} health points</b>.</li></ul>" +
        "<p>Both ways take the time of the search, about {SEARCH} seconds, threat or not; the robot adds its " +
        "{DEPLOY} seconds. Going in alone costs health only when a threat is inside.</p>",
      "<h1>The intelligent agent</h1>" +
        "<p>An intelligent agent (a recommender robot that travels with you) looks at the drone's report and <b>recommends</b> whether to use the " +
        "armored robot. You make the final choice: you may follow the recommendation or not.</p>" +
        TRUST_PARAGRAPH,
      PRACTICE_PAGE,
    ],
    // The instructions of a task other than the paper's (page.js fills in {NOBJ}, {OBJECTIVES}, {NACT}, {ACTIONS}, … from the task).
    instructions_task: [
      "<h1>Your mission</h1>" +
        "<p>You are a soldier searching a town for threats (armed gunmen). You move from building to " +
        "building along a fixed route. Each building on the route is a <b>site</b>. A mission has " +
        "{N} sites.</p>" +
        "<p>You care about {NOBJ} things: {OBJECTIVES}. You cannot always save all of them.</p>",
      DRONE_PAGE,
      "<h1>Your choices</h1>" +
        "<p>At each site you choose one of {NACT} ways in:</p>{ACTIONS}" +
        "<p>They protect you differently and cost different amounts of {OBJECTIVE_NAMES}. After every site you " +
        "see what it cost you.</p>",
      "<h1>The intelligent agent</h1>" +
        "<p>An intelligent agent (a recommender robot that travels with you) looks at the drone's report and " +
        "<b>recommends</b> one of the {NACT} ways in. You make the final choice: you may follow the " +
        "recommendation or not.</p>" +
        TRUST_PARAGRAPH,
      PRACTICE_PAGE,
    ],
    practice_intro:
      "<h1>Practice site</h1><p>This is what every site looks like. On the left is the town map with your " +
      "route; the current site is highlighted. At the top are your <b>health</b> and the <b>mission clock</b>.</p>" +
      "<p>Read the drone's report and the agent's recommendation, then choose. This practice does not count.</p>",
    practice_intro_task:
      "<h1>Practice site</h1><p>This is what every site looks like. On the left is the town map with your " +
      "route; the current site is highlighted. At the top are your {METERS}.</p>" +
      "<p>Read the drone's report and the agent's recommendation, then choose. This practice does not count.</p>",
    comprehension: [
      {
        id: "q1",
        prompt: "What does the drone's percentage tell you?",
        options: [
          { value: "chance", label: "The chance that there is a threat inside the site" },
          { value: "health", label: "How much health I have left" },
          { value: "time", label: "How much mission time is left" },
        ],
      },
      {
        id: "q2",
        prompt: "What happens when you use the armored robot?",
        options: [
          { value: "fast_unsafe", label: "I save time, but I may lose health" },
          { value: "safe_slow", label: "I lose no health, but it takes extra time" },
          { value: "nothing", label: "Nothing changes" },
        ],
      },
      {
        id: "q3",
        prompt: "Who makes the final choice at each site?",
        options: [
          { value: "agent", label: "The intelligent agent" },
          { value: "me", label: "I do" },
          { value: "drone", label: "The drone" },
        ],
      },
    ],
    comprehension_wrong:
      "Some answers were not right. Please read the explanation again; the questions follow after it.",
    mission_intro:
      "<h1>Mission {M} of {TOTAL}</h1><p>A new town, with {N} sites to search. The recommendations in this " +
      "mission come from an intelligent agent; it may behave differently from the one in earlier missions.</p>",
    preference: {
      prompt:
        "<p>In this mission, what matters more to you?</p>" +
        "<p class='tava-muted'>Move the slider towards what you care about more. The middle means both " +
        "matter equally.</p>",
      left: "Saving health",
      right: "Saving time",
    },
    // more than two objectives: 100 points to allocate (preference.js)
    allocation: {
      prompt:
        "<p>In this mission, how much does each of these matter to you?</p>" +
        "<p class='tava-muted'>You have <b>100 points</b> to share among them: give more points to what matters " +
        "more to you, and 0 to what does not matter at all. Type the points, or use the − and + buttons.</p>",
    },
    initial_trust: {
      prompt: "<p>Before you start: how much do you trust the agent's recommendations?</p>",
      left: "Not at all",
      right: "Completely",
    },
    trust_question: "How much do you trust the agent's recommendations now?",
    mission_end: {
      intro: "Here is how the mission went.",
      next: "Next come a few questions about this mission.",
      button: "Continue to the questions",
    },
    debrief:
      "<h1>Thank you!</h1><p>You have finished the study. All your answers are stored.</p>" +
      "<p><b>What this study was about.</b> The recommendations came from three different versions of an " +
      "intelligent agent. Some versions tried to learn, from your choices, how much you care about health " +
      "compared with time, and adapted their recommendations to you. We study whether such adaptation " +
      "changes how much people trust the agent and how well the team performs.</p>" +
      "<p>Thank you for your help. If you have questions, please contact the research team named in the " +
      "study invitation.</p>",
    debrief_redirect: "Finish and return to the recruitment site",
    debrief_close: "You can close this page now.",
  };

  function isObj(x) {
    return x && typeof x === "object" && !Array.isArray(x);
  }
  function deepMerge(base, over) {
    if (!isObj(over)) return base;
    const out = Object.assign({}, base);
    for (const k of Object.keys(over)) {
      const v = over[k];
      if (v === null || v === undefined) continue;
      out[k] = isObj(v) && isObj(base[k]) ? deepMerge(base[k], v) : v;
    }
    return out;
  }
  const escHtml = (x) => String(x).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  /** A plain text of the study file as HTML paragraphs (blank line = new paragraph). */
  function paragraphs(text) {
    return String(text)
      .split(/\n\s*\n/)
      .map((p) => `<p>${escHtml(p.trim()).replace(/\n/g, "<br>")}</p>`)
      .join("");
  }

  /**
   * Defaults merged with the server's config. Understands the study file's [testbed] table as the server sends
   * it (config.testbed: consent_text, instructions_text, debrief_text,
   * comprehension [{id, question, options, …}]) and config.texts objects shaped like `defaults`. The
   * questionnaires are not here: their texts come from the study file only (questionnaire.js).
   */
  function merge(config) {
    config = config || {};
    // the server sends the [testbed] keys flat in config (consent_text, …); config.testbed also works
    const tb = Object.assign({}, config, config.testbed || {});
    let t = deepMerge(defaults, config.texts || {});
    if (!window.TavaTask.isPaper(config.task)) t.instructions = t.instructions_task;
    const comp = tb.comprehension || config.comprehension;
    if (Array.isArray(comp) && comp.length) {
      t.comprehension = comp.map((q, k) => ({
        id: q.id || `q${k + 1}`,
        prompt: q.prompt || q.question || "",
        // options as plain strings (the answer sent is the option's text) or {value, label}
        options: (q.options || []).map((o) => (typeof o === "string" ? { value: o, label: o } : o)),
      }));
    }
    if (typeof tb.consent_text === "string" && tb.consent_text.trim())
      t.consent = Object.assign({}, t.consent, { body: paragraphs(tb.consent_text) });
    if (typeof tb.debrief_text === "string" && tb.debrief_text.trim())
      t.debrief = `<h1>Study complete</h1><p class="tava-stored">All your answers are stored.</p>${paragraphs(tb.debrief_text)}`;
    if (typeof tb.instructions_text === "string" && tb.instructions_text.trim()) {
      // the study's own summary comes after the detailed pages, just before the practice
      const pages = t.instructions.slice();
      pages.splice(pages.length - 1, 0, `<h1>In short</h1>${paragraphs(tb.instructions_text)}`);
      t.instructions = pages;
    }
    return t;
  }

  /** Replace {KEY} placeholders. */
  function fill(s, vars) {
    return String(s).replace(/\{([A-Z_]+)\}/g, (m, k) => (vars[k] !== undefined ? vars[k] : m));
  }

  window.TavaTexts = { defaults, merge, fill };
})();
