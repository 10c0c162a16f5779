// Typesets the elements that carry a data-tex attribute with the embedded KaTeX (a classic
// script, loaded with `defer`, so it has run before this module).
for (const el of document.querySelectorAll('[data-tex]')) {
  window.katex.render(el.dataset.tex, el, { throwOnError: false, displayMode: true });
}
