/* tava — the study's task on the page: its objectives and actions (GET /api/state: config.task, in the task's order;
 * an action's index is its position), and how the page shows amounts, costs and meters. The paper's task
 * (objectives health "bar" and time "clock", actions alone and armored_robot) keeps the paper's screens; any other
 * task gets the general ones, with every label, unit and wait from here. Classic script: window.TavaTask. */
(function () {
  "use strict";
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);

  const PAPER_OBJECTIVES = ["health", "time"];
  const PAPER_ACTIONS = ["alone", "armored_robot"];

  /** Is this the paper's task? No task at all (a server without `config.task`) is the paper's too. */
  function isPaper(task) {
    if (!task || !Array.isArray(task.objectives) || !Array.isArray(task.actions)) return true;
    const ids = (xs) => xs.map((x) => x.id).join(",");
    return (
      ids(task.objectives) === PAPER_OBJECTIVES.join(",") &&
      ids(task.actions) === PAPER_ACTIONS.join(",") &&
      task.objectives[0].display === "bar" &&
      task.objectives[1].display === "clock"
    );
  }

  /** The task of /api/state's config; without one, the paper's with `world` (page.js) and `timing`. */
  function from(config, world, timing) {
    const t = config && config.task;
    if (t && Array.isArray(t.objectives) && t.objectives.length && Array.isArray(t.actions) && t.actions.length) {
      return {
        objectives: t.objectives.map((o) => ({
          id: String(o.id),
          label: String(o.label || o.id),
          unit: String(o.unit || ""),
          budget: +o.budget,
          floored: !!o.floored,
          display: o.display === "clock" ? "clock" : "bar",
        })),
        actions: t.actions.map((a) => ({
          id: String(a.id),
          label: String(a.label || a.id),
          description: String(a.description || ""),
          wait_ms: Math.max(0, +a.wait_ms || 0),
        })),
        paper: isPaper(t),
      };
    }
    return {
      objectives: [
        { id: "health", label: "Health", unit: "points", budget: world.start_health, floored: true, display: "bar" },
        { id: "time", label: "Time", unit: "s", budget: 0, floored: false, display: "clock" },
      ],
      actions: [
        { id: "alone", label: "Go in alone", description: "Searching the site", wait_ms: timing.search_ms },
        {
          id: "armored_robot",
          label: "Use the armored robot",
          description: "The armored robot deploys, then the search",
          wait_ms: timing.robot_ms + timing.search_ms,
        },
      ],
      paper: true,
    };
  }

  /** A number as the page shows it: at most one decimal. */
  const num = (x) => {
    const r = Math.round((+x || 0) * 10) / 10;
    return String(Object.is(r, -0) ? 0 : r);
  };
  const clockText = (s) => {
    s = Math.max(0, Math.round(s || 0));
    return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")}`;
  };
  /** An amount with its unit: "26 s", "2%", "5 points". */
  const withUnit = (o, x) => (o.unit === "%" ? `${num(x)}%` : o.unit ? `${num(x)} ${o.unit}` : num(x));
  /** The meter's reading: a "bar" the amount left of the budget, a "clock" the amount used (seconds as m:ss). */
  const meterText = (o, x) => (o.display === "bar" ? `${num(x)} / ${num(o.budget)}` : o.unit === "s" ? clockText(x) : withUnit(o, x));
  /** What one site cost on an objective (its world cost, in the objective's unit). */
  const costText = (o, c) => (o.display === "clock" ? `${withUnit(o, c)} used` : +c > 0 ? `lost ${withUnit(o, c)}` : "none lost");

  /** The status bar's meters, one per objective, in the task's order. */
  function metersHtml(task) {
    return task.objectives
      .map((o, k) => {
        const id = `meter-${k}`;
        if (o.display === "clock")
          return `<div class="status-meter meter-clock" data-objective="${esc(o.id)}">
              <span class="status-label" id="${id}">${esc(o.label)}</span>
              <span class="clock-num meter-num" aria-labelledby="${id}" aria-live="off"></span><span class="clock-paused" hidden>paused</span></div>`;
        return `<div class="status-meter meter-bar" data-objective="${esc(o.id)}">
            <span class="status-label" id="${id}">${esc(o.label)}</span>
            <div class="healthbar" role="meter" aria-labelledby="${id}" aria-valuemin="0" aria-valuemax="${num(o.budget)}">
              <div class="healthbar-fill"></div></div>
            <span class="meter-num"></span></div>`;
      })
      .join("");
  }

  /** Sets the meters of `root` to `world` ({objective id: amount}; a missing id keeps its meter). */
  function setMeters(root, task, world) {
    task.objectives.forEach((o) => {
      const x = world && world[o.id];
      if (x == null) return;
      const m = root.querySelector(`.status-meter[data-objective="${CSS.escape(o.id)}"]`);
      if (!m) return;
      m.querySelector(".meter-num").textContent = meterText(o, x);
      if (o.display === "bar") {
        const f = Math.max(0, Math.min(1, o.budget > 0 ? x / o.budget : 0));
        const fill = m.querySelector(".healthbar-fill");
        fill.style.width = `${(f * 100).toFixed(1)}%`;
        fill.classList.toggle("low", f < 0.5);
        const bar = m.querySelector(".healthbar");
        bar.setAttribute("aria-valuenow", num(x));
        bar.setAttribute("aria-valuetext", `${withUnit(o, x)} left of ${withUnit(o, o.budget)}`);
      }
    });
  }

  /** "a, b and c". */
  const list = (parts) => (parts.length > 1 ? `${parts.slice(0, -1).join(", ")} and ${parts[parts.length - 1]}` : parts.join(""));

  /** The objectives as a sentence of the instructions: "<b>Health</b> (you start with 100 points), …". */
  function objectivesHtml(task) {
    const parts = task.objectives.map((o) =>
      o.display === "bar"
        ? `<b>${esc(o.label)}</b> (you start with ${esc(withUnit(o, o.budget))})`
        : `<b>${esc(o.label)}</b> (the mission clock shows how much of it you use)`
    );
    return list(parts);
  }
  /** The actions as a list of the instructions. */
  const actionsHtml = (task) => `<ul>${task.actions.map((a) => `<li><b>${esc(a.label)}</b></li>`).join("")}</ul>`;
  /** The objectives' labels as plain text: "health, time and battery". */
  function namesText(task) {
    return list(task.objectives.map((o) => o.label.toLowerCase()));
  }
  /** The meters as the practice's introduction names them: "<b>health</b>, <b>time</b> and <b>battery</b>". */
  function metersNamesHtml(task) {
    return list(task.objectives.map((o) => `<b>${esc(o.label.toLowerCase())}</b>`));
  }

  window.TavaTask = { isPaper, from, num, withUnit, meterText, costText, clockText, metersHtml, setMeters, objectivesHtml, actionsHtml, namesText, metersNamesHtml };
})();
