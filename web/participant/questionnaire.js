/* tava — a questionnaire of the study file as a page (jsPsych survey-html-form). The definition comes from the
 * server (GET /api/state: questionnaires, each {id, title, intro, placement, items} with the items in the order
 * this participant sees them); the page holds no texts of its own. Every response type of the study file:
 * likert (radio buttons, one per line on phones), slider (must be moved), choice (a list), number, text.
 * The server checks every answer again. Classic script: window.TavaQuestionnaire. */
(function () {
  "use strict";
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);

  function likert(it, title, name) {
    const n = +it.points;
    const a = it.anchors || [];
    const label = (p) => (a.length === n ? a[p - 1] : p === 1 && a.length === 2 ? a[0] : p === n && a.length === 2 ? a[1] : "");
    const opts = [];
    for (let p = 1; p <= n; p++) {
      const l = label(p);
      opts.push(`<label class="q-opt"><input type="radio" name="${name}" value="${p}"${it.required ? " required" : ""}>
        <span class="q-opt-num">${p}</span>${l ? `<span class="q-opt-text">${esc(l)}</span>` : ""}</label>`);
    }
    return `<fieldset class="q-item q-likert" data-points="${n}"><legend id="${name}-l">${title}</legend>
      <div class="q-opts" role="radiogroup" aria-labelledby="${name}-l">${opts.join("")}</div></fieldset>`;
  }
  function slider(it, title, name) {
    const a = it.anchors || [];
    const mid = Math.round(((+it.min + +it.max) / 2 - it.min) / it.step) * it.step + +it.min;
    return `<fieldset class="q-item q-slider"><legend id="${name}-l">${title}</legend>
      <input type="range" class="tava-range untouched q-range${it.required ? " q-required" : ""}" name="${name}" min="${it.min}"
        max="${it.max}" step="${it.step}" value="${mid}" aria-labelledby="${name}-l" aria-valuetext="not answered yet">
      <div class="range-ends"><span>${esc(a[0] || it.min)}</span><span>${esc(a[1] || it.max)}</span></div></fieldset>`;
  }
  function choice(it, title, name) {
    const opts = it.options.map((o) => `<option value="${esc(o)}">${esc(o)}</option>`).join("");
    return `<div class="form-row q-item"><label for="${name}">${title}</label>
      <select id="${name}" name="${name}"${it.required ? " required" : ""}><option value="" selected${it.required ? " disabled" : ""}>Please choose…</option>${opts}</select></div>`;
  }
  function number(it, title, name) {
    const step = +it.step > 0 ? it.step : "any";
    return `<div class="form-row q-item"><label for="${name}">${title}</label>
      <input id="${name}" name="${name}" type="number" min="${it.min}" max="${it.max}" step="${step}" inputmode="decimal"${it.required ? " required" : ""}></div>`;
  }
  function text(it, title, name) {
    const long = +it.max_length > 120;
    const field = long
      ? `<textarea id="${name}" name="${name}" maxlength="${it.max_length}" rows="3"${it.required ? " required" : ""}></textarea>`
      : `<input id="${name}" name="${name}" type="text" maxlength="${it.max_length}"${it.required ? " required" : ""}>`;
    return `<div class="form-row q-item${long ? " q-long" : ""}"><label for="${name}">${title}</label>${field}</div>`;
  }
  const render = { likert, slider, choice, number, text };

  // Form field names are prefixed so that no item id can clash with the plugin's own names.
  const field = (it) => `q_${it.id}`;

  /** The form's HTML: every item in the order the server sent, numbered from 1 (a page of a longer questionnaire:
   *  its items, numbered on from `q.first` items before it). */
  function form(q) {
    const optional = q.items.some((it) => !it.required) ? `<p class="tava-muted">Questions marked “optional” may be left blank.</p>` : "";
    const items = q.items.map((it, i) => {
      const title = `${(q.first || 0) + i + 1}. ${esc(it.text)}${it.required ? "" : ` <span class="q-optional">(optional)</span>`}`;
      return render[it.type](it, title, field(it));
    });
    return `<div class="tava-form q-form" data-questionnaire="${esc(q.id)}">${optional}${items.join("")}</div>`;
  }

  /** Required sliders must be moved before the page can be left (a slider has a value before it is touched);
   *  an optional slider left untouched is not sent (disabled when the form is submitted). */
  function onLoad() {
    const formEl = document.querySelector("#jspsych-survey-html-form");
    const btn = document.querySelector("#jspsych-survey-html-form-next");
    if (!formEl || !btn) return;
    const ranges = [...formEl.querySelectorAll(".q-range")];
    const required = ranges.filter((r) => r.classList.contains("q-required"));
    const status = document.createElement("p");
    status.className = "range-hint";
    status.setAttribute("aria-live", "polite");
    btn.before(status);
    const update = () => {
      const left = required.filter((r) => r.classList.contains("untouched")).length;
      btn.disabled = left > 0;
      status.textContent = !ranges.length ? "" : left > 0 ? `Please move every slider (${left} still to answer).` : "All sliders answered.";
    };
    ranges.forEach((r) => {
      const mark = () => {
        r.classList.remove("untouched");
        r.setAttribute("aria-valuetext", r.value);
        update();
      };
      ["input", "change"].forEach((ev) => r.addEventListener(ev, mark, { passive: true }));
      // a mouse press answers at once; a finger only by what it does (a tap or a horizontal drag changes the
      // value): a vertical swipe that starts on the slider scrolls the page and gives the slider back (the guard)
      r.addEventListener("pointerdown", (e) => e.pointerType !== "touch" && mark());
      window.TavaSliderGuard(r);
      r.addEventListener("tava-restored", () => {
        if (r.classList.contains("untouched")) r.setAttribute("aria-valuetext", "not answered yet");
        update();
      });
      r.addEventListener("keydown", (e) => {
        if (e.key.startsWith("Arrow") || e.key === "Home" || e.key === "End") mark();
      });
    });
    formEl.addEventListener(
      "submit",
      () => ranges.filter((r) => r.classList.contains("untouched")).forEach((r) => (r.disabled = true)),
      true
    );
    update();
  }

  /** The answers of a submitted form as the server takes them: {item id: number | text}; blank optional items
   *  and untouched optional sliders are left out. */
  function collect(q, response) {
    const out = {};
    for (const it of q.items) {
      const raw = response[field(it)];
      if (raw == null || raw === "") continue;
      out[it.id] = it.type === "choice" || it.type === "text" ? String(raw) : +raw;
    }
    return out;
  }

  window.TavaQuestionnaire = { form, onLoad, collect };
})();
