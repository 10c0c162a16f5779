// Line plots as SVG: axes with ticks and labels, a legend, one path per series. Scales with the
// page (viewBox) and stays sharp on a projector.

const SVG = 'http://www.w3.org/2000/svg';

function el(name, attrs = {}, text) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (text !== undefined) node.textContent = text;
  return node;
}

function ticks(min, max, count) {
  const span = max - min;
  const raw = span / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(min / step - 1e-9) * step; v <= max + 1e-9; v += step) out.push(+v.toFixed(10));
  return out;
}

function fmt(v) {
  return Math.abs(v) >= 100 || Number.isInteger(v) ? String(Math.round(v)) : String(+v.toFixed(2));
}

/**
 * Draws into `figure` (replacing its content):
 * { title, xLabel, yLabel, x: [min, max], y: [min, max], xTicks?: number[], width, height,
 *   series: [{ label, points: [[x, y]...], color, width?, dash?, step? }] }
 */
export function linePlot(figure, spec) {
  const W = spec.width || 520;
  const below = spec.legend === 'below';
  const legendRows = below ? Math.ceil(spec.series.length / 2) : 0;
  const H = (spec.height || 300) + legendRows * 20;
  const m = { left: 56, right: 16, top: 34, bottom: 46 + legendRows * 20 };
  const [x0, x1] = spec.x;
  const [y0, y1] = spec.y;
  const sx = (x) => m.left + ((x - x0) / (x1 - x0)) * (W - m.left - m.right);
  const sy = (y) => H - m.bottom - ((y - y0) / (y1 - y0)) * (H - m.top - m.bottom);

  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', class: 'plot-svg' });
  svg.append(el('title', {}, spec.title));
  svg.append(el('text', { x: m.left, y: 20, class: 'plot-title' }, spec.title));

  // Grid and ticks
  const grid = el('g', { class: 'grid' });
  for (const t of spec.xTicks || ticks(x0, x1, 6)) {
    grid.append(el('line', { x1: sx(t), x2: sx(t), y1: sy(y0), y2: sy(y1) }));
    grid.append(el('text', { x: sx(t), y: sy(y0) + 18, 'text-anchor': 'middle', class: 'tick' }, fmt(t)));
  }
  for (const t of spec.yTicks || ticks(y0, y1, 4)) {
    grid.append(el('line', { x1: sx(x0), x2: sx(x1), y1: sy(t), y2: sy(t) }));
    grid.append(el('text', { x: sx(x0) - 8, y: sy(t) + 4, 'text-anchor': 'end', class: 'tick' }, fmt(t)));
  }
  svg.append(grid);

  // Axes
  svg.append(el('line', { x1: sx(x0), x2: sx(x1), y1: sy(y0), y2: sy(y0), class: 'axis' }));
  svg.append(el('line', { x1: sx(x0), x2: sx(x0), y1: sy(y0), y2: sy(y1), class: 'axis' }));
  svg.append(el('text', { x: (sx(x0) + sx(x1)) / 2, y: H - 8 - legendRows * 20, 'text-anchor': 'middle', class: 'axis-label' }, spec.xLabel));
  svg.append(el('text', {
    x: 14, y: (sy(y0) + sy(y1)) / 2, 'text-anchor': 'middle', class: 'axis-label',
    transform: `rotate(-90 14 ${(sy(y0) + sy(y1)) / 2})`,
  }, spec.yLabel));

  // Series
  const clipId = `clip${Math.random().toString(36).slice(2)}`;
  const defs = el('defs');
  const clip = el('clipPath', { id: clipId });
  clip.append(el('rect', { x: m.left, y: m.top, width: W - m.left - m.right, height: H - m.top - m.bottom }));
  defs.append(clip);
  svg.append(defs);
  const plotArea = el('g', { 'clip-path': `url(#${clipId})` });
  for (const s of spec.series) {
    let d = '';
    s.points.forEach(([x, y], i) => {
      if (s.step && i > 0) d += `H${sx(x).toFixed(2)}`;
      d += `${i ? 'L' : 'M'}${sx(x).toFixed(2)},${sy(y).toFixed(2)}`;
    });
    plotArea.append(el('path', {
      d, fill: 'none', stroke: s.color, 'stroke-width': s.width || 2,
      'stroke-dasharray': s.dash || 'none', 'stroke-linejoin': 'round', class: 'series',
      'data-label': s.label,
    }));
  }
  svg.append(plotArea);

  // Legend, top right, one row per series
  const legend = el('g', { class: 'legend' });
  const lx = W - m.right - 8;
  spec.series.forEach((s, i) => {
    const stroke = { stroke: s.color, 'stroke-width': s.width || 2, 'stroke-dasharray': s.dash || 'none' };
    if (below) {
      // Two columns under the x axis label, each entry: sample line, then the label
      const x = m.left + (i % 2) * ((W - m.left - m.right) / 2);
      const y = H - legendRows * 20 + Math.floor(i / 2) * 20 + 8;
      legend.append(el('line', { x1: x, x2: x + 26, y1: y - 4, y2: y - 4, ...stroke }));
      legend.append(el('text', { x: x + 32, y }, s.label));
      return;
    }
    const y = m.top + 12 + i * 18;
    legend.append(el('line', { x1: lx - 26, x2: lx, y1: y - 4, y2: y - 4, ...stroke }));
    legend.append(el('text', { x: lx - 32, y, 'text-anchor': 'end' }, s.label));
  });
  const box = el('rect', { class: below ? 'legend-box plain' : 'legend-box' });
  svg.append(legend);
  legend.prepend(box);

  figure.replaceChildren(svg);
  // Size the legend's backdrop once it is laid out.
  const bb = legend.getBBox?.();
  if (bb && bb.width) {
    box.setAttribute('x', bb.x - 6); box.setAttribute('y', bb.y - 4);
    box.setAttribute('width', bb.width + 12); box.setAttribute('height', bb.height + 8);
  }
  svg.setAttribute('aria-label', `${spec.title}. ${spec.series.map((s) => s.label).join(', ')}`);
  return svg;
}
