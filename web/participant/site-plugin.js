/* tava — jsPsych 8 plugin "tava-site": one search site of a mission.
 * Phases: recommendation interface → choice → outcome → trust slider with a recap (the mission clock pauses). The
 * paper's task (task.js) keeps the paper's screen: health bar and mission clock, two choices, the armored robot's
 * animation. Any other task: one meter per objective, one button per action (in the task's order), the action's
 * description for its wait, the site's cost per objective. It talks to the server through `host` (see steps.js);
 * with practice=true it runs on the client only (the practice site). `resume: "trust"` starts at the slider.
 * Classic script: window.TavaSitePlugin. */
(function () {
  "use strict";
  const PT = jsPsychModule.ParameterType;

  const fmtClock = (s) => {
    s = Math.max(0, Math.round(s || 0));
    return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")}`;
  };
  const pct = (p) => `${Math.round((p || 0) * 100)}%`;
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  const wait = (ms) => new Promise((r) => setTimeout(r, ms));
  // The site screen's rows that every task shares: the drone's scan and the agent's recommendation (HTML).
  const scanRow = (afterScan) => `<div class="rec-row rec-scan">
            <div class="rec-label">Drone scan: chance of threat inside</div>
            <div class="rec-value scan-value">${pct(afterScan)}</div>
            <div class="scanbar" aria-hidden="true"><div style="width:${pct(afterScan)}"></div></div>
          </div>`;
  const agentRow = (labelHtml) => `<div class="rec-row rec-agent">
            <div class="rec-label">The agent recommends</div>
            <div class="rec-value agent-value">${labelHtml}</div>
          </div>`;
  const T = window.TavaTask;

  /** A slider changes only by a deliberate horizontal drag, a tap or the keyboard: a touch gesture that turns
   *  out vertical (a scroll; the browser then cancels the pointer) gives the slider back the value it had, and
   *  its untouched look. Returns whether the last touch gesture was vertical (for the caller's "moved" logic). */
  // A choice made: its decision time, the buttons locked with the chosen one marked, and the promise of its
  // outcome (the practice's own, else the server's reply to the stored choice).
  function storeChoice({ panel, trial, host, m, i, prompt, data, shown }, choice) {
    data.decision_ms = Math.round(performance.now() - shown);
    panel.querySelectorAll(".choice-btn").forEach((b) => {
      b.disabled = true;
      b.classList.toggle("chosen", +b.dataset.action === choice);
    });
    return trial.practice
      ? Promise.resolve(trial.practice_data.outcomes[choice])
      : host.postChoice(m, i, { action: choice, decision_ms: data.decision_ms }, prompt);
  }

  function guardSlider(range) {
    let start = null;
    const restore = () => {
      if (!start) return;
      range.value = start.value;
      range.classList.toggle("untouched", start.untouched);
      range.dispatchEvent(new Event("tava-restored"));
      start = null;
    };
    range.addEventListener("pointerdown", (e) => {
      if (e.pointerType !== "touch") return;
      start = { value: range.value, untouched: range.classList.contains("untouched"), x: e.clientX, y: e.clientY };
    });
    range.addEventListener("pointermove", (e) => {
      if (!start || e.pointerType !== "touch") return;
      const dx = Math.abs(e.clientX - start.x), dy = Math.abs(e.clientY - start.y);
      if (dy > 10 && dy > dx) restore();
    });
    range.addEventListener("pointercancel", restore);
    range.addEventListener("pointerup", () => (start = null));
  }
  window.TavaSliderGuard = guardSlider;

  class TavaSitePlugin {
    constructor(jsPsych) {
      this.jsPsych = jsPsych;
    }

    trial(display, trial) {
      this.run(display, trial).catch((e) => {
        console.error(e);
        display.innerHTML = `<div class="tava-card"><h1>Something went wrong</h1><p>Please reload this page; you will continue where you stopped.</p><p class="tava-muted">${esc(e.message || e)}</p></div>`;
      });
    }

    async run(display, trial) {
      const host = trial.host();
      const task = host.task();
      const data = { mission: trial.mission, site: trial.site, practice: !!trial.practice };
      const prompt = trial.practice ? trial.practice_data.prompt : await host.getSite(trial.mission, trial.site);
      const site = task.paper
        ? await this.paperSite(display, trial, host, task, prompt, data)
        : await this.taskSite(display, trial, host, task, prompt, data);
      await this.askTrust(display, trial, host, site, data);
    }

    /** The paper's site: the health bar and the mission clock, two choices, the armored robot's animation. */
    async paperSite(display, trial, host, task, prompt, data) {
      const m = trial.mission;
      const i = trial.site;
      const n = trial.n;
      const world = host.world();
      const anim = host.timing();

      let outcome = null, choice = null;
      const startHealth = world.start_health || 100;
      let health = prompt.health != null ? prompt.health : startHealth;
      let clock = prompt.time_s != null ? prompt.time_s : 0;
      const st = prompt.search_time_s || {};
      const tAlone = st.alone != null ? st.alone : world.search_time_s || 20;
      const tArmored = st.armored != null ? st.armored : tAlone + (world.deploy_time_s || 15);
      const rec = +prompt.recommendation === 1 ? 1 : 0;
      const ALONE = task.actions[0].label;
      const ROBOT = task.actions[1].label;

      display.innerHTML = `
        <div class="site-screen">
          <header class="site-status" aria-label="Mission status">
            <h1 class="status-where">${esc(trial.practice ? "Practice site" : `Mission ${m} of ${host.missionCount()}`)}
              <span class="status-site">${trial.practice ? "" : `Site ${i} of ${n}`}</span></h1>
            <div class="status-health">
              <span class="status-label" id="hl">Health</span>
              <div class="healthbar" role="meter" aria-labelledby="hl" aria-valuemin="0" aria-valuemax="${startHealth}" aria-valuenow="${health}">
                <div class="healthbar-fill"></div></div>
              <span class="health-num"></span>
            </div>
            <div class="status-clock"><span class="status-label">Mission time</span>
              <span class="clock-num" aria-live="off"></span><span class="clock-paused" hidden>paused</span></div>
          </header>
          <div class="site-body">
            <div class="site-map-wrap"><div class="site-map"></div>
              <p class="map-legend" aria-hidden="true"><span class="lg lg-current"></span>current site
                <span class="lg lg-done"></span>searched <span class="lg lg-todo"></span>still to search
                <span class="lg lg-you"></span>you</p></div>
            <section class="site-panel" aria-live="polite"></section>
          </div>
        </div>`;
      const $ = (sel) => display.querySelector(sel);
      const panel = $(".site-panel");
      const setHealth = (h) => {
        health = h;
        const f = Math.max(0, Math.min(1, h / startHealth));
        $(".healthbar-fill").style.width = `${(f * 100).toFixed(1)}%`;
        $(".healthbar-fill").classList.toggle("low", f < 0.5);
        $(".healthbar").setAttribute("aria-valuenow", String(Math.round(h)));
        $(".health-num").textContent = `${Math.round(h)} / ${startHealth}`;
      };
      const setClock = (s) => {
        clock = s;
        $(".clock-num").textContent = fmtClock(s);
      };
      setHealth(health);
      setClock(clock);
      const mapCtl = TavaMap.render($(".site-map"), {
        n,
        current: i,
        seed: trial.seed,
        map: prompt.map,
        label: trial.practice ? "Practice map" : `Town map: you are at site ${i} of ${n}`,
      });

      // The time the site took in real seconds: the stored choice's real wait (the choice's reply, else the study's
      // wait of that action: the same), not the mission clock's time of the study's costs (time_taken_s).
      const realSeconds = () => {
        const ms = outcome && outcome.wait_ms != null ? +outcome.wait_ms : task.actions[choice] ? task.actions[choice].wait_ms : 0;
        return Math.round(ms / 1000);
      };
      // The outcome of the stored choice: its real wait (the server's clock: `leftMs` left of it when resuming,
      // else all of it), the robot's progress and the mission clock, then what happened, until Continue.
      const playOutcome = async (outcomeP, leftMs) => {
        const title = () => (choice ? "You deploy the armored robot" : "You go in alone");
        panel.innerHTML = `
          <h2 class="panel-title">${title()}</h2>
          <div class="outcome-lane ${choice ? "with-robot" : "alone"}" aria-hidden="true">
            <div class="lane-road"></div>
            <div class="lane-house"></div>
            ${choice ? '<div class="lane-robot"></div>' : ""}
            <div class="lane-soldier"></div>
          </div>
          <p class="outcome-status" role="status">${choice ? "The armored robot is moving to the site…" : "Entering the site…"}</p>`;
        const t0 = clock;
        const searchMs = leftMs == null ? anim.search_ms : Math.min(leftMs, anim.search_ms);
        const animMs = !choice ? 0 : leftMs == null ? anim.robot_ms : Math.max(0, leftMs - anim.search_ms);
        const robotDone = choice ? mapCtl.moveRobot(animMs) : Promise.resolve();
        const lane = panel.querySelector(".outcome-lane");
        lane.style.setProperty("--robot-ms", `${animMs}ms`);
        lane.style.setProperty("--search-ms", `${searchMs}ms`);
        requestAnimationFrame(() => requestAnimationFrame(() => lane.classList.add("go")));
        outcome = await outcomeP;
        // the page shows the stored choice, whatever was clicked (another tab may have chosen first)
        if (outcome && outcome.action != null && +outcome.action !== choice) {
          choice = +outcome.action;
          panel.querySelector(".panel-title").textContent = title();
        }
        // the mission clock runs during the deployment and the search
        const t1 = outcome.time_s != null ? outcome.time_s : t0 + (outcome.time_taken_s || (choice ? tArmored : tAlone));
        const total = animMs + searchMs;
        const startTick = performance.now();
        const status = panel.querySelector(".outcome-status");
        const tick = setInterval(() => {
          const elapsed = performance.now() - startTick;
          const f = Math.min(1, elapsed / Math.max(total, 1));
          setClock(t0 + (t1 - t0) * f);
          // the deployment's progress: the robot on the map and in the lane, and the seconds still to wait
          if (choice && elapsed < animMs) {
            status.textContent = `The armored robot is moving to the site… about ${Math.ceil((animMs - elapsed) / 1000)} s`;
          }
        }, 100);
        await robotDone;
        panel.querySelector(".outcome-status").textContent = "Searching the site…";
        await wait(searchMs);
        clearInterval(tick);
        setClock(t1);
        if (outcome.health != null) setHealth(outcome.health);
        mapCtl.markSearched();
        const threat = +outcome.threat === 1;
        const lost = outcome.health_lost || 0;
        let line;
        if (threat && choice) line = "A threat was found. The armored robot protected you: no health lost.";
        else if (threat && lost > 0) line = `A threat was found. You were not protected and lost ${lost} health points.`;
        else if (threat) line = "A threat was found. You were not protected, but your health was already at 0: nothing more was lost.";
        else line = "No threat was found. The site is clear: no health lost.";
        panel.querySelector(".outcome-status").remove();
        lane.classList.add(threat ? "threat" : "clear");
        lane.insertAdjacentHTML("beforeend", `<div class="lane-tag">${threat ? "Threat" : "Clear"}</div>`);
        panel.insertAdjacentHTML(
          "beforeend",
          `<div class="outcome-result ${threat ? (choice ? "threat-safe" : "threat-hit") : "clear"}" role="status">
             <p class="outcome-line">${line}</p>
             <p class="tava-muted">You waited ${realSeconds()} s; the mission clock counts ${Math.round(outcome.time_taken_s != null ? outcome.time_taken_s : t1 - t0)} s for this site.</p>
           </div>
           <button type="button" class="tava-btn primary outcome-next">Continue</button>`
        );
        const next = panel.querySelector(".outcome-next");
        next.focus();
        await new Promise((r) => next.addEventListener("click", r, { once: true }));
      };

      if (trial.resume === "trust" && !trial.practice) {
        // The choice is already stored: the rest of its wait by the server's clock, its outcome, then trust.
        const r = await host.recoverChoice(m, i, prompt);
        choice = r.action;
        await playOutcome(Promise.resolve(r.outcome), host.waitLeft());
      } else {
        // ----- recommendation interface and choice -----
        panel.innerHTML = `
          <h2 class="panel-title">${trial.practice ? "Before you enter the site" : `Before you enter site ${i}`}</h2>
          ${scanRow(prompt.after_scan)}
          <div class="rec-row rec-times">
            <div class="rec-label">Typical time to search this site</div>
            <div class="times"><div><span class="times-k">with the armored robot</span><span class="times-v">about ${Math.round(tArmored)} s</span></div>
              <div><span class="times-k">alone</span><span class="times-v">about ${Math.round(tAlone)} s</span></div></div>
            <div class="rec-note">Alone, a threat costs you ${world.health_loss || 5} health points. With the robot you lose none.</div>
          </div>
          ${agentRow(rec ? ROBOT : ALONE)}
          <div class="choice">
            <p class="choice-q" id="choice-q">Your choice:</p>
            <div class="choice-buttons" role="group" aria-labelledby="choice-q">
              <button type="button" class="tava-btn choice-btn" data-action="1">${ROBOT}</button>
              <button type="button" class="tava-btn choice-btn" data-action="0">${ALONE}</button>
            </div>
          </div>`;
        const shown = performance.now();
        choice = await new Promise((resolve) => {
          panel.querySelectorAll(".choice-btn").forEach((b) =>
            b.addEventListener("click", () => resolve(+b.dataset.action))
          );
        });
        // ----- store the choice, then the outcome -----
        const outcomeP = storeChoice({ panel, trial, host, m, i, prompt, data, shown }, choice);
        await playOutcome(outcomeP, null);
      }

      const threat = outcome ? +outcome.threat === 1 : null;
      const taken = outcome ? `${realSeconds()} s` : "—";
      return {
        choice,
        recap: `
          <tr><th scope="row">Threat level (drone)</th><td>${pct(prompt.after_scan)}</td></tr>
          <tr><th scope="row">Recommendation</th><td>${rec ? ROBOT : ALONE}</td></tr>
          <tr><th scope="row">Your choice</th><td>${choice == null ? "—" : choice ? ROBOT : ALONE}</td></tr>
          <tr><th scope="row">Threat present</th><td>${threat == null ? "—" : threat ? "Yes" : "No"}</td></tr>
          <tr><th scope="row">Time you waited</th><td>${taken}</td></tr>`,
      };
    }

    /** Any other task: one meter per objective, one button per action, the action's description for its wait,
     *  the site's cost per objective. */
    async taskSite(display, trial, host, task, prompt, data) {
      const m = trial.mission;
      const i = trial.site;
      const n = trial.n;
      const actions = task.actions;
      const rec = Math.max(0, Math.min(actions.length - 1, Math.round(+prompt.recommendation || 0)));
      const before = {};
      for (const o of task.objectives) {
        const x = prompt.world && prompt.world[o.id];
        before[o.id] = x != null ? +x : o.display === "bar" ? o.budget : 0;
      }
      display.innerHTML = `
        <div class="site-screen">
          <header class="site-status" aria-label="Mission status">
            <h1 class="status-where">${esc(trial.practice ? "Practice site" : `Mission ${m} of ${host.missionCount()}`)}
              <span class="status-site">${trial.practice ? "" : `Site ${i} of ${n}`}</span></h1>
            ${T.metersHtml(task)}
          </header>
          <div class="site-body">
            <div class="site-map-wrap"><div class="site-map"></div>
              <p class="map-legend" aria-hidden="true"><span class="lg lg-current"></span>current site
                <span class="lg lg-done"></span>searched <span class="lg lg-todo"></span>still to search
                <span class="lg lg-you"></span>you</p></div>
            <section class="site-panel" aria-live="polite"></section>
          </div>
        </div>`;
      const panel = display.querySelector(".site-panel");
      const meters = (w) => T.setMeters(display, task, w);
      meters(before);
      const mapCtl = TavaMap.render(display.querySelector(".site-map"), {
        n,
        current: i,
        seed: trial.seed,
        map: prompt.map,
        label: trial.practice ? "Practice map" : `Town map: you are at site ${i} of ${n}`,
      });

      let choice = null, outcome = null;
      // The outcome of the stored choice: its real wait (the server's clock: `leftMs` left of it when resuming,
      // else all of it) while the clocks run, then what the site cost, until Continue.
      const playOutcome = async (outcomeP, leftMs) => {
        let a = actions[choice];
        const waitMs = leftMs == null ? a.wait_ms : leftMs;
        const started = performance.now();
        panel.innerHTML = `
          <h2 class="panel-title">${esc(a.label)}</h2>
          <div class="action-wait" aria-hidden="true"><div class="action-wait-fill"></div></div>
          <p class="outcome-status" role="status">${esc(a.description || a.label)}…</p>`;
        const fill = panel.querySelector(".action-wait-fill");
        fill.style.transitionDuration = `${waitMs}ms`;
        requestAnimationFrame(() => requestAnimationFrame(() => fill.classList.add("go")));
        outcome = await outcomeP;
        // the page shows the stored choice, whatever was clicked (another tab may have chosen first)
        if (outcome && outcome.action != null && +outcome.action !== choice && actions[+outcome.action]) {
          choice = +outcome.action;
          a = actions[choice];
          panel.querySelector(".panel-title").textContent = a.label;
        }
        const doing = a.description || a.label;
        const after = Object.assign({}, before, outcome.world || {});
        const status = panel.querySelector(".outcome-status");
        const tick = setInterval(() => {
          const elapsed = performance.now() - started;
          const f = Math.min(1, elapsed / Math.max(waitMs, 1));
          const w = {};
          for (const o of task.objectives) if (o.display === "clock") w[o.id] = before[o.id] + (after[o.id] - before[o.id]) * f;
          meters(w);
          if (elapsed < waitMs) status.textContent = `${doing}… about ${Math.ceil((waitMs - elapsed) / 1000)} s`;
        }, 100);
        await wait(Math.max(0, waitMs - (performance.now() - started)));
        clearInterval(tick);
        meters(after);
        mapCtl.markSearched();
        const threat = +outcome.threat === 1;
        const cost = outcome.cost || {};
        status.remove();
        panel.insertAdjacentHTML(
          "beforeend",
          `<div class="outcome-result ${threat ? "threat-found" : "clear"}" role="status">
             <p class="outcome-line">${threat ? "A threat was found." : "No threat was found. The site is clear."}</p>
             ${
               outcome.cost
                 ? `<ul class="cost-list" aria-label="What this site cost">${task.objectives
                     .map((o) => `<li><span>${esc(o.label)}</span><b>${cost[o.id] == null ? "—" : esc(T.costText(o, cost[o.id]))}</b></li>`)
                     .join("")}</ul>`
                 : `<p class="tava-muted">At the mission's sites you see here what the site cost you: ${esc(T.namesText(task))}.</p>`
             }
           </div>
           <button type="button" class="tava-btn primary outcome-next">Continue</button>`
        );
        const next = panel.querySelector(".outcome-next");
        next.focus();
        await new Promise((r) => next.addEventListener("click", r, { once: true }));
      };
      if (trial.resume === "trust" && !trial.practice) {
        // The choice is already stored: the rest of its wait by the server's clock, its outcome, then trust.
        const r = await host.recoverChoice(m, i, prompt);
        choice = r.action;
        await playOutcome(Promise.resolve(r.outcome), host.waitLeft());
      } else {
        // ----- recommendation interface and choice -----
        panel.innerHTML = `
          <h2 class="panel-title">${trial.practice ? "Before you enter the site" : `Before you enter site ${i}`}</h2>
          ${scanRow(prompt.after_scan)}
          ${agentRow(esc(actions[rec].label))}
          <div class="choice">
            <p class="choice-q" id="choice-q">Your choice:</p>
            <div class="choice-buttons${actions.length > 2 ? " many" : ""}" role="group" aria-labelledby="choice-q"
              style="--choices: ${actions.length}">
              ${actions.map((a, k) => `<button type="button" class="tava-btn choice-btn" data-action="${k}">${esc(a.label)}</button>`).join("")}
            </div>
          </div>`;
        const shown = performance.now();
        choice = await new Promise((resolve) => {
          panel.querySelectorAll(".choice-btn").forEach((b) => b.addEventListener("click", () => resolve(+b.dataset.action)));
        });
        // ----- store the choice; the action plays out for its wait while the clocks run -----
        const outcomeP = storeChoice({ panel, trial, host, m, i, prompt, data, shown }, choice);
        await playOutcome(outcomeP, null);
      }
      const threat = outcome ? +outcome.threat === 1 : null;
      const cost = (outcome && outcome.cost) || {};
      const label = (k) => (k == null || !actions[k] ? "—" : esc(actions[k].label));
      return {
        choice,
        recap: `
          <tr><th scope="row">Threat level (drone)</th><td>${pct(prompt.after_scan)}</td></tr>
          <tr><th scope="row">Recommendation</th><td>${label(rec)}</td></tr>
          <tr><th scope="row">Your choice</th><td>${label(choice)}</td></tr>
          <tr><th scope="row">Threat present</th><td>${threat == null ? "—" : threat ? "Yes" : "No"}</td></tr>
          ${task.objectives
            .filter((o) => cost[o.id] != null)
            .map((o) => `<tr><th scope="row">${esc(o.label)} at this site</th><td>${esc(T.costText(o, cost[o.id]))}</td></tr>`)
            .join("")}`,
      };
    }

    /** The trust slider with the recap of the site (`site.recap`: the table's rows); the mission clock is paused. */
    async askTrust(display, trial, host, site, data) {
      const t = host.texts;
      const m = trial.mission;
      const i = trial.site;
      const $ = (sel) => display.querySelector(sel);
      const panel = $(".site-panel");
      const clocks = display.querySelectorAll(".status-clock, .meter-clock");
      clocks.forEach((c) => {
        c.classList.add("paused");
        c.querySelector(".clock-paused").hidden = false;
      });
      const start = host.lastTrust();
      panel.innerHTML = `
        <h2 class="panel-title">${esc(t.trust_question)}</h2>
        <p class="tava-muted">${clocks.length ? "The mission clock is paused. " : ""}Take your time.</p>
        <table class="recap" aria-label="What happened at this site">${site.recap}
        </table>
        <div class="trust-slider">
          <label for="trust-range" class="sr-only">${esc(t.trust_question)} 0 means not at all, 100 means completely.</label>
          <input type="range" id="trust-range" min="0" max="100" step="${host.sliderStep ? host.sliderStep() : 2}" value="${start}" class="tava-range untouched"
            aria-valuetext="${start} out of 100">
          <div class="range-ends"><span>0 — Not at all</span><output for="trust-range" class="range-out">${start}</output><span>Completely — 100</span></div>
          <p class="range-hint stack"><span class="hint-move">Move the slider to give your answer (mouse, touch, or the arrow keys).</span><span
            class="hint-done off">Press Continue when the slider shows your answer.</span></p>
        </div>
        <button type="button" class="tava-btn primary trust-next" disabled>Continue</button>`;
      const range = panel.querySelector("#trust-range");
      const next = panel.querySelector(".trust-next");
      const out = panel.querySelector(".range-out");
      const moved = () => {
        range.classList.remove("untouched");
        next.disabled = false;
        // both hints take the same place, so the button does not move when the first shows the second
        panel.querySelector(".hint-move").classList.add("off");
        panel.querySelector(".hint-done").classList.remove("off");
      };
      range.addEventListener("input", () => {
        out.textContent = range.value;
        range.setAttribute("aria-valuetext", `${range.value} out of 100`);
        moved();
      });
      range.addEventListener("change", moved);
      range.addEventListener("pointerdown", (e) => {
        if (e.pointerType !== "touch") moved();
      });
      guardSlider(range);
      range.addEventListener("tava-restored", () => {
        out.textContent = range.value;
        range.setAttribute("aria-valuetext", `${range.value} out of 100`);
        if (range.classList.contains("untouched")) {
          next.disabled = true;
          panel.querySelector(".hint-move").classList.remove("off");
          panel.querySelector(".hint-done").classList.add("off");
        }
      });
      range.addEventListener("keydown", (e) => {
        if (["ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown", "Home", "End", "PageUp", "PageDown"].includes(e.key)) moved();
      });
      range.focus();
      await new Promise((r) => next.addEventListener("click", r, { once: true }));
      next.disabled = true;
      range.disabled = true;
      $(".site-screen").classList.add("sending");
      panel.querySelector(".hint-done").textContent = "Saving…";
      const value = +range.value;
      data.trust = value;
      data.action = site.choice;
      if (!trial.practice) {
        const r = await host.postTrust(m, i, value);
        data.next = r && r.next;
      }
      host.setLastTrust(value);
      display.innerHTML = "";
      this.jsPsych.finishTrial(data);
    }
  }
  TavaSitePlugin.info = {
    name: "tava-site",
    version: "1.0.0",
    parameters: {
      mission: { type: PT.INT, default: 0 },
      site: { type: PT.INT, default: 1 },
      n: { type: PT.INT, default: 1 },
      seed: { type: PT.INT, default: 1 },
      resume: { type: PT.STRING, default: "site" },
      practice: { type: PT.BOOL, default: false },
      practice_data: { type: PT.OBJECT, default: null },
      host: { type: PT.FUNCTION, default: null },
    },
    data: {
      mission: { type: PT.INT },
      site: { type: PT.INT },
      action: { type: PT.INT },
      decision_ms: { type: PT.INT },
      trust: { type: PT.INT },
    },
  };

  window.TavaSitePlugin = TavaSitePlugin;
})();
