/* tava — network layer shared by the participant testbed and the admin dashboard.
 * Classic script (no modules) so any static server works; exposes window.TavaNet.
 * A request that fails on the network or with a 5xx/429 is retried with backoff (0.5 s doubling up to 8 s,
 * forever; at least the server's Retry-After) while a calm "reconnecting…" banner is shown; 4xx answers and a
 * full study (503 study_full) are returned to the caller. */
(function () {
  "use strict";

  let banner = null;
  let pending = 0;

  function showBanner(text) {
    if (!banner) {
      banner = document.createElement("div");
      banner.id = "tava-reconnecting";
      banner.setAttribute("role", "status");
      banner.setAttribute("aria-live", "polite");
      document.body.appendChild(banner);
    }
    banner.textContent = text;
    banner.hidden = false;
  }
  function hideBanner() {
    if (banner && pending === 0) banner.hidden = true;
  }

  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

  class HttpError extends Error {
    constructor(status, body) {
      super((body && body.error) || `HTTP ${status}`);
      this.status = status;
      this.code = body && body.code;
      this.body = body;
    }
  }

  /** request(method, path, {body, token, tab, csrf, retry=true, reconnectText}) → parsed JSON (or text). `tab`: the
   *  page load's tab id, sent as Tava-Tab (docs/api.md, "Waits and tabs"); `csrf`: an admin session's CSRF token,
   *  sent as X-CSRF-Token (docs/api.md, "Admin accounts"). */
  async function request(method, path, opts) {
    opts = opts || {};
    const headers = { Accept: "application/json" };
    if (opts.token) headers.Authorization = "Bearer " + opts.token;
    if (opts.tab) headers["Tava-Tab"] = opts.tab;
    if (opts.csrf) headers["X-CSRF-Token"] = opts.csrf;
    let payload;
    if (opts.body !== undefined) {
      headers["Content-Type"] = "application/json";
      payload = JSON.stringify(opts.body);
    }
    const retry = opts.retry !== false;
    let delay = 500;
    let attempt = 0;
    let counted = false;
    try {
      for (;;) {
        attempt++;
        let res;
        try {
          res = await fetch(path, { method, headers, body: payload, cache: "no-store" });
        } catch (e) {
          res = null; // network down, server restarting
        }
        if (res && res.status < 500 && res.status !== 429) {
          const text = await res.text();
          let data = text;
          try {
            data = text ? JSON.parse(text) : null;
          } catch (e) {
            /* not JSON */
          }
          if (!res.ok) throw new HttpError(res.status, data);
          return data;
        }
        if (res) {
          // A full or paused study is final for this page load: no retry. A rate limit says when to come back
          // (Retry-After, seconds).
          let data = null;
          try {
            data = await res.json();
          } catch (e) {
            /* not JSON */
          }
          if (data && (data.code === "study_full" || data.code === "study_paused")) throw new HttpError(res.status, data);
          const after = Number(res.headers.get("Retry-After"));
          if (after > 0) delay = Math.max(delay, Math.min(after * 1000, 60000));
          if (!retry) throw new HttpError(res.status, data);
        }
        if (!retry) throw new HttpError(0, null);
        if (!counted) {
          pending++;
          counted = true;
        }
        if (attempt >= 2) showBanner(opts.reconnectText || "Reconnecting… your answers are safe. Please keep this page open.");
        await sleep(delay);
        delay = Math.min(delay * 2, 8000);
      }
    } finally {
      if (counted) {
        pending--;
        hideBanner();
      }
    }
  }

  window.TavaNet = { request, HttpError, sleep };
})();
