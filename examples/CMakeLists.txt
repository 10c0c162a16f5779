# make_plots: the generator of the two plots among the lecture's pictures
# (examples/render/cos_n_plot.png, mach_bands_profile.png); scripts/make-plots.sh runs it.
add_executable(make_plots render/make_plots.cpp)
target_link_libraries(make_plots PRIVATE shadelab::api shadelab_warnings)
