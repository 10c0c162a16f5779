// Panel 2: Mach bands. Flat-shaded strips drawn by POST /v1/render; under them the intensity
// profile read back from the PNG the service sent (the middle row), a staircase, beside what the
// eye reports (a lateral-inhibition model: the profile sharpened by its difference from a blur).

import { Latest, describeError, pixelsOf, postImage } from './api.js';
import { fromParams, readForm, toParams, updateOutputs, writeForm } from './form.js';
import { linePlot } from './plot.js';
import { MACH_DEFAULTS, machScene } from './scenes.js';
import { t } from './i18n.js';

/** The middle row's grey levels (0..1, mean of R, G, B) of decoded RGBA pixels. */
export function middleRow(pixels) {
  const y = Math.floor(pixels.height / 2);
  const row = [];
  for (let x = 0; x < pixels.width; x++) {
    const i = (y * pixels.width + x) * 4;
    row.push((pixels.data[i] + pixels.data[i + 1] + pixels.data[i + 2]) / (3 * 255));
  }
  return row;
}

/** Lateral inhibition: each point raised by its excess over a Gaussian-weighted neighbourhood. */
function perceived(row, sigma = 7, gain = 1.6) {
  const radius = Math.ceil(3 * sigma);
  const weights = [];
  for (let k = -radius; k <= radius; k++) weights.push(Math.exp(-(k * k) / (2 * sigma * sigma)));
  return row.map((v, x) => {
    let sum = 0;
    let wsum = 0;
    weights.forEach((w, j) => {
      const xi = Math.min(row.length - 1, Math.max(0, x + j - radius));
      sum += w * row[xi];
      wsum += w;
    });
    return v + gain * (v - sum / wsum);
  });
}

export function createMachPanel(root, ctx) {
  const form = root.querySelector('#mach-controls');
  const img = root.querySelector('.mach img');
  const time = root.querySelector('.mach .time');
  const status = root.querySelector('.status');
  const runner = new Latest(120);
  let state = { ...MACH_DEFAULTS };
  let pending = true;
  let lastRow = null;
  let last = null;

  function plot() {
    if (!lastRow) return;
    const xs = lastRow.map((_, x) => x + 0.5);
    linePlot(root.querySelector('#mach-plot'), {
      title: t('mach.plot.title'),
      xLabel: t('mach.plot.x'),
      yLabel: t('mach.plot.y'),
      x: [0, lastRow.length],
      y: [0, 1.1],
      width: 900,
      height: 300,
      series: [
        { label: t('mach.plot.seen'), points: perceived(lastRow).map((v, i) => [xs[i], v]), color: '#1c7ed6', width: 2, dash: '6 4' },
        { label: t('mach.plot.data'), points: lastRow.map((v, i) => [xs[i], v]), color: '#d9480f', width: 3 },
      ],
    });
  }

  function showTime() {
    if (!last) return;
    time.textContent = t('time', { server: Number(last.stats.time_ms ?? 0).toFixed(1), total: last.roundTripMs.toFixed(0) });
    const hi = Math.min(1, state.low + state.contrast);
    img.alt = t('mach.alt', { steps: state.steps, low: state.low.toFixed(2), high: hi.toFixed(2) });
  }

  function render() {
    if (!ctx.isActive('mach')) {
      pending = true;
      return;
    }
    pending = false;
    const body = machScene(state);
    runner.run(
      async (signal) => {
        const answer = await postImage('v1/render', body, { signal });
        return { answer, pixels: await pixelsOf(answer.src) };
      },
      ({ answer, pixels }) => {
        last = answer;
        img.src = answer.src;
        lastRow = middleRow(pixels);
        status.textContent = '';
        showTime();
        plot();
        root.dataset.ready = '1';
      },
      (err) => { status.textContent = t('error', { msg: describeError(err) }); },
    );
  }

  form.addEventListener('input', () => {
    state = readForm(form, MACH_DEFAULTS);
    updateOutputs(form);
    render();
    ctx.changed();
  });
  form.addEventListener('submit', (e) => e.preventDefault());
  form.querySelector('[data-action=copy]').addEventListener('click', () => ctx.copyImageLink('render', machScene(state)));

  return {
    name: 'mach',
    apply(params) {
      state = fromParams(form, MACH_DEFAULTS, params);
      writeForm(form, state);
      render();
    },
    params: () => toParams(state),
    show() {
      if (pending) render();
    },
    relang() {
      showTime();
      plot();
    },
  };
}
