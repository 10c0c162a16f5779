# Golden images of the fill examples (examples/fill/*.png): SHADELAB_UPDATE_GOLDENS=1 regenerates.
shadelab_test(NAME fill_golden_test LABEL golden SOURCES fill_golden_test.cpp)
