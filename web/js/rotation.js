// Panel 5: the lecture's rotation problems. GET /v1/problems/rotation gives the problems,
// POST /v1/transform every step with its matrix (typeset with KaTeX), the composite and the
// rotated point; POST /v1/check grades the answer typed in the students' notation.

import { ApiError, describeError, getJson, postJson } from './api.js';
import { fromParams, readForm, toParams, writeForm } from './form.js';
import { lang, t } from './i18n.js';
import { typeset } from './katex.js';
import { createView3d } from './view3d.js';

const DEFAULTS = { set: 'v1', seed: 1, conv: 'column', problem: '' };
const AXES = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };

let checkTakesLang = null;
/** Whether POST /v1/check accepts `lang`, as the service's own OpenAPI document says. */
async function checkAcceptsLang() {
  if (checkTakesLang === null) {
    try {
      const doc = await getJson('openapi.json');
      checkTakesLang = Boolean(doc.components?.schemas?.CheckRequest?.properties?.lang);
    } catch {
      checkTakesLang = false;
    }
  }
  return checkTakesLang;
}

/** SymPy-style exact text ("5/2 - 5*sqrt(3)/2") as TeX. */
function exactTex(s) {
  return String(s)
    .replace(/sqrt\((\d+)\)/g, '\\sqrt{$1}')
    .replace(/\(([^()]*)\)\/(\d+)/g, '\\frac{$1}{$2}')
    .replace(/(\d+)\/(\d+)/g, '\\tfrac{$1}{$2}')
    .replace(/\*/g, '');
}

const num = (x) => {
  const r = Math.round(x * 1e4) / 1e4;
  return Object.is(r, -0) ? '0' : String(r);
};

function columnTex(values) {
  return `\\begin{pmatrix}${values.join('\\\\')}\\end{pmatrix}`;
}

/** "/answer/matrix/1/2" as a person reads it, 1-based: "M[2,3]"; "/answer/point/1" as "y′". */
function entryName(pointer) {
  const m = /^\/answer\/matrix\/(\d+)\/(\d+)$/.exec(pointer);
  if (m) return `M[${Number(m[1]) + 1},${Number(m[2]) + 1}]`;
  const p = /^\/answer\/point\/(\d)$/.exec(pointer);
  if (p) return `${'xyz'[Number(p[1])]}′`;
  return pointer;
}

function rowTex(values) {
  return `\\begin{pmatrix}${values.join(' & ')}\\end{pmatrix}`;
}

function labelTex(label) {
  // Labels are like "R_x(60)", "T(-5,-5,-5)", "R_u(60)": valid TeX already.
  return String(label)
    .replace(/°/g, '^\\circ')
    .replace(/^(R_\{?\w+\}?)\((-?[\d.]+)\)$/, '$1($2^\\circ)');
}

export function createRotationPanel(root, ctx) {
  const form = root.querySelector('#rot-controls');
  const list = root.querySelector('.problems');
  const text = root.querySelector('.problem-text');
  const steps = root.querySelector('.steps');
  const composite = root.querySelector('.composite');
  const status = root.querySelector('.status');
  const answerForm = root.querySelector('#rot-answer');
  const matrixBox = answerForm.querySelector('.matrix-input');
  const pointBox = answerForm.querySelector('.point-input');
  const feedback = answerForm.querySelector('.feedback');
  const view = createView3d(root.querySelector('#rot-view'));

  let state = { ...DEFAULTS };
  let problems = [];
  let loadedSet = null;
  let current = null; // { problem, request, answer }
  let pending = true;
  let generation = 0;

  // The answer grid: 4×4 matrix and the point, text inputs for the students' notation.
  const cells = [];
  for (let r = 0; r < 4; r++) {
    for (let c = 0; c < 4; c++) {
      const input = document.createElement('input');
      input.type = 'text';
      input.name = `m${r}${c}`;
      input.autocomplete = 'off';
      input.spellcheck = false;
      input.required = true;
      input.dataset.pointer = `/answer/matrix/${r}/${c}`;
      cells.push(input);
      matrixBox.append(input);
    }
  }
  const pointCells = ['x', 'y', 'z'].map((name, i) => {
    const label = document.createElement('label');
    label.textContent = `${name}′ `;
    const input = document.createElement('input');
    input.type = 'text';
    input.name = `p${i}`;
    input.autocomplete = 'off';
    input.spellcheck = false;
    input.required = true;
    input.dataset.pointer = `/answer/point/${i}`;
    label.append(input);
    pointBox.append(label);
    return input;
  });

  function labelCells() {
    cells.forEach((input, k) => input.setAttribute('aria-label', `${t('rot.matrix')} ${Math.floor(k / 4) + 1},${(k % 4) + 1}`));
  }
  labelCells();

  function setQuery() {
    if (state.set === 'v1') return 'v1/problems/rotation?variant=1';
    if (state.set === 'v2') return 'v1/problems/rotation?variant=2';
    return `v1/problems/rotation?seed=${Math.round(state.seed)}&count=6`;
  }

  function problemText(p) {
    return (lang() === 'ru' ? p.text_ru : p.text_en) || p.text_en || p.text_ru || p.id;
  }

  function drawList() {
    list.replaceChildren();
    for (const p of problems) {
      const label = document.createElement('label');
      label.className = 'chip';
      const input = document.createElement('input');
      input.type = 'radio';
      input.name = 'problem';
      input.value = p.id;
      input.checked = p.id === state.problem;
      input.addEventListener('change', () => {
        state.problem = p.id;
        ctx.changed();
        solve();
      });
      const strong = document.createElement('strong');
      strong.textContent = p.id;
      const span = document.createElement('span');
      span.textContent = problemText(p);
      label.append(input, strong, span);
      list.append(label);
    }
  }

  function requestOf(p) {
    return { ...p.request, convention: state.conv };
  }

  async function load() {
    const query = setQuery();
    if (loadedSet === query) return;
    const set = await getJson(query);
    problems = set.problems || [];
    loadedSet = query;
    if (!problems.some((p) => p.id === state.problem)) state.problem = problems[0]?.id || '';
    drawList();
  }

  function axisOf(request) {
    const rot = request.rotation;
    if (!rot) return null;
    const raw = typeof rot.axis === 'string' ? AXES[rot.axis] : rot.axis;
    const len = Math.hypot(...raw);
    if (!len) return null;
    const sign = request.handedness === 'left' ? -1 : 1;
    return { c: rot.through || [0, 0, 0], u: raw.map((x) => x / len), angle: (sign * rot.angle_deg * Math.PI) / 180 };
  }

  async function showSteps(answer, request) {
    steps.replaceChildren();
    const heading = root.querySelector('.rot-steps h3') || document.createElement('h3');
    heading.textContent = t('rot.steps');
    steps.before(heading);
    const jobs = [];
    for (const step of answer.steps || []) {
      const li = document.createElement('li');
      const math = document.createElement('div');
      math.className = 'math';
      li.append(math);
      steps.append(li);
      jobs.push(typeset(math, `${labelTex(step.label)} = ${step.latex}`));
    }
    const labels = (answer.steps || []).map((s) => labelTex(s.label));
    const product = (request.convention === 'row' ? labels : [...labels].reverse()).join(' \\cdot ');
    composite.replaceChildren();
    const h = document.createElement('h3');
    h.textContent = t('rot.composite');
    const m = document.createElement('div');
    m.className = 'math';
    const ph = document.createElement('h3');
    ph.textContent = t('rot.point');
    const p = document.createElement('div');
    p.className = 'math';
    composite.append(h, m, ph, p);
    jobs.push(typeset(m, `M = ${labels.length > 1 ? `${product} = ` : ''}${answer.latex}`));
    if (answer.point && request.point) {
      const exact = answer.point_exact;
      const after = exact ? exact.map(exactTex) : answer.point.map(num);
      const pt = [...request.point.map(num), '1'];
      const lhs = request.convention === 'row' ? `${rowTex(pt)} M` : `M ${columnTex(pt)}`;
      const vec = request.convention === 'row' ? rowTex : columnTex;
      const approx = exact ? ` \\approx ${vec([...answer.point.map(num), '1'])}` : '';
      jobs.push(typeset(p, `${lhs} = ${vec([...after, '1'])}${approx}`));
    } else {
      ph.remove();
      p.remove();
    }
    await Promise.all(jobs);
  }

  async function solve() {
    const mine = ++generation;
    feedback.replaceChildren();
    for (const input of [...cells, ...pointCells]) input.removeAttribute('aria-invalid');
    const problem = problems.find((p) => p.id === state.problem);
    if (!problem) return;
    const request = requestOf(problem);
    text.textContent = `${problem.id}. ${problemText(problem)}`;
    try {
      const answer = await postJson('v1/transform', request);
      if (mine !== generation) return;
      current = { problem, request, answer };
      pointBox.hidden = !request.point;
      for (const input of pointCells) input.required = Boolean(request.point);
      await showSteps(answer, request);
      if (request.point && answer.point) view.set({ before: request.point, after: answer.point, axis: axisOf(request) });
      status.textContent = '';
      root.dataset.ready = '1';
    } catch (err) {
      status.textContent = t('error', { msg: describeError(err) });
    }
  }

  async function refresh() {
    if (!ctx.isActive('rotation')) {
      pending = true;
      return;
    }
    pending = false;
    try {
      await load();
      await solve();
    } catch (err) {
      status.textContent = t('error', { msg: describeError(err) });
    }
  }

  form.addEventListener('change', () => {
    state = { ...readForm(form, DEFAULTS), problem: state.problem };
    form.elements.seed.disabled = state.set !== 'seed';
    ctx.changed();
    refresh();
  });
  form.addEventListener('submit', (e) => e.preventDefault());

  answerForm.querySelector('[data-action=identity]').addEventListener('click', () => {
    cells.forEach((input, k) => { input.value = Math.floor(k / 4) === k % 4 ? '1' : '0'; });
    if (current?.request.point) pointCells.forEach((input, i) => { input.value = String(current.request.point[i]); });
  });

  answerForm.addEventListener('submit', async (e) => {
    e.preventDefault();
    if (!current) return;
    const body = {
      problem: current.request,
      answer: { matrix: [0, 1, 2, 3].map((r) => cells.slice(r * 4, r * 4 + 4).map((i) => i.value.trim())) },
    };
    if (current.request.point) body.answer.point = pointCells.map((i) => i.value.trim());
    if (await checkAcceptsLang()) body.lang = lang();
    for (const input of [...cells, ...pointCells]) input.removeAttribute('aria-invalid');
    feedback.replaceChildren();
    feedback.className = 'feedback';
    try {
      const result = await postJson('v1/check', body);
      showFeedback(result);
    } catch (err) {
      feedback.classList.add('bad');
      const p = document.createElement('p');
      p.textContent = describeError(err);
      feedback.append(p);
      if (err instanceof ApiError) markInvalid((err.problem.errors || []).map((x) => x.pointer));
    }
  });

  function markInvalid(pointers) {
    for (const input of [...cells, ...pointCells]) {
      if (pointers.includes(input.dataset.pointer)) input.setAttribute('aria-invalid', 'true');
    }
  }

  function showFeedback(result) {
    feedback.classList.add(result.correct ? 'good' : 'bad');
    const head = document.createElement('p');
    head.className = 'verdict';
    head.textContent = result.correct
      ? t('rot.correct')
      : t('rot.wrong', { score: Number(result.score).toFixed(2), err: num(result.max_abs_error ?? 0) });
    feedback.append(head);
    const diagnosis = result.diagnosis || [];
    if (diagnosis.length) {
      const ul = document.createElement('ul');
      ul.className = 'diagnosis';
      for (const d of diagnosis) {
        const li = document.createElement('li');
        li.dataset.code = d.code;
        li.textContent = d.message;
        ul.append(li);
      }
      feedback.append(ul);
    }
    const wrong = result.entries_wrong || [];
    if (wrong.length) {
      markInvalid(wrong.map((w) => w.pointer));
      const p = document.createElement('p');
      p.className = 'entries';
      p.textContent = t('rot.wrong.entries', {
        list: wrong.slice(0, 6).map((w) => `${entryName(w.pointer)}: ${t('rot.expected', { e: num(w.expected), g: typeof w.got === 'number' ? num(w.got) : w.got })}`).join('; ') + (wrong.length > 6 ? '; …' : ''),
      });
      feedback.append(p);
    }
  }

  return {
    name: 'rotation',
    apply(params) {
      const next = fromParams(form, DEFAULTS, params);
      next.problem = typeof params.problem === 'string' ? params.problem : '';
      state = next;
      writeForm(form, { set: state.set, seed: state.seed, conv: state.conv });
      form.elements.seed.disabled = state.set !== 'seed';
      loadedSet = null;
      refresh();
    },
    params: () => toParams(state),
    show() {
      if (pending) refresh();
    },
    relang() {
      labelCells();
      if (problems.length) drawList();
      if (current) {
        text.textContent = `${current.problem.id}. ${problemText(current.problem)}`;
        const heading = root.querySelector('.rot-steps h3');
        if (heading) heading.textContent = t('rot.steps');
        const hs = composite.querySelectorAll('h3');
        if (hs[0]) hs[0].textContent = t('rot.composite');
        if (hs[1]) hs[1].textContent = t('rot.point');
      }
    },
  };
}
