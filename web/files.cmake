# The files of the page (paths relative to web/), listed one by one (no GLOB: a new file is a
# reviewed change). Each is compiled into the `shadelab` binary and served at /static/<path>;
# index.html is also the answer to GET /. The Content-Type comes from the extension (see
# server/static_files.cpp for the list; a test refuses a file whose type is unknown).
set(SHADELAB_WEB_FILES
  index.html
  style.css
  js/api.js
  js/form.js
  js/i18n.js
  js/katex.js
  js/mach.js
  js/main.js
  js/parity.js
  js/plot.js
  js/raster.js
  js/rotation.js
  js/scenes.js
  js/seed.js
  js/shading.js
  js/state.js
  js/steps.js
  js/view3d.js
)
