# Golden images: every request of examples/fill/ and examples/render/ run again and compared
# pixel for pixel with the committed PNG beside it (one helper, golden.h). Regenerate only with
# scripts/update-goldens.sh, in a commit of its own.
shadelab_test(NAME golden_test LABEL golden SOURCES
  golden.cpp
  fill_golden_test.cpp
  render_golden_test.cpp
)

# The render goldens with the AVX2 loops switched off: a CPU without AVX2 runs the SSE2 pairs and
# must give the same bytes.
add_test(NAME golden.render_without_avx2 COMMAND golden_test --gtest_filter=Lecture/RenderExample.*)
set_tests_properties(golden.render_without_avx2 PROPERTIES
  ENVIRONMENT SHADELAB_DISABLE_AVX2=1 LABELS golden)
