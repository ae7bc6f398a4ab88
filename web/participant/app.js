/* tava — the participant testbed: a jsPsych 8 timeline driven by the server's state.
 * The server is the source of truth: on load the page asks GET /api/state and runs the step it names; every
 * answer is POSTed as it is given, then the state is asked again. One outer loop holds one conditional
 * sub-timeline per step, so a reload at any point resumes at the same step and site. */
(function () {
  "use strict";
  const { request, HttpError } = window.TavaNet;

  // ---------- study, token, recruitment ids ----------
  const query = new URLSearchParams(location.search);
  const pathParts = location.pathname.split("/").filter(Boolean);
  const study = decodeURIComponent(pathParts[0] === "s" && pathParts[1] ? pathParts[1] : query.get("study") || "default");
  const TOKEN_KEY = `tava.token.${study}`;
  const RECRUIT_KEYS = ["PROLIFIC_PID", "STUDY_ID", "SESSION_ID", "workerId", "assignmentId", "hitId"];
  const recruitment = {};
  for (const k of RECRUIT_KEYS) if (query.get(k)) recruitment[k] = query.get(k);
  // A pilot link of the admin page (/s/<study>?pilot=<code>): the code makes this a pilot participant.
  const pilotCode = query.get("pilot");

  let token = null;
  try {
    token = localStorage.getItem(TOKEN_KEY);
  } catch (e) {
    /* storage blocked: the session still works until the page is closed */
  }
  let state = null;
  let texts = window.TavaTexts.merge({});
  // This page load's tab id (from the enrolment or GET /api/state?resume=1): every answer carries it; the server
  // refuses one from a tab that is no longer the newest (409 other_tab), and the page then offers to take over.
  let tab = null;
  const TAKEOVER_KEY = `tava.takeover.${study}`;

  const store = {
    key: (k) => `tava.${study}.${state ? state.participant : "?"}.${k}`,
    get(k) {
      try {
        const v = localStorage.getItem(this.key(k));
        return v == null ? null : JSON.parse(v);
      } catch (e) {
        return null;
      }
    },
    set(k, v) {
      try {
        localStorage.setItem(this.key(k), JSON.stringify(v));
      } catch (e) {
        /* ignore */
      }
    },
    del(k) {
      try {
        localStorage.removeItem(this.key(k));
      } catch (e) {
        /* ignore */
      }
    },
  };

  // An answer from a tab that is no longer the newest: the page stops and offers to continue here. The take-over
  // reloads the page, which then asks GET /api/state?resume=1&take_over=1 (a tab_taken_over event).
  function otherTab() {
    if (document.getElementById("tava-other-tab")) return;
    const box = document.createElement("div");
    box.id = "tava-other-tab";
    box.setAttribute("role", "dialog");
    box.setAttribute("aria-modal", "true");
    box.setAttribute("aria-labelledby", "tava-other-tab-title");
    box.innerHTML = `<div class="tava-card" data-screen="other_tab"><h1 id="tava-other-tab-title">${esc(texts.other_tab.heading)}</h1>
      <p>${esc(texts.other_tab.body)}</p><button type="button" class="tava-btn primary">${esc(texts.other_tab.button)}</button></div>`;
    document.body.appendChild(box);
    document.getElementById("tava-root").setAttribute("aria-hidden", "true");
    const b = box.querySelector("button");
    b.addEventListener("click", () => {
      try {
        sessionStorage.setItem(TAKEOVER_KEY, "1");
      } catch (e) {
        /* ignore: the reload then opens a new tab instead */
      }
      location.reload();
    });
    b.focus();
  }
  const never = new Promise(() => {});
  async function api(method, path, body) {
    try {
      return await request(method, path, { body, token, tab: method === "POST" ? tab : null });
    } catch (e) {
      if (e instanceof HttpError && e.code === "other_tab") {
        otherTab();
        return never;
      }
      throw e;
    }
  }

  // The token this browser stored (if any) goes along: it is what resumes this browser's participant when the
  // recruitment id is already enrolled (the server resumes by recruitment id only with it, or with the same
  // platform session id).
  async function enroll() {
    const body = { recruitment };
    if (pilotCode) body.pilot = pilotCode;
    const r = await request("POST", `/api/studies/${encodeURIComponent(study)}/enroll`, { body, token });
    token = r.token;
    if (r.tab) tab = r.tab;
    try {
      localStorage.setItem(TOKEN_KEY, token);
    } catch (e) {
      /* ignore */
    }
    return r;
  }

  // resumed: the page's first state call after a load that did not enrol its participant (a new tab id, the
  // server's tab_opened event); takeOver: after "continue here" in an older tab (tab_taken_over).
  async function refresh(resumed, takeOver) {
    state = await api("GET", resumed ? `/api/state?resume=1${takeOver ? "&take_over=1" : ""}` : "/api/state");
    if (state.tab) tab = state.tab;
    texts = window.TavaTexts.merge(state.config || {});
    return state;
  }

  /** POST an answer, then ask for the state. A 409 (already stored) or 400 still leads to a fresh state. */
  async function send(path, body) {
    let res = null;
    try {
      res = await api("POST", path, body);
    } catch (e) {
      if (!(e instanceof HttpError)) throw e;
      if (e.status === 401) return location.reload();
      if (e.status !== 409) showNotice(`The server did not accept this answer: ${e.message}. Please try again.`);
    }
    await refresh();
    return res;
  }

  // ---------- the events stream (POST /api/events; docs/data.md) ----------
  // The page's own events, queued and sent in batches of at most 50 every few seconds and at once when the tab
  // is hidden; a plain fetch (keepalive) that the participant never waits for: a failed batch is dropped, and
  // events still queued when the tab closes are lost. client_ms is the page's clock (performance.now()).
  // Screens are named as the e2e driver names them; the device is classified here (desktop, phone, tablet).
  const events = (() => {
    const queue = [];
    let stopped = false; // the server keeps no more of this participant's events (413)
    let hiddenAt = null;
    let lastScreen = null;
    let small = false;
    const where = () => {
      const at = state && (state.step === "site" || state.step === "trust");
      return at ? { mission: state.mission, site: state.site } : state && state.mission ? { mission: state.mission } : {};
    };
    function add(event, detail, place) {
      if (stopped) return;
      queue.push(Object.assign({ event, client_ms: Math.round(performance.now() * 10) / 10 }, place || where(), detail ? { detail } : {}));
      if (queue.length >= 50) flush();
    }
    function flush() {
      if (stopped || !token || !queue.length) return;
      const batch = queue.splice(0, 50);
      fetch("/api/events", {
        method: "POST",
        headers: { "Content-Type": "application/json", Authorization: "Bearer " + token },
        body: JSON.stringify({ events: batch }),
        keepalive: true,
      })
        .then((r) => {
          if (r.status === 413) stopped = true;
        })
        .catch(() => {});
      if (queue.length) flush();
    }
    function device() {
      if (!isPhoneOrTablet()) return "desktop";
      const shortSide = Math.min(window.screen.width || 0, window.screen.height || 0);
      return shortSide >= 600 ? "tablet" : "phone";
    }
    const size = () => ({ width: Math.round(window.innerWidth), height: Math.round(window.innerHeight) });
    function checkSize() {
      const now = size().width < 360;
      if (now && !small) add("too_small", size());
      small = now;
    }
    // [selector, screen name], the first present names the screen; else the card's data-screen
    const SCREENS = [
      [".trust-next", "trust"],
      [".outcome-next", "outcome"],
      [".choice-btn", "choice"],
      ["#jspsych-instructions-next", "instructions"],
      ["#jspsych-survey-multi-choice_form", "comprehension"],
      ["#jspsych-survey-likert-form", "likert"],
      ["#jspsych-survey-html-form #age", "demographics"],
      [".pref-alloc", "allocation"],
      ["#jspsych-survey-html-form .q-range", "sliders"],
      ["#jspsych-html-slider-response-response", "slider"],
    ];
    function screenName() {
      // a questionnaire of the study file (Likert, sliders, choices, text): q-<its id>, as the e2e driver names it
      const form = document.querySelector(".q-form");
      if (form && /^[A-Za-z0-9_.-]{1,62}$/.test(form.dataset.questionnaire || "")) return `q-${form.dataset.questionnaire}`;
      const hit = SCREENS.find(([sel]) => document.querySelector(sel));
      if (hit) return hit[1];
      const card = document.querySelector("[data-screen]");
      return card && /^[A-Za-z0-9_.-]{1,64}$/.test(card.dataset.screen) ? card.dataset.screen : null;
    }
    function watchScreens() {
      let pending = false;
      new MutationObserver(() => {
        if (pending) return;
        pending = true;
        requestAnimationFrame(() => {
          pending = false;
          const name = screenName();
          if (name && name !== lastScreen) add("page", { screen: name });
          if (name) lastScreen = name;
        });
      }).observe(document.getElementById("tava-root"), { childList: true, subtree: true });
    }
    function start() {
      add("load", Object.assign({ device: device() }, size()));
      checkSize();
      watchScreens();
      document.addEventListener("visibilitychange", () => {
        if (document.visibilityState === "hidden") {
          hiddenAt = performance.now();
          add("hidden");
          flush();
        } else if (hiddenAt != null) {
          add("visible", { hidden_ms: Math.round(performance.now() - hiddenAt) });
          hiddenAt = null;
          flush();
        }
      });
      let timer = null;
      window.addEventListener("resize", () => {
        clearTimeout(timer);
        timer = setTimeout(() => {
          add("resize", size());
          checkSize();
        }, 500);
      });
      setInterval(flush, 5000);
      flush();
    }
    return { start, flush };
  })();
  window.tavaEvents = events; // for the end-to-end tests: flush() sends what is queued

  // ---------- helpers ----------
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  const cfg = () => (state && state.config) || {};
  // The protocol's step names come from the server (GET /api/state: steps, in order): each screen names the
  // steps it shows (screenFor), a name the server does not have is reported (the page and the server
  // disagree), and a step without a screen gets the "one moment" screen.
  const steps = () => ((state && state.steps) || []).map((s) => s.step);
  const screens = new Set();
  const reported = new Set();
  const at = (...names) => {
    const known = steps();
    for (const n of names) {
      if (known.length && !known.includes(n) && !reported.has(n)) {
        reported.add(n);
        console.error(`tava: the server has no step '${n}'`);
      }
    }
    return names.includes(state.step);
  };
  const screenFor = (...names) => {
    names.forEach((n) => screens.add(n));
    return () => at(...names);
  };
  // The trust slider's step (0..100 scale) is the study's slider_step (0..1), from the server.
  const sliderStep = () => {
    const st = +cfg().trust_slider_step;
    return st > 0 && st <= 1 ? Math.round(st * 100 * 1e9) / 1e9 : 2;
  };
  const onSliderStep = (v) => Math.min(100, Math.max(0, Math.round(Math.round(v / sliderStep()) * sliderStep() * 1e9) / 1e9));
  const world = () => {
    const c = cfg();
    const w = Object.assign({ start_health: 100, health_loss: 5, search_time_s: 20, deploy_time_s: 15 }, c.world || {});
    if (c.start_health != null) w.start_health = +c.start_health;
    if (c.health_loss != null) w.health_loss = +c.health_loss;
    const st = c.search_time_s;
    if (st && typeof st === "object") {
      if (st.alone != null) w.search_time_s = +st.alone;
      if (st.armored != null && st.alone != null) w.deploy_time_s = +st.armored - +st.alone;
    } else if (st != null) w.search_time_s = +st;
    return w;
  };
  // The real waits of a site, from the study file ([testbed] deploy_wait_s, search_wait_s) through /api/state.
  const timing = () => {
    const tm = cfg().timing || {};
    return { robot_ms: +tm.robot_ms || 0, search_ms: +tm.search_ms || 0 };
  };
  // The study's task (task.js): objectives and actions in the task's order, the paper's when the server sends none.
  const task = () => window.TavaTask.from(cfg(), world(), timing());
  const missions = () => (state && state.missions) || [];
  const missionInfo = (m) => missions().find((x) => +x.position === +m) || missions()[m - 1] || { sites: 40, layout_seed: m };
  const missionCount = () => missions().length || 3;
  const count = (k) => ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"][k] || String(k);
  const vars = () => {
    const tk = task();
    return {
      N: missionInfo(state.mission || 1).sites,
      DEPLOY: world().deploy_time_s,
      LOSS: world().health_loss,
      M: state.mission,
      TOTAL: missionCount(),
      NOBJ: count(tk.objectives.length),
      NACT: count(tk.actions.length),
      OBJECTIVES: window.TavaTask.objectivesHtml(tk),
      OBJECTIVE_NAMES: esc(window.TavaTask.namesText(tk)),
      ACTIONS: window.TavaTask.actionsHtml(tk),
      METERS: window.TavaTask.metersNamesHtml(tk),
    };
  };
  const fill = (s) => window.TavaTexts.fill(s, vars());

  let notice = null;
  function showNotice(msg) {
    notice = msg;
  }
  function takeNotice() {
    const n = notice;
    notice = null;
    return n ? `<p class="tava-notice" role="alert">${esc(n)}</p>` : "";
  }

  // ---------- the site's host: what the site plugin asks of the server ----------
  let lastTrust = null;
  const host = {
    get texts() {
      return texts;
    },
    world,
    timing,
    task,
    missionCount,
    getSite: (m, i) => api("GET", `/api/missions/${m}/sites/${i}`),
    async postChoice(m, i, body, prompt) {
      const r = await api("POST", `/api/missions/${m}/sites/${i}/choice`, body);
      store.set(`choice.${m}.${i}`, { action: body.action, outcome: r });
      return r;
    },
    async recoverChoice(m, i, prompt) {
      const cur = (state && state.current) || {};
      const src = Object.assign({}, cur.outcome || {}, cur.choice && typeof cur.choice === "object" ? cur.choice : {}, cur);
      let action = src.action != null ? +src.action : typeof cur.choice === "number" ? cur.choice : null;
      let outcome = src.threat != null ? src : null;
      const cached = store.get(`choice.${m}.${i}`);
      if (cached) {
        if (action == null) action = cached.action;
        if (!outcome) outcome = cached.outcome;
      }
      if (!outcome && action != null) {
        try {
          outcome = await api("POST", `/api/missions/${m}/sites/${i}/choice`, { action, decision_ms: 0 });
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
          const r = await api("POST", `/api/missions/${m}/sites/${i}/trust`, body);
          store.del(`choice.${m}.${i}`);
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
      const cur = (state && state.current) || {};
      return Math.max(0, +cur.wait_ms_left || 0);
    },
    lastTrust() {
      const cur = (state && state.current) || {};
      let v = lastTrust;
      if (v == null && cur.last_trust_report != null) v = cur.last_trust_report * 100;
      if (v == null) v = store.get(`trust.${state.mission}`);
      if (v == null) v = 50;
      return onSliderStep(v);
    },
    sliderStep,
    setLastTrust(v) {
      lastTrust = v;
      if (state) store.set(`trust.${state.mission}`, v);
    },
  };

  // ---------- jsPsych ----------
  const jsPsych = initJsPsych({
    display_element: "tava-root",
    show_progress_bar: false,
    on_trial_start: () => window.scrollTo(0, 0),
  });

  const card = (html, screen) => `<div class="tava-card"${screen ? ` data-screen="${screen}"` : ""}>${html}</div>`;

  // Who runs the study ([testbed] contact, institution, ethics_approval), under the consent text.
  const researcher = () => {
    const c = cfg();
    const rows = [
      [texts.researcher.institution, c.institution],
      [texts.researcher.contact, c.contact],
      [texts.researcher.ethics, c.ethics_approval],
    ].filter(([, v]) => v);
    return rows.length
      ? `<dl class="tava-researcher">${rows.map(([k, v]) => `<dt>${esc(k)}</dt><dd>${esc(v)}</dd>`).join("")}</dl>`
      : "";
  };
  // consent
  const consentNode = {
    conditional_function: screenFor("consent"),
    timeline: [
      {
        type: jsPsychHtmlButtonResponse,
        stimulus: () => card(`${takeNotice()}<h1>${esc(texts.consent.heading)}</h1>${texts.consent.body}${researcher()}`, "consent"),
        choices: () => [texts.consent.accept, texts.consent.decline],
        button_html: (choice, i) => `<button class="tava-btn ${i === 0 ? "primary" : ""}">${esc(choice)}</button>`,
        data: { tava: "consent" },
        on_finish: (d) => send("/api/consent", { accept: d.response === 0 }),
      },
    ],
  };

  // ---------- questionnaires of the study file (GET /api/state: questionnaires, items in this participant's order)
  // The pages of one placement run one after another; each page's answers are kept in this browser until the
  // last page, then all are sent in one answer (a reload resumes at the first unanswered page).
  const questionnaires = (placement) => ((state && state.questionnaires) || []).filter((q) => q.placement === placement);
  const perMission = (placement) => placement === "pre-mission" || placement === "post-mission";
  const qStoreKey = (placement, id, mission) =>
    `q.${placement}.${perMission(placement) ? (mission == null ? state.mission : mission) : 0}.${id}`;
  const pendingOf = (placement) => questionnaires(placement).find((q) => store.get(qStoreKey(placement, q.id)) == null);
  const answersOf = (placement) => {
    const out = {};
    for (const q of questionnaires(placement)) out[q.id] = store.get(qStoreKey(placement, q.id)) || {};
    return out;
  };
  const forgetAnswers = (placement, mission) => {
    for (const q of questionnaires(placement)) store.del(qStoreKey(placement, q.id, mission));
  };
  /** The pages of `placement` (while `when()`); `header(q, page, pages)` is the HTML above each page's title. */
  function questionnairePages(placement, header, when) {
    let current = null;
    return {
      conditional_function: () => (!when || when()) && pendingOf(placement) != null,
      timeline: [
        {
          type: jsPsychSurveyHtmlForm,
          preamble: () => {
            current = pendingOf(placement); // the same page for every parameter: nothing is answered in between
            const all = questionnaires(placement);
            const page = all.findIndex((q) => q.id === current.id);
            // one h1 per screen: the title is it unless the header has one
            const head = header(current, page, all.length);
            const title = /<h1[\s>]/.test(head)
              ? current.title
                ? `<h2>${esc(current.title)}</h2>`
                : ""
              : `<h1>${esc(current.title || texts.questions_heading)}</h1>`;
            return `${head}${title}${current.intro ? `<p>${esc(current.intro)}</p>` : ""}`;
          },
          html: () => window.TavaQuestionnaire.form((current = pendingOf(placement))),
          on_load: () => window.TavaQuestionnaire.onLoad(),
          button_label: "Continue",
          data: { tava: "questionnaire" },
          on_finish: (d) => {
            d.questionnaire = current.id;
            store.set(qStoreKey(placement, current.id), window.TavaQuestionnaire.collect(current, d.response));
          },
        },
      ],
      loop_function: () => pendingOf(placement) != null,
    };
  }
  /** Sends the answers of `placement` (with `extra()`'s keys) to `path()` once every page is answered. Accepted or
   *  refused (a 400 names the item), the kept answers are then forgotten: refused pages are shown again. */
  function sendAnswers(placement, path, extra) {
    return {
      type: jsPsychCallFunction,
      async: true,
      func: (done) => {
        const m = state.mission;
        send(path(), Object.assign(extra ? extra() : {}, answersOf(placement)))
          .then(() => forgetAnswers(placement, m))
          .then(() => done(), () => done());
      },
    };
  }

  // pre-experiment questionnaires (the demographics step)
  const demoNode = {
    conditional_function: screenFor("demographics"),
    timeline: [
      questionnairePages("pre-experiment", (q, page) => (page === 0 ? takeNotice() : "")),
      sendAnswers("pre-experiment", () => "/api/demographics"),
    ],
  };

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
  const instrNode = {
    conditional_function: screenFor("instructions"),
    timeline: [
      {
        type: jsPsychInstructions,
        pages: () => {
          const pages = texts.instructions.map((p) => fill(p));
          if (comprehensionWrong) {
            const nums = comprehensionWrong
              .map((id) => texts.comprehension.findIndex((q) => q.id === id) + 1)
              .filter((k) => k > 0);
            const which = nums.length ? ` (question${nums.length > 1 ? "s" : ""} ${nums.join(" and ")})` : "";
            pages[0] = `<p class="tava-notice" role="alert">${esc(texts.comprehension_wrong.replace(/\.\s/, `${which}. `))}</p>` + pages[0];
          }
          return pages.map((p) => card(p));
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
            stimulus: () => card(fill(task().paper ? texts.practice_intro : texts.practice_intro_task), "practice_intro"),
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
        preamble: () => card("<h1>Quick check</h1><p>Please answer these three questions. They make sure the task is clear.</p>"),
        questions: () =>
          texts.comprehension.map((q) => ({ prompt: q.prompt, name: q.id, options: q.options.map((o) => o.label), required: true })),
        button_label: "Check my answers",
        data: { tava: "comprehension" },
        on_finish: async (d) => {
          const answers = {};
          for (const q of texts.comprehension) {
            const label = d.response[q.id];
            const o = q.options.find((x) => x.label === label);
            answers[q.id] = o ? o.value : label;
          }
          const r = await send("/api/instructions", { comprehension: answers });
          comprehensionWrong = r && r.correct === false ? r.wrong || [] : null;
        },
      },
    ],
  };

  // mission start: preference and pre-mission trust. The preference is kept in this browser until the trust report
  // is sent with it: two objectives, the slider (the weight of the first objective); more, 100 points to allocate
  // ({objective id: points}).
  const prefKey = () => `pref.${state.mission}`;
  const ALLOC_STEP = 5; // points per press of − or +
  const preferenceBody = (pref) => {
    const tk = task();
    if (tk.paper) return { preference_health: Math.round((pref == null ? 0.5 : pref) * 100) / 100 };
    const ids = tk.objectives.map((o) => o.id);
    if (ids.length === 2) {
      const w = Math.round((pref == null ? 0.5 : pref) * 100) / 100;
      return { preference: { [ids[0]]: w, [ids[1]]: Math.round((1 - w) * 100) / 100 } };
    }
    return { preference: Object.fromEntries(ids.map((id) => [id, pref ? +pref[id] / 100 : 1 / ids.length])) };
  };
  const allocation = () => {
    const objs = task().objectives;
    const rows = objs
      .map(
        (o, k) => `<div class="alloc-row">
          <label for="alloc-${k}">${esc(o.label)}</label>
          <div class="alloc-step">
            <button type="button" class="tava-btn alloc-minus" data-k="${k}" aria-label="${ALLOC_STEP} points fewer for ${esc(o.label)}">−</button>
            <input id="alloc-${k}" name="${esc(o.id)}" type="number" min="0" max="100" step="1" inputmode="numeric" value="0" required>
            <button type="button" class="tava-btn alloc-plus" data-k="${k}" aria-label="${ALLOC_STEP} points more for ${esc(o.label)}">+</button>
          </div>
        </div>`
      )
      .join("");
    return `<div class="pref-alloc">${rows}<p class="alloc-left" role="status" aria-live="polite"></p></div>`;
  };
  // The allocation's check: whole points from 0 to 100 each, 100 in all; Continue only then, else a message.
  function allocationLoad() {
    const inputs = [...document.querySelectorAll(".pref-alloc input")];
    const left = document.querySelector(".alloc-left");
    const next = document.querySelector("#jspsych-survey-html-form-next");
    const labels = task().objectives.map((o) => o.label);
    const update = () => {
      const bad = inputs.findIndex((x) => !/^\d{1,3}$/.test(x.value.trim()) || +x.value > 100);
      const sum = inputs.reduce((a, x) => a + (+x.value || 0), 0);
      let msg;
      if (bad >= 0) msg = `${labels[bad]}: please give whole points from 0 to 100.`;
      else if (sum < 100) msg = `${100 - sum} of 100 points left to allocate.`;
      else if (sum > 100) msg = `${sum - 100} points too many: you have 100 points in all.`;
      else msg = "All 100 points allocated.";
      const ok = bad < 0 && sum === 100;
      left.textContent = msg;
      left.classList.toggle("done", ok);
      inputs[0].setCustomValidity(ok ? "" : msg);
      next.disabled = !ok;
    };
    inputs.forEach((x) => x.addEventListener("input", update));
    document.querySelectorAll(".alloc-minus, .alloc-plus").forEach((b) =>
      b.addEventListener("click", () => {
        const x = inputs[+b.dataset.k];
        const v = Math.round(+x.value || 0) + (b.classList.contains("alloc-plus") ? ALLOC_STEP : -ALLOC_STEP);
        x.value = String(Math.max(0, Math.min(100, v)));
        update();
      })
    );
    update();
  }
  const missionStartNode = {
    conditional_function: screenFor("mission_start"),
    timeline: [
      questionnairePages("pre-mission", (q, page) => (page === 0 ? `<h1>Mission ${state.mission} of ${missionCount()}</h1>` : "")),
      {
        conditional_function: () => store.get(prefKey()) == null && task().objectives.length === 2,
        timeline: [
          {
            type: jsPsychHtmlSliderResponse,
            stimulus: () => card(`${fill(texts.mission_intro)}${texts.preference.prompt}`),
            labels: () => {
              const tk = task();
              return tk.paper
                ? [texts.preference.left, "Both equally", texts.preference.right]
                : [tk.objectives[0].label, "Both equally", tk.objectives[1].label];
            },
            min: 0,
            max: 100,
            step: 1,
            slider_start: 50,
            require_movement: true,
            slider_width: 520,
            button_label: "Continue",
            data: { tava: "preference" },
            on_load: () => {
              const tk = task();
              const [a, b] = tk.objectives.map((o) => o.label.toLowerCase());
              labelSlider(tk.paper ? "Preference between saving health (left) and saving time (right)" : `Preference between ${a} (left) and ${b} (right)`)();
            },
            on_finish: (d) => store.set(prefKey(), 1 - d.response / 100),
          },
        ],
      },
      {
        conditional_function: () => store.get(prefKey()) == null && task().objectives.length > 2,
        timeline: [
          {
            type: jsPsychSurveyHtmlForm,
            preamble: () => card(`${fill(texts.mission_intro)}${fill(texts.allocation.prompt)}`),
            html: allocation,
            on_load: allocationLoad,
            button_label: "Continue",
            data: { tava: "preference" },
            on_finish: (d) => store.set(prefKey(), Object.fromEntries(task().objectives.map((o) => [o.id, +d.response[o.id]]))),
          },
        ],
      },
      {
        type: jsPsychHtmlSliderResponse,
        stimulus: () => card(`<h1>Mission ${state.mission} of ${missionCount()}</h1>${texts.initial_trust.prompt}`),
        labels: () => ["0 — " + texts.initial_trust.left, "50", texts.initial_trust.right + " — 100"],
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
          const m = state.mission;
          const pref = store.get(prefKey());
          lastTrust = d.response;
          store.set(`trust.${m}`, d.response);
          await send(
            `/api/missions/${m}/start`,
            Object.assign(preferenceBody(pref), { initial_trust: d.response / 100, questionnaires: answersOf("pre-mission") })
          );
          store.del(prefKey());
          forgetAnswers("pre-mission", m);
        },
      },
    ],
  };

  function labelSlider(label) {
    return () => {
      const r = document.querySelector("#jspsych-html-slider-response-response");
      if (!r) return;
      r.setAttribute("aria-label", label);
      r.classList.add("tava-range", "untouched");
      const un = () => r.classList.remove("untouched");
      ["input", "change", "keydown"].forEach((ev) => r.addEventListener(ev, un, { passive: true }));
      r.addEventListener("pointerdown", (e) => e.pointerType !== "touch" && un());
      // a vertical swipe gives the value back; the slider then counts as not moved (Continue off again)
      window.TavaSliderGuard(r);
      r.addEventListener("tava-restored", () => {
        const b = document.querySelector("#jspsych-html-slider-response-next");
        if (b && r.classList.contains("untouched")) b.disabled = true;
      });
      // keyboard users: arrow keys count as moving the slider
      r.addEventListener("keydown", (e) => {
        if (e.key.startsWith("Arrow") || e.key === "Home" || e.key === "End") {
          const b = document.querySelector("#jspsych-html-slider-response-next");
          if (b) b.disabled = false;
        }
      });
      const hint = document.createElement("p");
      hint.className = "range-hint";
      hint.textContent = "Move the slider to give your answer (mouse, touch, or the arrow keys).";
      r.parentElement.after(hint);
    };
  }

  // one search site
  const siteNode = {
    conditional_function: screenFor("site", "trust"),
    timeline: [
      {
        type: window.TavaSitePlugin,
        mission: () => state.mission,
        site: () => state.site,
        n: () => missionInfo(state.mission).sites,
        seed: () => missionInfo(state.mission).layout_seed,
        resume: () => state.step,
        host: () => host,
        data: { tava: "site" },
        on_finish: () => refresh(),
      },
    ],
  };

  // post-mission questionnaires. Where the participant is: the mission, the question page, and the whole study's
  // progress (each mission an equal share: its sites 85 %, its question pages together 15 %; the pages before the
  // first mission not counted).
  function progressBox(page, pages) {
    const M = missionCount();
    const m = Math.min(Math.max(+state.mission || 1, 1), M);
    const pct = Math.round((100 * (m - 1 + 0.85 + (0.15 * page) / Math.max(pages, 1))) / M);
    return `<div class="tava-progress">
        <p class="tava-progress-where"><b>Mission ${m} of ${M}</b> · questions about this mission, page ${page + 1} of ${pages}</p>
        <div class="tava-progress-bar" role="progressbar" aria-label="Your progress through the whole study" aria-valuemin="0"
          aria-valuemax="100" aria-valuenow="${pct}" aria-valuetext="about ${pct}% done"><div style="width:${pct}%"></div></div>
        <p class="tava-progress-pct">Whole study: about ${pct}% done</p>
      </div>`;
  }
  const questNode = {
    conditional_function: screenFor("questionnaire"),
    timeline: [
      questionnairePages(
        "post-mission",
        (q, page, pages) =>
          `${progressBox(page, pages)}${page === 0 ? `${takeNotice()}<h1>Mission ${state.mission} of ${missionCount()} complete</h1>` : ""}`
      ),
      sendAnswers("post-mission", () => `/api/missions/${state.mission}/questionnaire`),
    ],
  };

  // debrief, completion redirect, and the terminal screens
  let redirectUrl = null;
  let completionCode = null;
  const codeBox = () =>
    completionCode
      ? `<div class="tava-code" role="status"><p>${esc(texts.completion_code)}</p><p class="tava-code-value"><b>${esc(completionCode)}</b></p></div>`
      : "";
  const endNode = {
    conditional_function: screenFor("debrief", "done"),
    timeline: [
      questionnairePages("end", () => "", () => at("debrief")),
      {
        type: jsPsychCallFunction,
        async: true,
        func: (done) => {
          api("POST", "/api/complete", at("debrief") ? answersOf("end") : {})
            .then((r) => {
              forgetAnswers("end", 0);
              redirectUrl = (r && r.redirect_url) || null;
              completionCode = (r && r.completion_code) || null;
              return refresh().catch(() => {});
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
          card(`${texts.debrief}${codeBox()}${redirectUrl ? "" : `<p class="tava-muted">${esc(texts.debrief_close)}</p>`}`, "debrief"),
        choices: () => (redirectUrl ? [texts.debrief_redirect] : []),
        button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
        on_finish: () => {
          if (redirectUrl) location.href = redirectUrl;
        },
      },
    ],
  };
  const declinedNode = {
    conditional_function: screenFor("declined"),
    timeline: [{ type: jsPsychHtmlButtonResponse, stimulus: () => card(texts.declined, "declined"), choices: [] }],
  };
  // A step the server does not list or this page has no screen for: ask the state again.
  const unknownNode = {
    conditional_function: () => !steps().includes(state.step) || !screens.has(state.step),
    timeline: [
      {
        type: jsPsychHtmlButtonResponse,
        stimulus: () => card("<h1>One moment</h1><p>The next step could not be loaded. Please try again.</p>"),
        choices: ["Try again"],
        button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
        on_finish: () => refresh(),
      },
    ],
  };

  const main = {
    timeline: [consentNode, demoNode, instrNode, missionStartNode, siteNode, questNode, endNode, declinedNode, unknownNode],
    loop_function: () => true,
  };

  function fatal(html, screen) {
    document.getElementById("tava-root").innerHTML = card(html, screen || "error");
  }

  // [testbed] devices = "desktop" (GET /api/health: devices): a phone or tablet gets the "please use a computer"
  // page before it enrols, so nothing is stored for it. A phone or tablet is a browser whose primary pointer is
  // coarse with no fine pointer at all (touch only), or that says it is mobile (userAgentData.mobile; Android,
  // iPhone, iPad, iPod or "Mobi" in the user agent; an iPad's desktop-like user agent with touch points). The
  // window's width does not count: a narrow desktop window is a computer, and every screen works from 360 px.
  function isPhoneOrTablet() {
    const mq = (q) => window.matchMedia && window.matchMedia(q).matches;
    if (mq("(pointer: coarse)") && !mq("(any-pointer: fine)")) return true;
    if (navigator.userAgentData && navigator.userAgentData.mobile) return true;
    const ua = navigator.userAgent || "";
    if (/Android|iPhone|iPad|iPod|Mobi/i.test(ua)) return true;
    return /Macintosh/.test(ua) && navigator.maxTouchPoints > 1;
  }
  async function admitted() {
    let health = null;
    try {
      health = await request("GET", "/api/health");
    } catch (e) {
      if (!(e instanceof HttpError)) throw e;
    }
    return !(health && health.devices === "desktop" && isPhoneOrTablet());
  }

  async function boot() {
    document.title = texts.title;
    try {
      if (!(await admitted())) return fatal(texts.desktop_only, "desktop_only");
      let takeOver = false;
      try {
        takeOver = sessionStorage.getItem(TAKEOVER_KEY) === "1";
        sessionStorage.removeItem(TAKEOVER_KEY);
      } catch (e) {
        /* ignore */
      }
      // The enrolment (a new participant, or a returning recruitment id) gives this load its tab; otherwise the
      // first state call does.
      let enrolled = false;
      if (!token || (Object.keys(recruitment).length && !takeOver)) {
        await enroll();
        enrolled = true;
      }
      try {
        await refresh(!enrolled, takeOver);
      } catch (e) {
        if (e instanceof HttpError && (e.status === 401 || e.status === 403 || e.status === 404)) {
          await enroll();
          await refresh();
        } else throw e;
      }
    } catch (e) {
      if (e instanceof HttpError && e.code === "already_completed") return fatal(texts.already_completed, "already_completed");
      if (e instanceof HttpError && e.code === "already_enrolled") return fatal(texts.already_enrolled, "already_enrolled");
      if (e instanceof HttpError && e.code === "study_full") return fatal(texts.study_full, "study_full");
      if (e instanceof HttpError && e.status === 404)
        return fatal("<h1>Study not found</h1><p>Please check the link you were given.</p>");
      return fatal(`<h1>This study is not available right now</h1><p>${esc(e.message)}</p><p>Please try again later.</p>`);
    }
    document.title = texts.title;
    window.tavaState = () => state; // for the end-to-end tests
    document.getElementById("tava-root").innerHTML = "";
    events.start();
    jsPsych.run([main]);
  }
  boot();
})();
