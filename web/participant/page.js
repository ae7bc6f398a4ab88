/* tava — what every step screen of the participant page shares: the registry of the screens by the server's step
 * names (register), the study's world, waits and task from the state's config, the texts' placeholders, a card,
 * the jsPsych slider's labels and guard, and the questionnaire pages of a placement with their answers kept in
 * this browser until the last page. Classic script: window.TavaPage. */
(function () {
  "use strict";
  const S = window.TavaSession;
  const esc = S.esc;
  const cfg = () => (S.state && S.state.config) || {};

  // ---------- the step screens ----------
  // The protocol's step names come from the server (GET /api/state: steps, in order). Each screen is registered
  // under the steps it shows (steps.js: register(["site", "trust"], timeline)); its timeline runs while the state
  // is at one of them. A name the server does not have is reported (the page and the server disagree); a step
  // without a screen gets the "one moment" screen (app.js). A new step is one registration.
  const steps = () => ((S.state && S.state.steps) || []).map((s) => s.step);
  const registry = [];
  const reported = new Set();
  const at = (...names) => {
    const known = steps();
    for (const n of names) {
      if (known.length && !known.includes(n) && !reported.has(n)) {
        reported.add(n);
        console.error(`tava: the server has no step '${n}'`);
      }
    }
    return names.includes(S.state.step);
  };
  function register(names, timeline) {
    registry.push({ names, timeline });
  }
  const nodes = () => registry.map(({ names, timeline }) => ({ conditional_function: () => at(...names), timeline }));
  const hasScreen = (step) => steps().includes(step) && registry.some((r) => r.names.includes(step));

  // ---------- the study's world, waits and task (GET /api/state: config) ----------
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
  const missions = () => (S.state && S.state.missions) || [];
  const missionInfo = (m) => missions().find((x) => +x.position === +m) || missions()[m - 1] || { sites: 40, layout_seed: m };
  const missionCount = () => missions().length || 3;
  const count = (k) => ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"][k] || String(k);
  const vars = () => {
    const tk = task();
    return {
      N: missionInfo(S.state.mission || 1).sites,
      DEPLOY: world().deploy_time_s,
      SEARCH: world().search_time_s,
      LOSS: world().health_loss,
      M: S.state.mission,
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
  const card = (html, screen) => `<div class="tava-card"${screen ? ` data-screen="${screen}"` : ""}>${html}</div>`;

  /** on_load of a jsPsych html-slider-response: its label, the untouched look until it is moved, the guard that
   *  gives a vertical swipe's change back, the keyboard counted as moving it, and the hint below it. */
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
      // a slider that shows its value (the trust sliders): the output between its ends follows it
      const out = document.querySelector(".jspsych-html-slider-response-container .range-out");
      const shown = () => {
        if (out) out.textContent = r.value;
        r.setAttribute("aria-valuetext", `${r.value} out of 100`);
      };
      if (out) {
        shown();
        ["input", "change", "tava-restored"].forEach((ev) => r.addEventListener(ev, shown));
      }
      const hint = document.createElement("p");
      hint.className = "range-hint";
      hint.textContent = "Move the slider to give your answer (mouse, touch, or the arrow keys).";
      r.parentElement.after(hint);
    };
  }

  // ---------- questionnaires of the study file (GET /api/state: questionnaires, items in this participant's order)
  // The pages of one placement run one after another; each page's answers are kept in this browser until the
  // last page, then all are sent in one answer (a reload resumes at the first unanswered page).
  const store = S.store;
  const questionnaires = (placement) => ((S.state && S.state.questionnaires) || []).filter((q) => q.placement === placement);
  const perMission = (placement) => placement === "pre-mission" || placement === "post-mission";
  const qStoreKey = (placement, id, mission) =>
    `q.${placement}.${perMission(placement) ? (mission == null ? S.state.mission : mission) : 0}.${id}`;
  // A questionnaire's pages: all its items on one page, or above 10 items pages of at most 7 (the 20 personality
  // items: 7, 7 and 6), so that no page is endless on a phone. Each page's answers are kept on their own.
  const PAGE_ITEMS = 7;
  function partsOf(q) {
    const n = q.items.length;
    if (n <= 10) return [{ q, k: 0, parts: 1, first: 0, items: q.items }];
    const parts = Math.ceil(n / PAGE_ITEMS);
    const size = Math.ceil(n / parts);
    return Array.from({ length: parts }, (_, k) => ({ q, k, parts, first: k * size, items: q.items.slice(k * size, (k + 1) * size) }));
  }
  const pagesOf = (placement) => questionnaires(placement).flatMap(partsOf);
  const partKey = (placement, part, mission) => qStoreKey(placement, part.q.id, mission) + (part.k ? `.${part.k}` : "");
  const pendingOf = (placement) => pagesOf(placement).find((part) => store.get(partKey(placement, part)) == null);
  const answersOf = (placement) => {
    const out = {};
    for (const q of questionnaires(placement)) out[q.id] = Object.assign({}, ...partsOf(q).map((part) => store.get(partKey(placement, part)) || {}));
    return out;
  };
  const forgetAnswers = (placement, mission) => {
    for (const part of pagesOf(placement)) store.del(partKey(placement, part, mission));
  };
  /** The pages of `placement` (while `when()`); `header(q, page, pages)` is the HTML above each page's title. */
  function questionnairePages(placement, header, when) {
    let current = null; // the page shown: {q, k, parts, first, items}
    const shown = () => Object.assign({}, current.q, { items: current.items, first: current.first });
    return {
      conditional_function: () => (!when || when()) && pendingOf(placement) != null,
      timeline: [
        {
          type: jsPsychSurveyHtmlForm,
          preamble: () => {
            current = pendingOf(placement); // the same page for every parameter: nothing is answered in between
            const all = pagesOf(placement);
            const page = all.findIndex((x) => x.q.id === current.q.id && x.k === current.k);
            // one h1 per screen: the title is it unless the header has one
            const q = current.q;
            const head = header(q, page, all.length);
            const part = current.parts > 1 ? ` (${current.k + 1} of ${current.parts})` : "";
            const title = /<h1[\s>]/.test(head)
              ? q.title
                ? `<h2>${esc(q.title + part)}</h2>`
                : ""
              : `<h1>${esc((q.title || S.texts.questions_heading) + part)}</h1>`;
            return `${head}${title}${q.intro && current.k === 0 ? `<p>${esc(q.intro)}</p>` : ""}`;
          },
          html: () => window.TavaQuestionnaire.form(((current = pendingOf(placement)), shown())),
          on_load: () => window.TavaQuestionnaire.onLoad(),
          button_label: "Continue",
          data: { tava: "questionnaire" },
          on_finish: (d) => {
            d.questionnaire = current.q.id;
            store.set(partKey(placement, current), window.TavaQuestionnaire.collect(shown(), d.response));
          },
        },
      ],
      loop_function: () => pendingOf(placement) != null,
    };
  }

  // Where the participant is before the first mission: the pre-experiment questionnaires' pages, the instruction
  // pages, the practice and the quick check, one numbered sequence with a bar. `stage`: "questions" (page k),
  // "instructions" (page k of `pages`), "practice", "check".
  function beforeBox(stage, k = 0, pages = 0) {
    const nq = pagesOf("pre-experiment").length;
    const ni = stage === "instructions" ? pages : S.texts.instructions.length;
    const total = nq + ni + 2;
    const at = { questions: k, instructions: nq + k, practice: nq + ni, check: nq + ni + 1 }[stage];
    const what = { questions: "questions about you", instructions: "instructions", practice: "practice site", check: "quick check" }[stage];
    const pct = Math.round((100 * at) / total);
    return `<div class="tava-progress">
        <p class="tava-progress-where"><b>Before the missions</b> · step ${at + 1} of ${total}: ${what}</p>
        <div class="tava-progress-bar" role="progressbar" aria-label="Your progress before the missions" aria-valuemin="0"
          aria-valuemax="100" aria-valuenow="${pct}" aria-valuetext="step ${at + 1} of ${total}"><div style="width:${pct}%"></div></div>
      </div>`;
  }
  /** Sends the answers of `placement` (with `extra()`'s keys) to `path()` once every page is answered. Accepted or
   *  refused (a 400 names the item), the kept answers are then forgotten: refused pages are shown again. */
  function sendAnswers(placement, path, extra) {
    return {
      type: jsPsychCallFunction,
      async: true,
      func: (done) => {
        const m = S.state.mission;
        S.send(path(), Object.assign(extra ? extra() : {}, answersOf(placement)))
          .then(() => forgetAnswers(placement, m))
          .then(() => done(), () => done());
      },
    };
  }

  window.TavaPage = {
    register,
    nodes,
    hasScreen,
    at,
    cfg,
    sliderStep,
    onSliderStep,
    world,
    timing,
    task,
    missionInfo,
    missionCount,
    fill,
    count,
    card,
    labelSlider,
    questionnairePages,
    beforeBox,
    sendAnswers,
    answersOf,
    forgetAnswers,
  };
})();
