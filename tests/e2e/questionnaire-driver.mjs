// Answers a questionnaire page of the testbed (web/participant/questionnaire.js) as a participant would: every
// item with the mouse or keyboard, deterministically, and returns what it answered with the order shown, so
// tests can compare the exports with exactly what was given.

/** The questionnaire page on screen: {id, items: [{id, type, required, points, min, max, step, options}]}, from the
 *  page's own definition (GET /api/state), in the order the page shows them; null when none is shown. */
export async function shownQuestionnaire(page) {
  return page.evaluate(() => {
    const form = document.querySelector(".q-form");
    if (!form) return null;
    const id = form.dataset.questionnaire;
    const st = window.tavaState && window.tavaState();
    const q = st && (st.questionnaires || []).find((x) => x.id === id);
    const shown = [...form.querySelectorAll("[name^='q_']")].map((e) => e.name.slice(2));
    const order = [...new Set(shown)];
    return q ? { id, items: order.map((i) => q.items.find((it) => it.id === i)) } : { id, items: [] };
  });
}

/** Answers the page's items (item k of the page gets answer k) and submits; returns {id, answers, order}. */
export async function answerQuestionnaire(page, { skipOptional = false } = {}) {
  const q = await shownQuestionnaire(page);
  const answers = {};
  for (let k = 0; k < q.items.length; k++) {
    const it = q.items[k];
    const name = `q_${it.id}`;
    if (skipOptional && !it.required) continue;
    switch (it.type) {
      case "likert": {
        const p = 1 + (k % it.points);
        await page.locator(`input[name="${name}"][value="${p}"]`).check();
        answers[it.id] = p;
        break;
      }
      case "slider": {
        // keyboard: the slider starts in the middle of its range; k + 1 steps right (or left when at the top)
        const r = page.locator(`input[name="${name}"]`);
        await r.focus();
        const start = +(await r.inputValue());
        const n = k + 1;
        const key = start + n * it.step <= it.max ? "ArrowRight" : "ArrowLeft";
        for (let i = 0; i < n; i++) await page.keyboard.press(key);
        answers[it.id] = +(await r.inputValue());
        break;
      }
      case "choice": {
        const option = it.options[k % it.options.length];
        await page.selectOption(`select[name="${name}"]`, option);
        answers[it.id] = option;
        break;
      }
      case "number": {
        const step = +it.step > 0 ? +it.step : 1;
        const v = Math.min(+it.max, +it.min + step * (k + 3));
        await page.fill(`input[name="${name}"]`, String(v));
        answers[it.id] = v;
        break;
      }
      case "text": {
        const v = `answer ${k + 1}, "quoted"`;
        await page.fill(`[name="${name}"]`, v);
        answers[it.id] = v;
        break;
      }
      default:
        throw new Error(`questionnaire driver: item type ${it.type}`);
    }
  }
  await page.click("#jspsych-survey-html-form-next");
  return { id: q.id, answers, order: q.items.map((it) => it.id) };
}
