// Panel 3: the parity fill (even-odd rule) of a polygon the user clicks, step by step. The image
// and the steps both come from POST /v1/fill: the image with the default visualization, the
// steps from `visualize: "steps"` (the rows the scanline algorithm worked on, each with its
// crossings in sorted order and the spans it filled).

import { Latest, describeError, postImage, postJson } from './api.js';
import { t } from './i18n.js';
import { createRasterView, imageFromSrc } from './raster.js';
import { normalizeParitySteps } from './steps.js';

const W = 40;
const H = 30;
const ZOOM = 18;

const PRESETS = {
  triangle: [[[4, 3], [36, 9], [15, 27]]],
  star: [[[20, 2], [28, 26], [7, 11], [33, 11], [12, 26]]],
  hole: [[[5, 4], [35, 4], [35, 26], [5, 26]], [[14, 10], [26, 10], [26, 20], [14, 20]]],
  bowtie: [[[5, 5], [35, 25], [35, 5], [5, 25]]],
};

const FILL = [0.30, 0.55, 0.95];

export function contoursToText(contours) {
  return contours.map((c) => c.map(([x, y]) => `${x},${y}`).join(' ')).join('\n');
}

export function textToContours(text) {
  return String(text)
    .split(/\n|\|/)
    .map((line) => line.trim().split(/\s+/).filter(Boolean).map((pair) => pair.split(',').map(Number)))
    .map((c) => c.filter((p) => p.length === 2 && p.every(Number.isFinite)))
    .filter((c) => c.length > 0);
}

export function createParityPanel(root, ctx) {
  const form = root.querySelector('#parity-controls');
  const canvas = root.querySelector('#parity-canvas');
  const info = root.querySelector('.step-info');
  const status = root.querySelector('.status');
  const stepInput = form.elements.step;
  const view = createRasterView(canvas, { width: W, height: H, zoom: ZOOM });
  const runner = new Latest(150);

  let contours = PRESETS.star.map((c) => c.map((p) => [...p]));
  let open = []; // the contour being clicked, not yet closed
  let step = 0;
  let rows = []; // the steps: [{ j, y, crossings: [{x, edge, count}], spans: [[i0, i1]] }]
  let edges = []; // [{edge, contour, from, to}] as the service numbered them
  let summary = null;
  let pending = true;
  let cursor = { i: 20, j: 15, on: false };
  let playing = 0;

  function shapes() {
    const all = [...contours, ...(open.length >= 3 ? [open] : [])].filter((c) => c.length >= 3);
    return all.length ? [{ contours: all, color: FILL }] : [];
  }

  function body(visualize) {
    const b = { width: W, height: H, background: [1, 1, 1], algorithm: 'parity', shapes: shapes() };
    if (visualize) b.visualize = visualize;
    return b;
  }

  function draw() {
    const row = rows[step];
    view.draw((g, z, layer) => {
      if (layer === 'under-grid') {
        if (row && step < rows.length - 1) {
          // Rows the walk has not reached yet: veiled, so the fill grows row by row.
          g.fillStyle = 'rgba(255, 255, 255, 0.82)';
          g.fillRect(0, (row.j + 1) * z, W * z, (H - row.j - 1) * z);
        }
        if (row) {
          g.fillStyle = 'rgba(255, 212, 59, 0.35)';
          g.fillRect(0, row.j * z, W * z, z);
          // Spans filled on this row
          g.fillStyle = 'rgba(201, 42, 42, 0.55)';
          for (const [i0, i1] of row.spans) g.fillRect(i0 * z, row.j * z, (i1 - i0) * z, z);
        }
        return;
      }
      // Contours (closed) and the open one
      g.lineWidth = 2.5;
      g.strokeStyle = '#1b1f24';
      const path = (c, close) => {
        g.beginPath();
        c.forEach(([x, y], k) => (k ? g.lineTo(x * z, y * z) : g.moveTo(x * z, y * z)));
        if (close) g.closePath();
        g.stroke();
      };
      contours.forEach((c) => path(c, true));
      if (open.length) {
        g.setLineDash([6, 4]);
        path(open, false);
        g.setLineDash([]);
      }
      for (const c of [...contours, open]) {
        for (const [x, y] of c) {
          g.fillStyle = '#1b1f24';
          g.beginPath();
          g.arc(x * z, y * z, 4, 0, 2 * Math.PI);
          g.fill();
        }
      }
      if (row) {
        // The edges this row crosses, in the colour of their crossing
        g.lineWidth = 5;
        row.crossings.forEach((c, k) => {
          const e = edges.find((x) => x.edge === c.edge);
          if (!e) return;
          g.strokeStyle = k % 2 ? 'rgba(201, 42, 42, 0.55)' : 'rgba(43, 138, 62, 0.55)';
          g.beginPath();
          g.moveTo(e.from[0] * z, e.from[1] * z);
          g.lineTo(e.to[0] * z, e.to[1] * z);
          g.stroke();
        });
        // The scanline through the pixel centres and its crossings, numbered in sorted order
        const yc = row.y * z;
        g.strokeStyle = '#e8590c';
        g.lineWidth = 2;
        g.beginPath();
        g.moveTo(0, yc);
        g.lineTo(W * z, yc);
        g.stroke();
        row.crossings.forEach((c, k) => {
          g.fillStyle = k % 2 ? '#c92a2a' : '#2b8a3e';
          g.beginPath();
          g.arc(c.x * z, yc, 6, 0, 2 * Math.PI);
          g.fill();
          g.fillStyle = '#1b1f24';
          g.font = '700 13px system-ui, sans-serif';
          g.fillText(String(k + 1), c.x * z - 4, yc - 10);
        });
      }
      if (cursor.on) {
        g.strokeStyle = '#1c7ed6';
        g.lineWidth = 2;
        g.strokeRect(cursor.i * z - 6, cursor.j * z - 6, 12, 12);
      }
    });
  }

  function fmt(x) {
    return String(Math.round(x * 1000) / 1000);
  }

  function showStep() {
    stepInput.max = String(Math.max(0, rows.length - 1));
    stepInput.value = String(step);
    const out = stepInput.parentElement.querySelector('output');
    const row = rows[step];
    out.textContent = rows.length ? `${step + 1} / ${rows.length}` : '0 / 0';
    stepInput.setAttribute('aria-valuetext', out.textContent);
    info.replaceChildren();
    if (row) {
      const h = document.createElement('h3');
      h.textContent = t('parity.row', { y: row.j, yc: fmt(row.y) });
      const dl = document.createElement('dl');
      const add = (term, value) => {
        const dt = document.createElement('dt');
        dt.textContent = term;
        const dd = document.createElement('dd');
        dd.textContent = value;
        dl.append(dt, dd);
      };
      add(t('parity.crossings'), row.crossings.map((c, k) => `${k + 1}: x = ${fmt(c.x)}${c.edge !== undefined ? ` (${t('parity.edge', { e: c.edge })})` : ''}`).join(', ') || t('parity.none'));
      add(t('parity.parity'), row.crossings.map((c, k) => {
        const count = c.count ?? k + 1;
        return `${count} (${t(count % 2 ? 'parity.in' : 'parity.out')})`;
      }).join(' → ') || t('parity.none'));
      add(t('parity.spans'), row.spans.map(([a, b]) => `[${a}, ${b})`).join(', ') || t('parity.none'));
      info.append(h, dl);
    }
    if (summary) {
      const p = document.createElement('p');
      p.className = 'summary';
      p.textContent = t('parity.summary', summary);
      info.append(p);
    }
    draw();
  }

  function render() {
    if (!ctx.isActive('parity')) {
      pending = true;
      return;
    }
    pending = false;
    const image = body();
    const stepsBody = body('steps');
    runner.run(
      async (signal) => {
        if (!image.shapes.length) return { img: null, steps: null };
        const [img, steps] = await Promise.all([
          postImage('v1/fill', image, { signal }),
          postJson('v1/fill', stepsBody, { signal }),
        ]);
        return { img, steps, el: await imageFromSrc(img.src) };
      },
      ({ img, steps, el }) => {
        view.setImage(el || null);
        const norm = steps ? normalizeParitySteps(steps) : { rows: [], edges: [], summary: null };
        rows = norm.rows;
        edges = norm.edges || [];
        summary = norm.summary;
        step = Math.min(step, Math.max(0, rows.length - 1));
        canvas.setAttribute('aria-label', t('parity.alt'));
        status.textContent = img ? t('time', { server: Number(img.stats.time_ms ?? 0).toFixed(1), total: img.roundTripMs.toFixed(0) }) : '';
        root.dataset.ready = '1';
        root.dataset.steps = String(rows.length);
        showStep();
      },
      (err) => { status.textContent = t('error', { msg: describeError(err) }); },
    );
  }

  function changed() {
    form.elements.contours.value = contoursToText([...contours, ...(open.length ? [open] : [])]);
    step = 0;
    render();
    draw();
    ctx.changed();
  }

  function addVertex(x, y) {
    open.push([x, y]);
    changed();
  }

  function closeContour() {
    if (open.length >= 3) contours.push(open);
    open = [];
    changed();
  }

  canvas.addEventListener('pointerdown', (e) => {
    const p = view.pixelAt(e);
    if (!p) return;
    addVertex(Math.round(p.x), Math.round(p.y));
  });
  canvas.addEventListener('keydown', (e) => {
    const d = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] }[e.key];
    if (d) {
      e.preventDefault();
      cursor = { i: Math.min(W, Math.max(0, cursor.i + d[0])), j: Math.min(H, Math.max(0, cursor.j + d[1])), on: true };
      draw();
    } else if (e.key === ' ') {
      e.preventDefault();
      addVertex(cursor.i, cursor.j);
    } else if (e.key === 'Enter') {
      e.preventDefault();
      closeContour();
    } else if (e.key === 'Backspace') {
      e.preventDefault();
      open.pop();
      changed();
    }
  });
  canvas.addEventListener('focus', () => { cursor.on = true; draw(); });
  canvas.addEventListener('blur', () => { cursor.on = false; draw(); });

  form.addEventListener('submit', (e) => e.preventDefault());
  form.elements.preset.addEventListener('change', () => {
    const preset = PRESETS[form.elements.preset.value];
    if (!preset) return;
    contours = preset.map((c) => c.map((p) => [...p]));
    open = [];
    changed();
  });
  form.elements.contours.addEventListener('input', () => {
    contours = textToContours(form.elements.contours.value).filter((c) => c.length >= 3);
    open = [];
    step = 0;
    render();
    ctx.changed();
  });
  form.querySelector('[data-action=close]').addEventListener('click', closeContour);
  form.querySelector('[data-action=clear]').addEventListener('click', () => {
    contours = [];
    open = [];
    form.elements.preset.value = '';
    changed();
  });

  function go(to) {
    step = Math.max(0, Math.min(rows.length - 1, to));
    showStep();
    ctx.changed();
  }
  function stop() {
    clearInterval(playing);
    playing = 0;
    const play = form.querySelector('[data-action=play]');
    play.classList.remove('playing');
    play.setAttribute('aria-label', t('step.play'));
  }
  form.querySelector('[data-action=first]').addEventListener('click', () => { stop(); go(0); });
  form.querySelector('[data-action=prev]').addEventListener('click', () => { stop(); go(step - 1); });
  form.querySelector('[data-action=next]').addEventListener('click', () => { stop(); go(step + 1); });
  form.querySelector('[data-action=last]').addEventListener('click', () => { stop(); go(rows.length - 1); });
  form.querySelector('[data-action=play]').addEventListener('click', (e) => {
    if (playing) return stop();
    if (step >= rows.length - 1) go(0);
    e.currentTarget.classList.add('playing');
    e.currentTarget.setAttribute('aria-label', t('step.pause'));
    playing = setInterval(() => (step >= rows.length - 1 ? stop() : go(step + 1)), 350);
    return undefined;
  });
  stepInput.addEventListener('input', () => { stop(); go(Number(stepInput.value)); });
  form.querySelector('[data-action=copy]').addEventListener('click', () => ctx.copyImageLink('fill', body()));

  return {
    name: 'parity',
    apply(params) {
      if (typeof params.c === 'string') {
        contours = textToContours(params.c).filter((c) => c.length >= 3).slice(0, 32).map((c) => c.slice(0, 256));
      }
      open = [];
      step = Math.max(0, Math.floor(Number(params.step) || 0));
      form.elements.contours.value = contoursToText(contours);
      render();
      draw();
    },
    params: () => ({ c: contours.map((c) => c.map(([x, y]) => `${x},${y}`).join(' ')).join('|'), step: String(step) }),
    show() {
      if (pending) render();
      draw();
    },
    relang() {
      showStep();
    },
  };
}
