/* tava — the participant's preference before each mission (the paper's task preference; web/README.md): two
 * objectives, a slider between them (the weight of the first); more, 100 points to allocate. It is kept in this
 * browser until the pre-mission trust report is sent with it (POST /api/missions/<m>/start). Classic script:
 * window.TavaPreference. */
(function () {
  "use strict";
  const S = window.TavaSession;
  const { esc } = S;
  const { task, fill, card, labelSlider } = window.TavaPage;

  const prefKey = () => `pref.${S.state.mission}`;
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

  // The preference's screens (the one that fits the task), each shown while none is kept for this mission.
  const nodes = [
    {
      conditional_function: () => S.store.get(prefKey()) == null && task().objectives.length === 2,
      timeline: [
        {
          type: jsPsychHtmlSliderResponse,
          stimulus: () => card(`${fill(S.texts.mission_intro)}${S.texts.preference.prompt}`),
          labels: () => {
            const tk = task();
            return tk.paper
              ? [S.texts.preference.left, "Both equally", S.texts.preference.right]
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
          on_finish: (d) => S.store.set(prefKey(), 1 - d.response / 100),
        },
      ],
    },
    {
      conditional_function: () => S.store.get(prefKey()) == null && task().objectives.length > 2,
      timeline: [
        {
          type: jsPsychSurveyHtmlForm,
          preamble: () => card(`${fill(S.texts.mission_intro)}${fill(S.texts.allocation.prompt)}`),
          html: allocation,
          on_load: allocationLoad,
          button_label: "Continue",
          data: { tava: "preference" },
          on_finish: (d) => S.store.set(prefKey(), Object.fromEntries(task().objectives.map((o) => [o.id, +d.response[o.id]]))),
        },
      ],
    },
  ];

  window.TavaPreference = {
    nodes,
    /** The kept preference as POST /api/missions/<m>/start takes it. */
    body: () => preferenceBody(S.store.get(prefKey())),
    forget: () => S.store.del(prefKey()),
  };
})();
