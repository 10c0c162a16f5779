// Panel 1: the same scene in flat, Gouraud and Phong shading, each drawn by POST /v1/render,
// with the controls of the illumination model and the plots of cosⁿ(φ) and W(θ).

import { Latest, postImage, describeError } from './api.js';
import { fromParams, readForm, toParams, updateOutputs, writeForm } from './form.js';
import { linePlot } from './plot.js';
import { SHADING_DEFAULTS, W_CURVES, shadingScene } from './scenes.js';
import { t } from './i18n.js';

const METHODS = ['flat', 'gouraud', 'phong'];
const LIGHT_RANGE = 8;

export function createShadingPanel(root, ctx) {
  const form = root.querySelector('#shading-controls');
  const status = root.querySelector('.status');
  const figures = Object.fromEntries(METHODS.map((m) => [m, root.querySelector(`[data-shading="${m}"]`)]));
  const runners = Object.fromEntries(METHODS.map((m) => [m, new Latest(120)]));
  let state = { ...SHADING_DEFAULTS };
  const last = {};

  function bodies() {
    return Object.fromEntries(METHODS.map((m) => [m, shadingScene(state, m)]));
  }

  function syncDisabled() {
    form.elements.ks.disabled = state.w !== 'const';
    form.elements.ks.title = state.w !== 'const' ? t('shading.ks.curve') : '';
    form.elements.k.disabled = !state.att;
  }

  function placeMarkers() {
    const u = (state.lx / LIGHT_RANGE + 1) / 2;
    const v = (1 - state.ly / LIGHT_RANGE) / 2;
    for (const fig of Object.values(figures)) {
      const marker = fig.querySelector('.light-marker');
      marker.style.left = `${(u * 100).toFixed(2)}%`;
      marker.style.top = `${(v * 100).toFixed(2)}%`;
    }
  }

  let pending = true;

  function render() {
    if (!ctx.isActive('shading')) {
      pending = true;
      return;
    }
    pending = false;
    const b = bodies();
    status.textContent = '';
    for (const m of METHODS) {
      const fig = figures[m];
      fig.classList.add('busy');
      runners[m].run(
        (signal) => postImage('v1/render', b[m], { signal }),
        (img) => {
          const el = fig.querySelector('img');
          el.src = img.src;
          el.alt = t('shading.alt', { method: t(`shading.${m}`), n: state.n });
          last[m] = img;
          fig.classList.remove('busy');
          fig.dataset.ready = '1';
          showTime(m);
        },
        (err) => {
          fig.classList.remove('busy');
          status.textContent = t('error', { msg: describeError(err) });
        },
      );
    }
  }

  function showTime(m) {
    const img = last[m];
    if (!img) return;
    const server = img.stats.time_ms ?? img.stats.render_ms;
    figures[m].querySelector('.time').textContent = t('time', {
      server: server === undefined ? '–' : Number(server).toFixed(1),
      total: img.roundTripMs.toFixed(0),
    });
  }

  function plots() {
    const phi = [];
    for (let d = -90; d <= 90; d += 1) phi.push(d);
    const curve = (n) => phi.map((d) => [d, Math.cos((d * Math.PI) / 180) ** n]);
    const refs = [1, 10, 50, 200].filter((n) => n !== state.n);
    const palette = ['#9aa5b1', '#7b8794', '#52606d', '#323f4b'];
    linePlot(root.querySelector('#cosn-plot'), {
      title: t('plot.cosn.title'),
      xLabel: t('plot.cosn.x'),
      yLabel: t('plot.cosn.y'),
      x: [-90, 90],
      y: [0, 1],
      xTicks: [-90, -60, -30, 0, 30, 60, 90],
      series: [
        ...refs.map((n, i) => ({ label: `n = ${n}`, points: curve(n), color: palette[i], width: 1.5, dash: '5 4' })),
        { label: t('plot.current', { n: state.n }), points: curve(state.n), color: '#d9480f', width: 3.5 },
      ],
    });
    const theta = [];
    for (let d = 0; d <= 90; d += 1) theta.push(d);
    const wOf = (points, d) => {
      if (d <= points[0][0]) return points[0][1];
      for (let i = 1; i < points.length; i++) {
        const [x0, y0] = points[i - 1];
        const [x1, y1] = points[i];
        if (d <= x1) return y0 + ((d - x0) * (y1 - y0)) / (x1 - x0);
      }
      return points[points.length - 1][1];
    };
    const colors = { mirror: '#1c7ed6', shiny: '#2f9e44', dull: '#868e96' };
    const series = Object.entries(W_CURVES).map(([name, c]) => ({
      label: t(`shading.w.${name}`),
      points: theta.map((d) => [d, wOf(c.points, d)]),
      color: colors[name],
      width: state.w === name ? 3.5 : 1.5,
      dash: state.w === name ? 'none' : '5 4',
    }));
    series.push({
      label: `Ks = ${state.ks}`,
      points: [[0, state.ks], [90, state.ks]],
      color: '#d9480f',
      width: state.w === 'const' ? 3.5 : 1.5,
      dash: state.w === 'const' ? 'none' : '5 4',
    });
    linePlot(root.querySelector('#w-plot'), {
      title: t('plot.w.title'),
      xLabel: t('plot.w.x'),
      yLabel: t('plot.w.y'),
      x: [0, 90],
      y: [0, 1],
      xTicks: [0, 15, 30, 45, 60, 75, 90],
      legend: 'below',
      width: 420,
      height: 260,
      series,
    });
  }

  function update({ fromUser = true } = {}) {
    syncDisabled();
    placeMarkers();
    plots();
    render();
    if (fromUser) ctx.changed();
  }

  form.addEventListener('input', () => {
    state = readForm(form, SHADING_DEFAULTS);
    updateOutputs(form);
    update();
  });
  form.addEventListener('submit', (e) => e.preventDefault());
  form.querySelector('[data-action=reset]').addEventListener('click', () => {
    state = { ...SHADING_DEFAULTS };
    writeForm(form, state);
    update();
  });

  // Drag on an image moves the light in x and y (a control pad over the image).
  for (const fig of Object.values(figures)) {
    const box = fig.querySelector('.imgbox');
    const move = (e) => {
      const r = box.getBoundingClientRect();
      const u = Math.min(1, Math.max(0, (e.clientX - r.left) / r.width));
      const v = Math.min(1, Math.max(0, (e.clientY - r.top) / r.height));
      state.lx = +((u * 2 - 1) * LIGHT_RANGE).toFixed(1);
      state.ly = +((1 - v * 2) * LIGHT_RANGE).toFixed(1);
      writeForm(form, { lx: state.lx, ly: state.ly });
      update();
    };
    box.addEventListener('pointerdown', (e) => {
      box.setPointerCapture(e.pointerId);
      move(e);
    });
    box.addEventListener('pointermove', (e) => {
      if (box.hasPointerCapture(e.pointerId)) move(e);
    });
    fig.querySelector('[data-action=copy]').addEventListener('click', () => {
      ctx.copyImageLink('render', shadingScene(state, fig.dataset.shading));
    });
  }

  return {
    name: 'shading',
    apply(params) {
      state = fromParams(form, SHADING_DEFAULTS, params);
      writeForm(form, state);
      update({ fromUser: false });
    },
    params: () => toParams(state),
    show() {
      if (pending) render();
    },
    relang() {
      plots();
      for (const m of METHODS) {
        showTime(m);
        const el = figures[m].querySelector('img');
        if (el.src) el.alt = t('shading.alt', { method: t(`shading.${m}`), n: state.n });
      }
      syncDisabled();
    },
  };
}
