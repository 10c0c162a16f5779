# Golden images of the renderer (examples/render/*.png): SHADELAB_UPDATE_GOLDENS=1 regenerates.
shadelab_test(NAME render_golden_test LABEL golden SOURCES
  render_golden_test.cpp
  LIBS OpenImageIO::OpenImageIO
)

