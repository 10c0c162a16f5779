// Panel 4: the seed fill on a raster the user draws (or a preset with a leak through a diagonal
// gap), 4- against 8-connectivity, the lecture's pixel stack against the span fill, animated from
// the service's own record of the order of filling (POST /v1/fill with the raster as a PNG).

import { Latest, describeError, postJson } from './api.js';
import { fromParams, readForm, toParams, updateOutputs, writeForm } from './form.js';
import { t } from './i18n.js';
import { createRasterView } from './raster.js';
import { normalizeSeedSteps } from './steps.js';

const W = 32;
const H = 24;
const DEFAULTS = { conn: '4', method: 'stack', tool: 'wall', zoom: 20 };
const FILL = [0.30, 0.55, 0.95];

/** Walls of a preset: a Uint8Array of W·H, 1 = boundary pixel; and its seed. */
function preset(name) {
  const walls = new Uint8Array(W * H);
  const set = (i, j) => { if (i >= 0 && j >= 0 && i < W && j < H) walls[j * W + i] = 1; };
  const frame = () => {
    for (let i = 0; i < W; i++) { set(i, 0); set(i, H - 1); }
    for (let j = 0; j < H; j++) { set(0, j); set(W - 1, j); }
  };
  let seed = [6, 12];
  if (name === 'gap') {
    // Two rooms; the wall between them steps one pixel right at row 12, leaving two open pixels
    // that touch only at a corner: 8-neighbours pass there, 4-neighbours do not.
    frame();
    for (let j = 0; j < H; j++) set(j < 12 ? 15 : 16, j);
  } else if (name === 'ring') {
    // A circle drawn with 8-connected (Bresenham) steps: its diagonal steps leak for 8-neighbours.
    const cx = 15; const cy = 11; const r = 9;
    let x = r; let y = 0; let err = 1 - r;
    while (x >= y) {
      for (const [a, b] of [[x, y], [y, x], [-y, x], [-x, y], [-x, -y], [-y, -x], [y, -x], [x, -y]]) set(cx + a, cy + b);
      y++;
      if (err < 0) err += 2 * y + 1;
      else { x--; err += 2 * (y - x) + 1; }
    }
    seed = [cx, cy];
  } else if (name === 'maze') {
    frame();
    for (let j = 1; j < 18; j++) set(8, j);
    for (let j = 6; j < H - 1; j++) set(16, j);
    for (let j = 1; j < 18; j++) set(24, j);
    for (let i = 9; i < 14; i++) set(i, 12);
    for (let i = 17; i < 22; i++) set(i, 6);
    seed = [3, 3];
  } else if (name !== 'empty') {
    return preset('gap');
  }
  return { walls, seed };
}

function wallsToParam(walls) {
  const bytes = new Uint8Array(Math.ceil((W * H) / 8));
  walls.forEach((v, k) => { if (v) bytes[k >> 3] |= 1 << (k & 7); });
  return btoa(String.fromCharCode(...bytes)).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function wallsFromParam(text) {
  try {
    const bin = atob(String(text).replace(/-/g, '+').replace(/_/g, '/'));
    if (bin.length !== Math.ceil((W * H) / 8)) return null;
    const walls = new Uint8Array(W * H);
    for (let k = 0; k < W * H; k++) walls[k] = (bin.charCodeAt(k >> 3) >> (k & 7)) & 1;
    return walls;
  } catch {
    return null;
  }
}

/** The raster as a PNG (base64, no data: prefix): walls black, the rest white. */
function rasterPng(walls) {
  const c = document.createElement('canvas');
  c.width = W;
  c.height = H;
  const g = c.getContext('2d');
  const data = g.createImageData(W, H);
  walls.forEach((v, k) => {
    const b = v ? 0 : 255;
    data.data.set([b, b, b, 255], k * 4);
  });
  g.putImageData(data, 0, 0);
  return c.toDataURL('image/png').split(',')[1];
}

export function createSeedPanel(root, ctx) {
  const form = root.querySelector('#seed-controls');
  const canvas = root.querySelector('#seed-canvas');
  const info = root.querySelector('.step-info');
  const status = root.querySelector('.status');
  const stepInput = form.elements.step;
  const view = createRasterView(canvas, { width: W, height: H, zoom: DEFAULTS.zoom });
  const runner = new Latest(150);

  let state = { ...DEFAULTS };
  let { walls, seed } = preset('gap');
  let record = null; // the service's steps (normalizeSeedSteps)
  let step = 0;
  let pending = true;
  let cursor = { i: seed[0], j: seed[1], on: false };
  let playing = 0;

  function body(visualize) {
    const b = {
      image: rasterPng(walls),
      algorithm: 'seed',
      connectivity: Number(state.conn),
      seed_method: state.method,
      region: 'boundary',
      seeds: [seed],
      fill_color: FILL,
      boundary_color: [0, 0, 0],
    };
    if (visualize) b.visualize = visualize;
    return b;
  }

  const total = () => record?.steps.length || 0;

  function draw() {
    const n = total();
    const shown = Math.min(step, n);
    const stack = record ? record.stackAfter(shown) : [];
    const current = shown > 0 ? record.steps[shown - 1] : null;
    view.draw((g, z, layer) => {
      if (layer === 'under-grid') {
        g.fillStyle = '#ffffff';
        g.fillRect(0, 0, W * z, H * z);
        walls.forEach((v, k) => {
          if (!v) return;
          g.fillStyle = '#1b1f24';
          g.fillRect((k % W) * z, Math.floor(k / W) * z, z, z);
        });
        // Repainted so far, each pixel coloured by when it was repainted (first deep blue, last
        // light green): the order of filling
        const last = Math.max(1, record ? record.filled - 1 : 1);
        for (let k = 0; k < shown; k++) {
          const { repaint: r, rank } = record.steps[k];
          if (!r) continue;
          for (let x = r.x0; x < r.x1; x++) {
            const f = (rank + x - r.x0) / last;
            g.fillStyle = `hsl(${228 - 95 * f}, 68%, ${36 + 34 * f}%)`;
            g.fillRect(x * z, r.y * z, z, z);
          }
        }
        return;
      }
      // The stack after this step: outlined cells, the top one thicker
      stack.forEach(([i, j], k) => {
        const top = k === stack.length - 1;
        g.strokeStyle = top ? '#e8590c' : 'rgba(232, 89, 12, 0.8)';
        g.lineWidth = top ? 4 : 2;
        g.strokeRect(i * z + 3, j * z + 3, z - 6, z - 6);
      });
      if (current?.repaint) {
        const r = current.repaint;
        g.strokeStyle = '#c92a2a';
        g.lineWidth = 3;
        g.strokeRect(r.x0 * z + 1.5, r.y * z + 1.5, (r.x1 - r.x0) * z - 3, z - 3);
      }
      if (current?.pop) {
        const [i, j] = current.pop;
        g.fillStyle = '#c92a2a';
        g.beginPath();
        g.arc((i + 0.5) * z, (j + 0.5) * z, z * 0.16, 0, 2 * Math.PI);
        g.fill();
      }
      // The seed: a ring with a cross
      const [si, sj] = seed;
      g.strokeStyle = '#2b8a3e';
      g.lineWidth = 3;
      g.beginPath();
      g.arc((si + 0.5) * z, (sj + 0.5) * z, z * 0.36, 0, 2 * Math.PI);
      g.moveTo((si + 0.5) * z, sj * z + 2);
      g.lineTo((si + 0.5) * z, (sj + 1) * z - 2);
      g.moveTo(si * z + 2, (sj + 0.5) * z);
      g.lineTo((si + 1) * z - 2, (sj + 0.5) * z);
      g.stroke();
      if (cursor.on) {
        g.strokeStyle = '#1c7ed6';
        g.lineWidth = 2;
        g.setLineDash([4, 3]);
        g.strokeRect(cursor.i * z + 1, cursor.j * z + 1, z - 2, z - 2);
        g.setLineDash([]);
      }
    });
  }

  const xy = ([x, y]) => `(${x}, ${y})`;

  function showStep() {
    const n = total();
    stepInput.max = String(n);
    stepInput.value = String(step);
    const out = stepInput.parentElement.querySelector('output');
    out.textContent = `${step} / ${n}`;
    stepInput.setAttribute('aria-valuetext', out.textContent);
    root.dataset.step = String(step);
    info.replaceChildren();
    const h = document.createElement('h3');
    const current = step > 0 && record ? record.steps[step - 1] : null;
    if (!current) h.textContent = t('seed.step0', { x: seed[0], y: seed[1] });
    else if (!current.pop) h.textContent = t('seed.step.seed', { k: step, total: n, p: xy(current.push[0] || seed) });
    else if (current.repaint) {
      const r = current.repaint;
      h.textContent = t('seed.step.repaint', {
        k: step, total: n, p: xy(current.pop), run: r.x1 - r.x0 === 1 ? xy([r.x0, r.y]) : `[${r.x0}, ${r.x1}) × ${r.y}`, pushed: current.push.length,
      });
    } else h.textContent = t('seed.step.skip', { k: step, total: n, p: xy(current.pop) });
    info.append(h);
    if (record) {
      const stack = record.stackAfter(step);
      const p = document.createElement('p');
      p.className = 'stack';
      const label = document.createElement('strong');
      label.textContent = `${t('seed.stack', { count: stack.length })}: `;
      const top = [...stack].reverse();
      p.append(label, stack.length ? top.slice(0, 24).map(xy).join(' ') + (stack.length > 24 ? ' …' : '') : t('seed.stack.empty'));
      info.append(p);
      const s = document.createElement('p');
      s.className = 'summary';
      s.textContent = t('seed.summary', { filled: record.filled, max: record.maxStack, steps: n });
      info.append(s);
    }
    draw();
  }

  function render() {
    if (!ctx.isActive('seed')) {
      pending = true;
      return;
    }
    pending = false;
    const orderBody = body('steps');
    runner.run(
      async (signal) => {
        const t0 = performance.now();
        const answer = await postJson('v1/fill', orderBody, { signal });
        answer.roundTripMs = performance.now() - t0;
        return answer;
      },
      (answer) => {
        record = normalizeSeedSteps(answer);
        step = Math.min(step, record.steps.length);
        status.textContent = t('time', { server: Number(record.timeMs ?? 0).toFixed(1), total: answer.roundTripMs.toFixed(0) });
        canvas.setAttribute('aria-label', t('seed.alt'));
        root.dataset.ready = '1';
        root.dataset.filled = String(record.filled);
        root.dataset.total = String(record.steps.length);
        showStep();
      },
      (err) => {
        record = null;
        status.textContent = t('error', { msg: describeError(err) });
        showStep();
      },
    );
  }

  function changed({ keepStep = false } = {}) {
    if (!keepStep) step = 0;
    stop();
    render();
    draw();
    ctx.changed();
  }

  function act(i, j, tool) {
    if (tool === 'seed') {
      if (walls[j * W + i]) return;
      seed = [i, j];
    } else {
      if (i === seed[0] && j === seed[1]) return;
      walls[j * W + i] ^= 1;
    }
    form.elements.preset.value = '';
    changed();
  }

  let painting = null;
  canvas.addEventListener('pointerdown', (e) => {
    const p = view.pixelAt(e);
    if (!p) return;
    canvas.setPointerCapture(e.pointerId);
    if (state.tool === 'wall') painting = walls[p.j * W + p.i] ? 0 : 1;
    act(p.i, p.j, state.tool);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (painting === null || !canvas.hasPointerCapture(e.pointerId)) return;
    const p = view.pixelAt(e);
    if (!p || walls[p.j * W + p.i] === painting || (p.i === seed[0] && p.j === seed[1])) return;
    walls[p.j * W + p.i] = painting;
    changed();
  });
  canvas.addEventListener('pointerup', () => { painting = null; });
  canvas.addEventListener('keydown', (e) => {
    const d = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] }[e.key];
    if (d) {
      e.preventDefault();
      cursor = { i: Math.min(W - 1, Math.max(0, cursor.i + d[0])), j: Math.min(H - 1, Math.max(0, cursor.j + d[1])), on: true };
      draw();
    } else if (e.key === ' ') {
      e.preventDefault();
      act(cursor.i, cursor.j, 'wall');
    } else if (e.key === 'Enter') {
      e.preventDefault();
      act(cursor.i, cursor.j, 'seed');
    }
  });
  canvas.addEventListener('focus', () => { cursor.on = true; draw(); });
  canvas.addEventListener('blur', () => { cursor.on = false; draw(); });

  form.addEventListener('submit', (e) => e.preventDefault());
  form.addEventListener('change', (e) => {
    if (e.target.name === 'preset') {
      if (!e.target.value) return;
      ({ walls, seed } = preset(e.target.value));
      changed();
      return;
    }
    if (e.target.name === 'step') return;
    const before = state;
    state = readForm(form, DEFAULTS);
    if (state.zoom !== before.zoom) {
      view.resize(W, H, state.zoom);
      draw();
    }
    if (state.conn !== before.conn || state.method !== before.method) changed();
    else ctx.changed();
  });
  form.elements.zoom.addEventListener('input', () => {
    state = readForm(form, DEFAULTS);
    updateOutputs(form);
    view.resize(W, H, state.zoom);
    draw();
  });

  function go(to) {
    const n = total();
    step = Math.max(0, Math.min(n, to));
    showStep();
  }
  function stop() {
    clearInterval(playing);
    playing = 0;
    const play = form.querySelector('[data-action=play]');
    play.classList.remove('playing');
    play.setAttribute('aria-label', t('step.play'));
  }
  form.querySelector('[data-action=first]').addEventListener('click', () => { stop(); go(0); ctx.changed(); });
  form.querySelector('[data-action=prev]').addEventListener('click', () => { stop(); go(step - 1); ctx.changed(); });
  form.querySelector('[data-action=next]').addEventListener('click', () => { stop(); go(step + 1); ctx.changed(); });
  form.querySelector('[data-action=last]').addEventListener('click', () => { stop(); go(total()); ctx.changed(); });
  form.querySelector('[data-action=play]').addEventListener('click', (e) => {
    if (playing) {
      stop();
      ctx.changed();
      return;
    }
    const n = total();
    if (step >= n) go(0);
    e.currentTarget.classList.add('playing');
    e.currentTarget.setAttribute('aria-label', t('step.pause'));
    // About four seconds for any fill, at most 60 steps a second.
    const per = Math.max(1, Math.ceil(n / 240));
    playing = setInterval(() => {
      if (step >= n) {
        stop();
        ctx.changed();
      } else go(step + per);
    }, 16.7 * Math.max(1, Math.round(240 / Math.max(1, n))));
  });
  stepInput.addEventListener('input', () => { stop(); go(Number(stepInput.value)); ctx.changed(); });
  form.querySelector('[data-action=copy]').addEventListener('click', () => ctx.copyImageLink('fill', body('order')));

  return {
    name: 'seed',
    apply(params) {
      state = fromParams(form, DEFAULTS, params);
      writeForm(form, state);
      view.resize(W, H, state.zoom);
      const fromLink = params.walls ? wallsFromParam(params.walls) : null;
      if (fromLink) walls = fromLink;
      const s = String(params.seed || '').split(',').map(Number);
      if (s.length === 2 && s.every((v) => Number.isInteger(v)) && s[0] >= 0 && s[1] >= 0 && s[0] < W && s[1] < H) seed = s;
      walls[seed[1] * W + seed[0]] = 0;
      step = Math.max(0, Math.floor(Number(params.step) || 0));
      render();
      draw();
    },
    params: () => ({ ...toParams(state), walls: wallsToParam(walls), seed: seed.join(','), step: String(step) }),
    show() {
      if (pending) render();
      draw();
    },
    relang() {
      showStep();
    },
  };
}
