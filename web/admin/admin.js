/* tava — admin dashboard: participants, progress, condition order, live trust curves, exclude/include, the
 * pilot/real filter, CSV downloads and the report, the fast-answer flag, pilot links and agent keys. Signing in
 * (an account's name and password: POST /api/admin/login, or the one-time login link /admin?login=… that
 * tava serve prints) gives an HttpOnly session cookie; every call (downloads, the report and the event stream
 * too, through fetch) is authorised by it, and writes carry the session's CSRF token (X-CSRF-Token) as well.
 * What the role does not allow is not shown (a viewer has no exclude button; docs/api.md "Admin accounts"). */
(function () {
  "use strict";
  const { request, HttpError } = window.TavaNet;
  const $ = (s) => document.querySelector(s);
  const esc = (s) => String(s == null ? "" : s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);

  const q = new URLSearchParams(location.search);
  if (q.has("token") || q.has("login")) {
    q.delete("token");
    q.delete("login");
    history.replaceState(null, "", location.pathname + (q.toString() ? `?${q}` : "") + location.hash);
  }
  sessionStorage.removeItem("tava.admin.token"); // where earlier versions kept the token
  const LOCKED = "Too many wrong logins from your address: wait a moment, then try again.";
  const refused = location.hash === "#refused" ? "That login link was used already or has expired: sign in with your account." : location.hash === "#locked" ? LOCKED : "";
  if (refused) history.replaceState(null, "", location.pathname + location.search);

  // Who is signed in (GET /api/admin/session): name, role, csrf, must_change_password.
  let me = null;
  const RANK = { viewer: 0, researcher: 1, owner: 2 };
  const may = (role) => !!me && RANK[me.role] >= RANK[role];
  // The study shown (GET /api/admin/studies): every call of a study's data names it (?study=<name>).
  let study = null;
  const scoped = (path) => (study ? `${path}${path.includes("?") ? "&" : "?"}study=${encodeURIComponent(study)}` : path);
  const options = (method, body) => ({ body: body === undefined && method !== "GET" ? {} : body, csrf: me && me.csrf, reconnectText: "Reconnecting to the server…" });
  const api = (method, path, body) => request(method, scoped(path), options(method, body));
  const serverApi = (method, path, body) => request(method, path, options(method, body));

  let participants = [];
  let selected = null;
  let kind = "real";

  // ---------- tolerant field access (the server's names) ----------
  const pid = (p) => p.id || p.participant || p.participant_id;
  const recruitId = (p) => {
    const r = p.recruitment || {};
    return r.PROLIFIC_PID || r.workerId || p.PROLIFIC_PID || p.workerId || Object.values(r)[0] || "";
  };
  const order = (p) => p.condition_order || p.order || p.strategies || p.conditions || [];
  const isPilot = (p) => !!p.pilot;
  const isExcluded = (p) => !!p.excluded;
  // silent longer than the study's timeout_min: their place was given to the next enrolment (docs/api.md, "Time-outs")
  const timedOut = (p) => p.status === "timed_out";
  const when = (p, k) => p[k] || p[`${k}_at`] || p[k === "started" ? "created" : "last_activity"] || "";
  const totalMissions = (p) => p.missions_total || (order(p).length || 3);
  let studySites = null; // N, the sites of every mission (GET /api/admin/participants: sites)

  // The protocol's steps, in order, with their phase (before, mission, after, out) and whether they are final:
  // from the server (GET /api/admin/participants: steps), so the page keeps no list of step names.
  let steps = [];
  const stepInfo = (name) => steps.find((s) => s.step === name) || null;
  const inPhase = (phase) => steps.filter((s) => s.phase === phase);
  const finished = (p) => (stepInfo(p.step) || {}).phase === "after";

  function progress(p) {
    const step = p.step || "";
    const m = +p.mission || 0;
    const i = +p.site || 0;
    const M = totalMissions(p);
    const N = studySites;
    let frac = 0, label = step;
    const info = stepInfo(step);
    if (!info) return { frac, label };
    if (info.phase === "before") {
      frac = 0.02 * inPhase("before").indexOf(info);
    } else if (info.phase === "mission") {
      // A mission: its first step (the start), the steps of each site, its last step (the questionnaire).
      const mission = inPhase("mission");
      const k = mission.indexOf(info), perSite = mission.length - 2;
      const first = k === 0, last = k === mission.length - 1;
      const within = first ? 0 : last ? 1 : N ? (i - 1 + (k - 1) / perSite) / N : 0.5;
      frac = 0.05 + (0.95 * (Math.max(m - 1, 0) + within)) / M;
      label = first ? `mission ${m}/${M}: starting` : last ? `mission ${m}/${M}: ${step}` : `mission ${m}/${M}, site ${i}${N ? `/${N}` : ""}`;
    } else if (info.phase === "after") {
      frac = 1;
      label = info.final ? "finished" : step;
    }
    return { frac: Math.max(0, Math.min(1, frac)), label };
  }
  const fmtTime = (t) => {
    if (!t) return "";
    const d = new Date(typeof t === "number" ? (t < 1e12 ? t * 1000 : t) : t);
    if (isNaN(d)) return esc(t);
    const today = new Date().toDateString() === d.toDateString();
    const hms = d.toLocaleTimeString([], { hour: "2-digit", minute: "2-digit", second: "2-digit", hour12: false });
    return today ? hms : `${d.toLocaleDateString([], { month: "short", day: "numeric" })} ${hms}`;
  };

  // data quality: answers faster than the study's fast_answer_ms (a scripted run?)
  let fastMs = null;
  const fastTag = (p) =>
    p.flag_fast
      ? `<span class="tag fast" title="median decision time ${Math.round(p.median_decision_ms)} ms${fastMs != null ? ` (below the study's fast_answer_ms of ${fastMs} ms)` : ""}: a scripted run?">fast answers</span>`
      : "";

  // data quality from the events stream: time with the page hidden (flagged above the study's flag_hidden_s),
  // reloads, the device
  let hiddenS = null;
  const secs = (x) => `${Math.round(+x || 0)} s`;
  const hiddenTag = (p) =>
    p.flag_hidden
      ? `<span class="tag hidden-long" title="the page was hidden for ${secs(p.hidden_s)} in all${hiddenS ? ` (more than the study's flag_hidden_s of ${secs(hiddenS)})` : ""}: away from the task?">hidden ${secs(p.hidden_s)}</span>`
      : "";
  const quality = (p) => {
    const parts = [];
    if (p.hidden_s != null) parts.push(`hidden ${secs(p.hidden_s)}`);
    if (p.reloads != null) parts.push(`${+p.reloads} reload${+p.reloads === 1 ? "" : "s"}`);
    if (+p.tab_conflicts > 0) parts.push(`${+p.tab_conflicts} answer${+p.tab_conflicts === 1 ? "" : "s"} from another tab`);
    if (p.median_decision_ms != null) parts.push(`decisions ${Math.round(p.median_decision_ms)} ms`);
    if (p.device) parts.push(esc(p.device));
    return parts.length ? `<div class="dq">${parts.join(" · ")}</div>` : "";
  };

  // ---------- participants table ----------
  async function loadParticipants() {
    const r = await api("GET", "/api/admin/participants");
    participants = Array.isArray(r) ? r : r.participants || [];
    if (r && Array.isArray(r.steps)) steps = r.steps;
    if (r && r.fast_answer_ms != null) fastMs = r.fast_answer_ms;
    if (r && r.flag_hidden_s != null) hiddenS = r.flag_hidden_s;
    if (r && +r.sites > 0) studySites = +r.sites;
    if (r && r.study) $("#study-name").textContent = typeof r.study === "string" ? r.study : r.study.name || "";
    renderTable();
  }
  const shown = () => participants.filter((p) => (kind === "all" ? true : kind === "pilot" ? isPilot(p) : !isPilot(p)));

  function renderTable() {
    const rows = shown();
    const tb = $("#participants tbody");
    tb.innerHTML = rows
      .map((p) => {
        const id = pid(p);
        const pr = progress(p);
        const ex = isExcluded(p);
        return `<tr data-id="${esc(id)}" class="${ex ? "excluded" : ""} ${selected === id ? "selected" : ""}">
          <td><button class="linkish show-trust" data-id="${esc(id)}" aria-label="Show the trust curves of ${esc(id)}">${esc(id)}</button>
            ${isPilot(p) ? '<span class="tag pilot">pilot</span>' : ""}${p.source === "loadtest" ? '<span class="tag pilot">load test</span>' : ""}${fastTag(p)}${hiddenTag(p)}${quality(p)}</td>
          <td class="mono">${esc(recruitId(p))}</td>
          <td><div class="prog" role="progressbar" aria-valuemin="0" aria-valuemax="100" aria-valuenow="${Math.round(pr.frac * 100)}"
              aria-label="progress"><div style="width:${(pr.frac * 100).toFixed(1)}%"></div></div>
              <span class="prog-label">${esc(pr.label)}</span></td>
          <td>${order(p).map((s, k) => `<span class="strat s-${esc(String(s).replace(/[^a-z-]/g, ""))}">${k + 1}. ${esc(s)}</span>`).join(" ")}</td>
          <td>${fmtTime(when(p, "started"))}</td>
          <td>${fmtTime(when(p, "updated"))}</td>
          <td>${ex ? '<span class="tag excl">excluded</span>' : '<span class="tag ok">included</span>'}${timedOut(p) ? ' <span class="tag excl timed-out">timed out</span>' : ""}</td>
          <td>${may("researcher") ? `<button class="btn small toggle-ex" data-id="${esc(id)}" data-ex="${ex ? 0 : 1}">${ex ? "Include" : "Exclude"}</button>` : ""}${
            timedOut(p) && may("researcher") ? ` <button class="btn small restore" data-id="${esc(id)}">Restore</button>` : ""
          }</td>
        </tr>`;
      })
      .join("");
    const all = participants.length;
    const done = rows.filter(finished).length;
    $("#counts").textContent = `${rows.length} shown (${done} finished, ${rows.filter(isExcluded).length} excluded, ${rows.filter(timedOut).length} timed out) of ${all}`;
    $("#empty").hidden = rows.length > 0;
    $("#participants").hidden = rows.length === 0;
  }

  $("#participants").addEventListener("click", async (e) => {
    const b = e.target.closest("button");
    if (!b) return;
    const id = b.dataset.id;
    if (b.classList.contains("toggle-ex")) {
      const ex = b.dataset.ex === "1";
      if (ex && !confirm(`Exclude participant ${id}? Their Latin-square slot will be given to a new participant. You can include them again later.`)) return;
      b.disabled = true;
      try {
        await api("POST", `/api/admin/participants/${encodeURIComponent(id)}/exclude`, { excluded: ex });
      } catch (err) {
        alert(`Could not change ${id}: ${err.message}`);
      }
      await loadParticipants();
    } else if (b.classList.contains("restore")) {
      if (!confirm(`Restore participant ${id}? They continue where they were, in their Latin-square row; if their place was taken meanwhile, the study holds one more than max_participants.`)) return;
      b.disabled = true;
      try {
        await api("POST", `/api/admin/participants/${encodeURIComponent(id)}/restore`, {});
      } catch (err) {
        alert(`Could not restore ${id}: ${err.message}`);
      }
      await loadParticipants();
    } else if (b.classList.contains("show-trust")) {
      selected = id;
      renderTable();
      loadTrust();
    }
  });

  // ---------- trust curves ----------
  function seriesOf(m) {
    // accepts reports as numbers or objects, estimates alongside or separate
    const rep = [], est = [];
    const reports = [m.sites, m.reports, m.trust_reports, m.trials].find(Array.isArray) || [];
    reports.forEach((r, k) => {
      if (typeof r === "number") rep.push([k + 1, r]);
      else if (r && typeof r === "object") {
        const site = r.site != null ? +r.site : k + 1;
        const v = r.trust_report != null ? r.trust_report : r.report != null ? r.report : r.value;
        if (v != null) rep.push([site, +v]);
        const e = r.trust_estimate != null ? r.trust_estimate : r.estimate;
        if (e != null) est.push([site, +e]);
      }
    });
    const ests = m.estimates || m.trust_estimates || [];
    ests.forEach((r, k) => {
      if (typeof r === "number") est.push([k + 1, r]);
      else if (r && typeof r === "object") est.push([r.site != null ? +r.site : k + 1, +(r.trust_estimate != null ? r.trust_estimate : r.value)]);
    });
    const init = m.initial_trust != null ? +m.initial_trust : null;
    return { rep, est, init };
  }
  const scale01 = (v) => (v > 1.0001 ? v / 100 : v);

  // The x-axis runs from the report before the first site (0) to the mission's last site (N), however far the
  // participant is.
  function chart(m, sites) {
    const W = 360, H = 210, L = 38, R = 10, T = 12, B = 34;
    const { rep, est, init } = seriesOf(m);
    const N = Math.max(sites || 0, ...rep.map((p) => p[0]), ...est.map((p) => p[0]), 1);
    const x = (s) => L + ((W - L - R) * s) / N;
    const y = (v) => T + (H - T - B) * (1 - scale01(v));
    const line = (pts, cls) =>
      pts.length ? `<polyline class="${cls}" points="${pts.map(([s, v]) => `${x(s).toFixed(1)},${y(v).toFixed(1)}`).join(" ")}"/>` : "";
    const dots = (pts, cls) => pts.map(([s, v]) => `<circle class="${cls}" cx="${x(s).toFixed(1)}" cy="${y(v).toFixed(1)}" r="2.6"/>`).join("");
    const repAll = init != null ? [[0, init], ...rep] : rep;
    let grid = "";
    for (const v of [0, 0.25, 0.5, 0.75, 1])
      grid += `<line class="grid" x1="${L}" x2="${W - R}" y1="${y(v)}" y2="${y(v)}"/><text class="ax" x="${L - 6}" y="${y(v) + 4}" text-anchor="end">${v}</text>`;
    const ticks = [0, Math.round(N / 2), N].filter((v, k, a) => a.indexOf(v) === k);
    for (const s of ticks) grid += `<text class="ax" x="${x(s)}" y="${H - 10}" text-anchor="middle">${s}</text>`;
    const title = `Mission ${m.position || m.mission || ""}${m.strategy ? ` — ${m.strategy}` : ""}`;
    return `<figure class="chart"><figcaption>${esc(title)}</figcaption>
      <svg viewBox="0 0 ${W} ${H}" role="img" aria-label="${esc(title)}: ${rep.length} trust reports">
        ${grid}<text class="ax" x="${(L + W - R) / 2}" y="${H}" text-anchor="middle" dy="-2">site</text>
        ${line(est, "est")}${line(repAll, "rep")}${dots(rep, "repdot")}
      </svg>${rep.length ? "" : '<p class="muted small">no reports yet</p>'}</figure>`;
  }

  async function loadTrust() {
    if (!selected) return;
    const id = selected;
    $("#trust-who").textContent = `Participant ${id}`;
    let r;
    try {
      r = await api("GET", `/api/admin/participants/${encodeURIComponent(id)}/trust`);
    } catch (e) {
      $("#trust-charts").innerHTML = `<p class="error">${esc(e.message)}</p>`;
      return;
    }
    if (id !== selected) return;
    const ms = Array.isArray(r) ? r : r.missions || [];
    $("#trust-charts").innerHTML = ms.length ? ms.map((m) => chart(m, studySites)).join("") : '<p class="muted">No trust reports yet.</p>';
  }

  // ---------- access: pilot links and agent keys (each secret shown once, when it is made) ----------
  const statusOf = (c) => (c.revoked ? `revoked ${fmtTime(c.revoked)}` : c.active === false ? "not given to this server" : "valid");
  function showSecret(box, html, secret) {
    box.innerHTML = `${html}<br><code class="the-secret">${esc(secret)}</code><button type="button" class="btn small copy">Copy</button>
      <span class="muted small">Copy it now: it is not shown again (only its hash is stored).</span>`;
    box.hidden = false;
    box.querySelector(".copy").addEventListener("click", async (e) => {
      try {
        await navigator.clipboard.writeText(secret);
        e.target.textContent = "Copied";
      } catch (err) {
        const range = document.createRange(); // no clipboard access: select it for Ctrl-C
        range.selectNodeContents(box.querySelector(".the-secret"));
        const sel = window.getSelection();
        sel.removeAllRanges();
        sel.addRange(range);
        e.target.textContent = "Selected: press Ctrl-C";
      }
    });
  }
  async function loadAccess() {
    const [links, keys] = await Promise.all([api("GET", "/api/admin/pilot-links"), api("GET", "/api/admin/agent-keys")]);
    $("#pilot-links tbody").innerHTML = (links.links || [])
      .map(
        (l) => `<tr class="${l.revoked ? "revoked" : ""}" data-id="${esc(l.id)}"><td>${esc(l.label)}</td><td>${fmtTime(l.created)}</td>
          <td>${esc(l.participants)}</td><td>${esc(statusOf(l))}</td>
          <td>${l.revoked || !may("researcher") ? "" : `<button class="btn small revoke-link" data-id="${esc(l.id)}">Revoke</button>`}</td></tr>`
      )
      .join("") || '<tr><td colspan="5" class="muted">No pilot links yet.</td></tr>';
    $("#agent-keys tbody").innerHTML = (keys.keys || [])
      .map(
        (k) => `<tr class="${k.revoked ? "revoked" : ""}" data-id="${esc(k.id)}"><td>${esc(k.label)}</td>
          <td>${fmtTime(k.created)}${k.origin === "command_line" ? ' <span class="muted small">(command line)</span>' : ""}</td>
          <td>${esc(k.agents)} of ${esc(k.max_agents)}</td><td>${esc(k.max_sites)}</td><td>${esc(statusOf(k))}</td>
          <td>${k.revoked || !may("researcher") ? "" : `<button class="btn small revoke-key" data-id="${esc(k.id)}">Revoke</button>`}</td></tr>`
      )
      .join("") || '<tr><td colspan="6" class="muted">No agent keys yet: the agent API refuses every new agent.</td></tr>';
  }
  $("#pilot-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    try {
      const r = await api("POST", "/api/admin/pilot-links", { label: $("#pilot-label").value.trim() });
      showSecret($("#pilot-new"), `Pilot link <b>${esc(r.label)}</b>:`, location.origin + r.link);
      $("#pilot-label").value = "";
      await loadAccess();
    } catch (err) {
      alert(`Could not create the pilot link: ${err.message}`);
    }
  });
  $("#key-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const body = { label: $("#key-label").value.trim() };
    if ($("#key-agents").value) body.max_agents = +$("#key-agents").value;
    if ($("#key-sites").value) body.max_sites = +$("#key-sites").value;
    try {
      const r = await api("POST", "/api/admin/agent-keys", body);
      showSecret($("#key-new"), `Agent key <b>${esc(r.label)}</b> (up to ${esc(r.max_agents)} agents of up to ${esc(r.max_sites)} sites):`, r.key);
      $("#key-label").value = $("#key-agents").value = $("#key-sites").value = "";
      await loadAccess();
    } catch (err) {
      alert(`Could not create the agent key: ${err.message}`);
    }
  });
  $("#access").addEventListener("click", async (e) => {
    const b = e.target.closest("button.revoke-link, button.revoke-key");
    if (!b) return;
    const link = b.classList.contains("revoke-link");
    const label = b.closest("tr").querySelector("td").textContent;
    if (!confirm(`Revoke the ${link ? "pilot link" : "agent key"} "${label}"? ${link ? "Nobody can enrol with it any more (its participants keep their data)." : "It makes no new agents (its agents keep working)."} This cannot be undone.`)) return;
    b.disabled = true;
    try {
      await api("POST", `/api/admin/${link ? "pilot-links" : "agent-keys"}/${encodeURIComponent(b.dataset.id)}/revoke`, {});
    } catch (err) {
      alert(`Could not revoke it: ${err.message}`);
    }
    await loadAccess();
  });

  // ---------- downloads and report (fetched with the session cookie, handed over as a blob) ----------
  async function fetchBlob(path) {
    const res = await fetch(scoped(path), { cache: "no-store" });
    if (!res.ok) throw new Error(`${res.status} ${(await res.text()).slice(0, 400)}`);
    return res.blob();
  }
  document.querySelectorAll("[data-csv]").forEach((a) =>
    a.addEventListener("click", async (e) => {
      e.preventDefault();
      const name = a.dataset.csv;
      try {
        const blob = await fetchBlob(`/api/admin/export/${name}.csv${kind === "pilot" ? "?pilot=1" : ""}`);
        const url = URL.createObjectURL(blob);
        const dl = document.createElement("a");
        dl.href = url;
        dl.download = `${name}${kind === "pilot" ? "-pilot" : ""}.csv`;
        document.body.appendChild(dl);
        dl.click();
        dl.remove();
        setTimeout(() => URL.revokeObjectURL(url), 60000);
      } catch (err) {
        alert(`Download failed: ${err.message}`);
      }
    })
  );
  $("#report-link").addEventListener("click", async (e) => {
    e.preventDefault();
    const w = window.open("", "_blank");
    const show = (url) => {
      if (w) w.location = url;
      else location.href = url;
    };
    try {
      const blob = await fetchBlob(`/api/admin/report${kind === "pilot" ? "?pilot=1" : ""}`);
      show(URL.createObjectURL(new Blob([blob], { type: "text/html" })));
    } catch (err) {
      // e.g. 422: the data collected so far do not allow a report yet — say so in the new tab
      let msg = err.message;
      try {
        msg = JSON.parse(msg.replace(/^\d+ /, "")).error || msg;
      } catch (x) {
        /* not JSON */
      }
      const html = `<!doctype html><meta charset="utf-8"><title>Report</title><body style="font:16px system-ui,sans-serif;max-width:640px;margin:60px auto;color:#1c2630">
        <h1 style="font-size:1.3rem">The report is not available yet</h1><p>${esc(msg)}</p>
        <p style="color:#56616b">It needs enough complete data; try again when more participants have finished.</p></body>`;
      show(URL.createObjectURL(new Blob([html], { type: "text/html" })));
    }
  });

  $("#filter").addEventListener("change", (e) => {
    kind = e.target.value;
    $("#dl-label").textContent = kind === "pilot" ? "Download (pilot data):" : "Download (real data):";
    renderTable();
  });

  // ---------- live updates: the SSE stream read through fetch (the session cookie authorises it) ----------
  let refreshTimer = null;
  function scheduleRefresh(id) {
    clearTimeout(refreshTimer);
    refreshTimer = setTimeout(async () => {
      try {
        await loadParticipants();
        if (selected && (!id || id === selected)) await loadTrust();
      } catch (e) {
        /* next event retries */
      }
    }, 250);
  }
  function setLive(ok, text) {
    $("#live").classList.toggle("on", ok);
    $("#live-text").textContent = text;
  }
  let streamAbort = null; // ends the stream of the study shown when another is picked
  async function stream() {
    let delay = 1000;
    for (;;) {
      try {
        streamAbort = new AbortController();
        const res = await fetch(scoped("/api/admin/events"), { headers: { Accept: "text/event-stream" }, cache: "no-store", signal: streamAbort.signal });
        if (!res.ok || !res.body) throw new Error(`events: ${res.status}`);
        setLive(true, "live");
        delay = 1000;
        const reader = res.body.getReader();
        const dec = new TextDecoder();
        let buf = "";
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          buf += dec.decode(value, { stream: true });
          let k;
          while ((k = buf.search(/\r?\n\r?\n/)) >= 0) {
            const block = buf.slice(0, k);
            buf = buf.slice(k).replace(/^\r?\n\r?\n/, "");
            const data = block.split(/\r?\n/).filter((l) => l.startsWith("data:")).map((l) => l.slice(5).trim()).join("\n");
            if (!data && !/^event:/m.test(block)) continue; // comment / keep-alive
            let id = null;
            try {
              const obj = JSON.parse(data);
              const who = obj.participant;
              id = (who && typeof who === "object" ? who.id : who) || obj.id || null;
            } catch (e) {
              /* not JSON */
            }
            scheduleRefresh(id);
          }
        }
      } catch (e) {
        /* fall through to reconnect */
      }
      setLive(false, "reconnecting…");
      await new Promise((r) => setTimeout(r, delay));
      delay = Math.min(delay * 2, 10000);
      scheduleRefresh(null);
    }
  }

  // ---------- start: signed in, or the login form (and the new password a one-time password asks for) ----------
  function showLogin(message) {
    $("#login").hidden = false;
    $("#password").hidden = true;
    $("#dash").hidden = true;
    $("#whoami").hidden = true;
    $("#login-error").textContent = message || "";
    setLive(false, "not signed in");
  }
  // ---------- studies: the picker, the lifecycle, a study file added ----------
  let studies = [];
  function renderStudies() {
    const picker = $("#study-picker");
    picker.innerHTML = studies.map((s) => `<option value="${esc(s.name)}"${s.name === study ? " selected" : ""}>${esc(s.name)} (${esc(s.state)})</option>`).join("");
    const cur = studies.find((s) => s.name === study);
    if (cur) {
      $("#study-state").value = cur.state;
      $("#study-version").textContent = `version ${cur.version} · participant link ${location.origin}${cur.link}`;
    }
  }
  async function loadStudies() {
    const r = await serverApi("GET", "/api/admin/studies");
    studies = r.studies || [];
    if (!studies.some((s) => s.name === study)) study = studies.length ? studies[0].name : null;
    renderStudies();
  }
  async function showStudy(name) {
    study = name;
    selected = null;
    participants = [];
    $("#trust-charts").innerHTML = "";
    renderStudies();
    await loadParticipants();
    loadAccess().catch(() => {});
    if (streamAbort) streamAbort.abort(); // the stream reconnects for this study
  }
  $("#study-picker").addEventListener("change", (e) => showStudy(e.target.value).catch((err) => ($("#study-error").textContent = err.message)));
  $("#study-state-set").addEventListener("click", async () => {
    $("#study-error").textContent = "";
    try {
      await serverApi("POST", `/api/admin/studies/${encodeURIComponent(study)}/state`, { state: $("#study-state").value });
      await loadStudies();
    } catch (err) {
      $("#study-error").textContent = err.message;
    }
  });
  $("#study-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    $("#study-error").textContent = "";
    try {
      const r = await serverApi("POST", "/api/admin/studies", { toml: $("#study-toml").value });
      $("#study-toml").value = "";
      await loadStudies();
      await showStudy(r.name);
    } catch (err) {
      $("#study-error").textContent = err.message;
    }
  });

  // ---------- start: signed in, or the login form ----------
  let started = false;
  async function start(message) {
    try {
      me = await request("GET", "/api/admin/session", { retry: false });
    } catch (e) {
      if (e instanceof HttpError && (e.status === 401 || e.status === 403 || e.status === 429)) return showLogin(e.status === 429 ? LOCKED : message);
      throw e;
    }
    $("#login").hidden = true;
    $("#whoami").hidden = false;
    $("#whoami-name").textContent = `${me.name} (${me.role})`;
    if (me.must_change_password) {
      $("#password").hidden = false;
      $("#dash").hidden = true;
      $("#new-password").focus();
      return;
    }
    $("#password").hidden = true;
    document.body.dataset.role = me.role;
    $("#access").hidden = !may("viewer");
    for (const f of ["#pilot-form", "#key-form"]) if ($(f)) $(f).hidden = !may("researcher");
    for (const f of ["#study-add", "#study-lifecycle"]) if ($(f)) $(f).hidden = !may("owner");
    await loadStudies();
    await loadParticipants();
    $("#dash").hidden = false;
    loadAccess().catch(() => {
      /* shown empty; the next action reloads it */
    });
    if (!selected && participants.length) {
      selected = pid(participants[participants.length - 1]);
      renderTable();
      loadTrust();
    }
    if (started) return;
    started = true;
    stream();
    setInterval(() => scheduleRefresh(null), 30000); // a slow safety net besides the stream
  }
  $("#login-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const name = $("#login-name").value.trim();
    const password = $("#login-password").value;
    $("#login-password").value = "";
    $("#login-error").textContent = "";
    try {
      await request("POST", "/api/admin/login", { body: { name, password }, retry: false });
    } catch (err) {
      $("#login-error").textContent = err instanceof HttpError && err.status === 429 ? LOCKED : err instanceof HttpError && err.status === 401 ? "The name or the password is wrong." : err.message;
      return;
    }
    start();
  });
  $("#password-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    $("#password-error").textContent = "";
    try {
      await serverApi("POST", "/api/admin/password", { password: $("#old-password").value, new_password: $("#new-password").value });
    } catch (err) {
      $("#password-error").textContent = err.message;
      return;
    }
    $("#old-password").value = $("#new-password").value = "";
    start();
  });
  $("#logout").addEventListener("click", async () => {
    try {
      await serverApi("POST", "/api/admin/logout", {});
    } catch (err) {
      /* signed out either way: the page forgets the session */
    }
    me = null;
    location.replace("/admin");
  });
  window.tavaAdmin = { participants: () => participants, study: () => study };
  start(refused);
})();
