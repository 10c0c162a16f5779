# Tests of core/render
shadelab_test(NAME render_core_test LABEL unit SOURCES
  clip_test.cpp
  renderer_test.cpp
)

# The renderer's byte tests (thread counts, repeated runs) with the AVX2 loops switched off: a
# CPU without AVX2 runs the SSE2 pairs and must give the same bytes. Unit tests, not goldens.
add_test(NAME render_core.without_avx2 COMMAND render_core_test)
set_tests_properties(render_core.without_avx2 PROPERTIES
  ENVIRONMENT SHADELAB_DISABLE_AVX2=1 LABELS unit)
