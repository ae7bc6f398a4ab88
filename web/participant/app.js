/* tava — the participant testbed: a jsPsych 8 timeline driven by the server's state.
 * The server is the source of truth: on load the page opens the participant's session (session.js) and runs the
 * screen of the step GET /api/state names; every answer is POSTed as it is given, then the state is asked again.
 * One outer loop holds the step screens registered in steps.js (page.js: register), so a reload at any point
 * resumes at the same step and site. Classic script, loaded last. */
(function () {
  "use strict";
  const S = window.TavaSession;
  const { esc } = S;
  const { HttpError, request } = window.TavaNet;
  const P = window.TavaPage;

  const jsPsych = initJsPsych({
    display_element: "tava-root",
    show_progress_bar: false,
    on_trial_start: () => window.scrollTo(0, 0),
  });

  // A step the server does not list or this page has no screen for: ask the state again.
  const unknownNode = {
    conditional_function: () => !P.hasScreen(S.state.step),
    timeline: [
      {
        type: jsPsychHtmlButtonResponse,
        stimulus: () => P.card("<h1>One moment</h1><p>The next step could not be loaded. Please try again.</p>"),
        choices: ["Try again"],
        button_html: (c) => `<button class="tava-btn primary">${esc(c)}</button>`,
        on_finish: () => S.refresh(),
      },
    ],
  };

  function fatal(html, screen) {
    document.getElementById("tava-root").innerHTML = P.card(html, screen || "error");
  }

  // [testbed] devices = "desktop" (GET /api/health: devices): a phone or tablet (events.js) gets the "please use a
  // computer" page before it enrols, so nothing is stored for it.
  async function admitted() {
    let health = null;
    try {
      health = await request("GET", `/api/health?study=${encodeURIComponent(S.study)}`);
    } catch (e) {
      if (!(e instanceof HttpError)) throw e;
    }
    return !(health && health.devices === "desktop" && window.TavaEvents.isPhoneOrTablet());
  }

  async function boot() {
    const texts = () => S.texts;
    document.title = texts().title;
    try {
      if (!(await admitted())) return fatal(texts().desktop_only, "desktop_only");
      await S.open();
    } catch (e) {
      if (e instanceof HttpError && e.code === "already_completed") return fatal(texts().already_completed, "already_completed");
      if (e instanceof HttpError && e.code === "already_enrolled") return fatal(texts().already_enrolled, "already_enrolled");
      if (e instanceof HttpError && e.code === "study_full") return fatal(texts().study_full, "study_full");
      if (e instanceof HttpError && e.code === "study_paused") return fatal(texts().study_paused, "study_paused");
      if (e instanceof HttpError && e.code === "study_not_open") return fatal(texts().study_not_open, "study_not_open");
      if (e instanceof HttpError && e.code === "study_closed") return fatal(texts().study_closed, "study_closed");
      if (e instanceof HttpError && e.code === "timed_out") return fatal(texts().timed_out, "timed_out");
      if (e instanceof HttpError && e.status === 404)
        return fatal("<h1>Study not found</h1><p>Please check the link you were given.</p>");
      return fatal(`<h1>This study is not available right now</h1><p>${esc(e.message)}</p><p>Please try again later.</p>`);
    }
    document.title = texts().title;
    window.tavaState = () => S.state; // for the end-to-end tests
    document.getElementById("tava-root").innerHTML = "";
    window.TavaEvents.start();
    jsPsych.run([{ timeline: [...P.nodes(), unknownNode], loop_function: () => true }]);
  }
  boot();
})();
