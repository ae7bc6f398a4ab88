/* tava — the page's own events (POST /api/events; docs/data.md): its load with the device and the window's size,
 * each screen shown, the tab hidden and visible again, resizes and a window narrower than 360 px. The device is
 * classified here (desktop, phone, tablet; isPhoneOrTablet also decides a desktop-only study's "please use a
 * computer" page). Classic script: window.TavaEvents (window.tavaEvents for the end-to-end tests). */
(function () {
  "use strict";
  const S = window.TavaSession;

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
      const state = S.state;
      const at = state && (state.step === "site" || state.step === "trust");
      return at ? { mission: state.mission, site: state.site } : state && state.mission ? { mission: state.mission } : {};
    };
    function add(event, detail, place) {
      if (stopped) return;
      queue.push(Object.assign({ event, client_ms: Math.round(performance.now() * 10) / 10 }, place || where(), detail ? { detail } : {}));
      if (queue.length >= 50) flush();
    }
    function flush() {
      if (stopped || !S.token || !queue.length) return;
      const batch = queue.splice(0, 50);
      fetch("/api/events", {
        method: "POST",
        headers: { "Content-Type": "application/json", Authorization: "Bearer " + S.token },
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
  events.isPhoneOrTablet = isPhoneOrTablet;
  window.TavaEvents = events;
  window.tavaEvents = events; // for the end-to-end tests: flush() sends what is queued
})();
