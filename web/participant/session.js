/* tava — the participant's session on this page: the study of the link, the recruitment ids, the token kept in
 * this browser, the enrolment or the resumed state, this page load's tab id (sent as Tava-Tab with every answer;
 * docs/api.md, "Waits and tabs"), the answers kept in localStorage until they can be sent whole, and the
 * "this study continues in another tab" take-over. The server is the source of truth: `state` is the last
 * GET /api/state. Classic script: window.TavaSession. */
(function () {
  "use strict";
  const { request, HttpError } = window.TavaNet;
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);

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

  // What this browser keeps of the participant's answers until they can be sent whole (per study and participant).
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
    // the page under it can neither be reached by the keyboard nor read (inert), only the overlay
    document.getElementById("tava-root").inert = true;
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
  // 410 timed_out: the participant was silent longer than the study's timeout_min and their place was given to
  // someone else (docs/api.md, "Time-outs"); the page stops and says so.
  function timedOut() {
    document.getElementById("tava-root").innerHTML =
      `<div class="tava-card" data-screen="timed_out" role="status">${texts.timed_out}</div>`;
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
      if (e instanceof HttpError && e.code === "timed_out") {
        timedOut();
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

  // A message for the next screen that shows notices (an answer the server refused).
  let notice = null;
  function showNotice(msg) {
    notice = msg;
  }
  function takeNotice() {
    const n = notice;
    notice = null;
    return n ? `<p class="tava-notice" role="alert">${esc(n)}</p>` : "";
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

  /** This page load's participant: enrolled (a new participant, or a returning recruitment id; the enrolment gives
   *  the tab) or resumed with the stored token (the first state call gives the tab). Throws the server's HttpError. */
  async function open() {
    let takeOver = false;
    try {
      takeOver = sessionStorage.getItem(TAKEOVER_KEY) === "1";
      sessionStorage.removeItem(TAKEOVER_KEY);
    } catch (e) {
      /* ignore */
    }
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
    return state;
  }

  window.TavaSession = {
    esc,
    study,
    store,
    api,
    refresh,
    send,
    open,
    showNotice,
    takeNotice,
    get state() {
      return state;
    },
    get texts() {
      return texts;
    },
    get token() {
      return token;
    },
  };
})();
