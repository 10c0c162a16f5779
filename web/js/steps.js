// The service's records of a fill's work (POST /v1/fill with `visualize: "steps"`), in the form
// the panels draw. Only shapes described in the OpenAPI document are read.

/** Parity fill: { rows: [{ j, y, crossings: [{ x, edge }], spans: [[i0, i1]] }], summary }. */
export function normalizeParitySteps(answer) {
  const rows = (answer.rows || answer.steps || []).map((r) => ({
    j: r.row ?? r.j ?? Math.floor(r.y),
    y: r.y ?? (r.row ?? r.j) + 0.5,
    crossings: (r.crossings || []).map((c) => (typeof c === 'number' ? { x: c } : { x: c.x, edge: c.edge })),
    spans: (r.spans || []).map((s) => (Array.isArray(s) ? [s[0], s[1]] : [s.x0 ?? s.begin, s.x1 ?? s.end])),
  }));
  const pixels = rows.reduce((n, r) => n + r.spans.reduce((m, [a, b]) => m + (b - a), 0), 0);
  return { rows, summary: { rows: rows.length, pixels } };
}

/** Seed fill: { order: [[i, j]...], stacks: [[[i, j]...] before each step] | null, maxStack }. */
export function normalizeSeedOrder(answer) {
  const steps = answer.steps || answer.order || [];
  const order = steps.map((s) => (Array.isArray(s) ? s : s.pixel || [s.x, s.y]));
  const stacks = steps.length && !Array.isArray(steps[0]) && steps[0].stack ? steps.map((s) => s.stack) : null;
  return { order, stacks, maxStack: answer.stats?.max_stack, timeMs: answer.stats?.time_ms };
}
