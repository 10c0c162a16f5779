// The page's state lives in the URL fragment, so that a link reproduces what the instructor
// showed: `#panel=shading&lang=ru&shading.n=50&parity.contours=...`. Each panel owns the keys
// under its name; values are strings and every panel validates what it reads (a hand-edited
// link may hold anything).

const listeners = new Set();
let writing = false;

/** The fragment as a map: { panel, lang, shading: {n: '50'}, ... }. */
export function readFragment(hash = location.hash) {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const out = { panel: params.get('panel'), lang: params.get('lang'), panels: {} };
  for (const [key, value] of params) {
    const dot = key.indexOf('.');
    if (dot <= 0) continue;
    const panel = key.slice(0, dot);
    (out.panels[panel] ||= {})[key.slice(dot + 1)] = value;
  }
  return out;
}

/** Writes the state into the fragment without adding a history entry per slider move. */
export function writeFragment({ panel, lang, panels }) {
  const params = new URLSearchParams();
  if (panel) params.set('panel', panel);
  if (lang) params.set('lang', lang);
  for (const [name, values] of Object.entries(panels)) {
    for (const [key, value] of Object.entries(values)) {
      if (value !== undefined && value !== null && value !== '') params.set(`${name}.${key}`, String(value));
    }
  }
  const hash = `#${params.toString()}`;
  if (hash === location.hash) return;
  writing = true;
  history.replaceState(null, '', hash);
  writing = false;
}

/** Calls fn(state) when the user changes the fragment (a pasted link, back/forward). */
export function onFragmentChange(fn) {
  listeners.add(fn);
}

window.addEventListener('hashchange', () => {
  if (writing) return;
  const state = readFragment();
  for (const fn of listeners) fn(state);
});
