// The service's record of a fill's work (POST /v1/fill with `visualize: "steps"`, described in
// the OpenAPI document), in the form the panels draw. Spans and repaints are half-open [x0, x1).

/**
 * Parity fill of the first shape: { edges: [{edge, contour, from, to}], rows: [{ j, y,
 * crossings: [{ x, edge, count }], spans: [[x0, x1]] }], summary: { rows, pixels } }.
 */
export function normalizeParitySteps(answer) {
  const fill = (answer.fills || [])[0] || { rows: [], edges: [] };
  const rows = (fill.rows || []).map((r) => ({
    j: r.y,
    y: r.scanline ?? r.y + 0.5,
    crossings: (r.crossings || []).map((c) => ({ x: c.x, edge: c.edge, count: c.count })),
    spans: (r.spans || []).map((s) => [s.x0, s.x1]),
  }));
  const pixels = rows.reduce((n, r) => n + r.spans.reduce((m, [a, b]) => m + (b - a), 0), 0);
  return { edges: fill.edges || [], rows, summary: { rows: rows.length, pixels } };
}

/**
 * Seed fill of the first seed: { seed, steps: [{ pop, repaint: {y, x0, x1} | null, push, size, rank }],
 * filled, maxStack, timeMs }. `stackAfter(k)` replays the stack after the first k steps: the
 * stack before a step, minus the popped top, plus the step's pushes in order.
 */
export function normalizeSeedSteps(answer) {
  const fill = (answer.fills || []).find((f) => (f.steps || []).length) || { steps: [] };
  const steps = fill.steps.map((s) => ({ pop: s.pop, repaint: s.repaint || null, push: s.push || [], size: s.stack_size }));
  let filled = 0;
  let maxStack = 0;
  for (const s of steps) {
    s.rank = filled; // pixels repainted before this step: the colour ramp follows the repaints
    if (s.repaint) filled += s.repaint.x1 - s.repaint.x0;
    maxStack = Math.max(maxStack, s.size ?? 0);
  }
  return {
    seed: fill.seed,
    steps,
    filled,
    maxStack: answer.stats?.max_stack ?? maxStack,
    timeMs: answer.stats?.time_ms,
    stackAfter(k) {
      const stack = [];
      for (let i = 0; i < Math.min(k, steps.length); i++) {
        if (steps[i].pop) stack.pop();
        stack.push(...steps[i].push);
      }
      return stack;
    },
  };
}
