// KaTeX, compiled into the service from Debian's libjs-katex and served at static/katex/ (no
// CDN: the page works in a classroom without internet). Loaded when the rotations panel first
// needs it; if it cannot load, the LaTeX shows as text.

const BASE = 'static/katex/';
let loading = null;

export function loadKatex() {
  if (!loading) {
    loading = new Promise((resolve, reject) => {
      if (window.katex) {
        resolve(window.katex);
        return;
      }
      const css = document.createElement('link');
      css.rel = 'stylesheet';
      css.href = `${BASE}katex.min.css`;
      document.head.append(css);
      const script = document.createElement('script');
      script.src = `${BASE}katex.min.js`;
      script.onload = () => (window.katex ? resolve(window.katex) : reject(new Error('no katex')));
      script.onerror = () => reject(new Error(`cannot load ${script.src}`));
      document.head.append(script);
    });
  }
  return loading;
}

/** Typesets `tex` into `node` (display style), or shows it as code when KaTeX cannot. */
export async function typeset(node, tex) {
  try {
    const katex = await loadKatex();
    katex.render(tex, node, { displayMode: true, throwOnError: true, output: 'htmlAndMathml' });
    node.classList.add('typeset');
  } catch {
    node.textContent = tex;
    node.classList.add('tex-source');
  }
}
