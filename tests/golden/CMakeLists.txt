# Golden images: every request of examples/fill/ and examples/render/ run again and compared
# pixel for pixel with the committed PNG beside it (one helper, golden.h). Regenerate only with
# scripts/update-goldens.sh, in a commit of its own.
shadelab_test(NAME golden_test LABEL golden SOURCES
  golden.cpp
  fill_golden_test.cpp
  render_golden_test.cpp
)
