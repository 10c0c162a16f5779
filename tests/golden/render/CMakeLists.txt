# Golden images of the renderer (examples/render/*.png): SHADELAB_UPDATE_GOLDENS=1 regenerates.
shadelab_test(NAME render_golden_test LABEL golden SOURCES
  render_golden_test.cpp
  LIBS OpenImageIO::OpenImageIO
)

# The same goldens and the renderer's byte tests (thread counts, repeated runs) with the AVX2
# loops switched off: a CPU without AVX2 runs the SSE2 pairs and must give the same bytes.
add_test(NAME render_golden.without_avx2 COMMAND render_golden_test)
add_test(NAME render_core.without_avx2 COMMAND render_core_test)
set_tests_properties(render_golden.without_avx2 render_core.without_avx2 PROPERTIES
  ENVIRONMENT SHADELAB_DISABLE_AVX2=1 LABELS golden)
