// The playground: five panels (tabs), the language switch and the state in the URL fragment.

import { browserLang, onLangChange, setLang, t } from './i18n.js';
import { readFragment, writeFragment, onFragmentChange } from './state.js';
import { imageLink } from './api.js';
import { createShadingPanel } from './shading.js';
import { createMachPanel } from './mach.js';
import { createParityPanel } from './parity.js';
import { createSeedPanel } from './seed.js';
import { createRotationPanel } from './rotation.js';

const PANELS = ['shading', 'mach', 'parity', 'seed', 'rotation'];
let active = 'shading';
let chosenLang = null; // set when the link or the switch names a language
const panels = {};

const toast = document.querySelector('.toast');
let toastTimer = 0;
function say(text) {
  toast.textContent = text;
  toast.hidden = false;
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => { toast.hidden = true; }, 6000);
}

/** Copies the GET URL of an image (render or fill) to the clipboard, or shows it to copy by hand. */
async function copyImageLink(kind, body) {
  const url = await imageLink(kind, body);
  // Fetched once (the answer is immutable, so the browser keeps it for an <img> of the link): a
  // scene too large for a URL is a 414, and the service says to POST instead.
  const head = await fetch(url).catch(() => null);
  if (head && head.status === 414) {
    say(t('copy.toolong', { n: url.length }));
    return;
  }
  document.body.dataset.lastImageLink = url;
  try {
    await navigator.clipboard.writeText(url);
    say(t('copied', { url: url.length > 90 ? `${url.slice(0, 90)}…` : url }));
  } catch {
    // Clipboard access needs a secure context (a classroom server over plain http is not one).
    toast.replaceChildren();
    const label = document.createElement('label');
    label.textContent = t('copy.manual');
    const input = document.createElement('input');
    input.readOnly = true;
    input.value = url;
    label.append(input);
    toast.append(label);
    toast.hidden = false;
    input.focus();
    input.select();
  }
}

function saveState() {
  const state = { panel: active, lang: chosenLang, panels: {} };
  for (const name of PANELS) state.panels[name] = panels[name].params();
  writeFragment(state);
}

const ctx = {
  changed: () => saveState(),
  isActive: (name) => name === active,
  copyImageLink,
};

function showPanel(name, { focus = false } = {}) {
  active = PANELS.includes(name) ? name : 'shading';
  for (const tab of document.querySelectorAll('[role=tab]')) {
    const selected = tab.dataset.panel === active;
    tab.setAttribute('aria-selected', String(selected));
    tab.tabIndex = selected ? 0 : -1;
    if (selected && focus) tab.focus();
  }
  for (const p of PANELS) document.getElementById(`panel-${p}`).hidden = p !== active;
  panels[active].show();
  document.body.dataset.panel = active;
}

function applyFragment(state) {
  chosenLang = state.lang && ['ru', 'en'].includes(state.lang) ? state.lang : chosenLang;
  setLang(chosenLang || browserLang());
  active = PANELS.includes(state.panel) ? state.panel : active;
  for (const name of PANELS) panels[name].apply(state.panels[name] || {});
  showPanel(active);
}

function init() {
  setLang(browserLang());
  panels.shading = createShadingPanel(document.getElementById('panel-shading'), ctx);
  panels.mach = createMachPanel(document.getElementById('panel-mach'), ctx);
  panels.parity = createParityPanel(document.getElementById('panel-parity'), ctx);
  panels.seed = createSeedPanel(document.getElementById('panel-seed'), ctx);
  panels.rotation = createRotationPanel(document.getElementById('panel-rotation'), ctx);

  // Tabs: click, or arrows / Home / End on the focused tab (WAI-ARIA tabs pattern).
  const tabs = [...document.querySelectorAll('[role=tab]')];
  for (const tab of tabs) {
    tab.addEventListener('click', () => {
      showPanel(tab.dataset.panel);
      saveState();
    });
    tab.addEventListener('keydown', (e) => {
      const i = tabs.indexOf(tab);
      const to = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: tabs.length - 1 }[e.key];
      if (to === undefined) return;
      e.preventDefault();
      showPanel(tabs[(to + tabs.length) % tabs.length].dataset.panel, { focus: true });
      saveState();
    });
  }

  for (const button of document.querySelectorAll('[data-lang]')) {
    button.addEventListener('click', () => {
      chosenLang = button.dataset.lang;
      setLang(chosenLang);
      saveState();
    });
  }
  onLangChange(() => {
    for (const name of PANELS) panels[name]?.relang();
  });

  // The skip link: focus the panel without following "#main" (that would be a new fragment).
  document.querySelector('.skip').addEventListener('click', (e) => {
    e.preventDefault();
    document.getElementById('main').focus();
  });

  onFragmentChange(applyFragment);
  applyFragment(readFragment());
  saveState();
  document.body.dataset.ready = '1';
}

init();
