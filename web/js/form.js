// Two-way binding between a <form> of named controls and a plain state object.

function formatOutput(input) {
  const step = Number(input.step || 1);
  const decimals = step >= 1 ? 0 : Math.min(3, Math.ceil(-Math.log10(step)));
  return Number(input.value).toFixed(decimals);
}

/** Sets every named control of `form` from `state` (only keys the state has). */
export function writeForm(form, state) {
  for (const [name, value] of Object.entries(state)) {
    const controls = form.querySelectorAll(`[name="${name}"]`);
    for (const c of controls) {
      if (c.type === 'checkbox') c.checked = Boolean(value);
      else if (c.type === 'radio') c.checked = c.value === String(value);
      else c.value = String(value);
    }
  }
  updateOutputs(form);
}

/** Reads the named controls listed in `defaults` back, typed like the defaults. */
export function readForm(form, defaults) {
  const out = {};
  for (const [name, fallback] of Object.entries(defaults)) {
    const controls = [...form.querySelectorAll(`[name="${name}"]`)];
    if (!controls.length) continue;
    const c = controls[0];
    let raw;
    if (c.type === 'checkbox') raw = c.checked;
    else if (c.type === 'radio') raw = controls.find((r) => r.checked)?.value ?? String(fallback);
    else raw = c.value;
    if (typeof fallback === 'number') out[name] = Number.isFinite(Number(raw)) && raw !== '' ? Number(raw) : fallback;
    else if (typeof fallback === 'boolean') out[name] = Boolean(raw);
    else out[name] = String(raw);
  }
  return out;
}

/** Shows each range's value in the <output> beside it and as its aria-valuetext. */
export function updateOutputs(form) {
  for (const input of form.querySelectorAll('input[type=range]')) {
    const text = formatOutput(input);
    const output = input.parentElement.querySelector('output');
    if (output) output.textContent = text;
    input.setAttribute('aria-valuetext', text);
  }
}

/** Values of a state object as fragment strings (booleans as 1/0). */
export function toParams(state) {
  const out = {};
  for (const [k, v] of Object.entries(state)) out[k] = typeof v === 'boolean' ? (v ? '1' : '0') : String(v);
  return out;
}

/**
 * A state from fragment strings, each value checked against its control: numbers clamped to the
 * range's min..max, strings one of the select's or radios' values, else the default.
 */
export function fromParams(form, defaults, params = {}) {
  const out = { ...defaults };
  for (const [name, fallback] of Object.entries(defaults)) {
    const raw = params[name];
    if (raw === undefined) continue;
    const controls = [...form.querySelectorAll(`[name="${name}"]`)];
    const c = controls[0];
    if (typeof fallback === 'number') {
      const x = Number(raw);
      if (raw === '' || !Number.isFinite(x)) continue;
      const min = c && c.min !== '' ? Number(c.min) : -Infinity;
      const max = c && c.max !== '' ? Number(c.max) : Infinity;
      out[name] = Math.min(max, Math.max(min, x));
    } else if (typeof fallback === 'boolean') {
      if (raw === '1' || raw === 'true') out[name] = true;
      else if (raw === '0' || raw === 'false') out[name] = false;
    } else {
      const allowed = c?.tagName === 'SELECT' ? [...c.options].map((o) => o.value)
        : controls.map((r) => r.value);
      if (!controls.length || allowed.includes(raw)) out[name] = raw;
    }
  }
  return out;
}
