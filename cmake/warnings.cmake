# INTERFACE target carrying the project's warning flags (pbrt style). Link it PRIVATE.
add_library(shadelab_warnings INTERFACE)
target_compile_options(shadelab_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wrestrict on std::string concatenation at -O3 (GCC bug 105329).
  target_compile_options(shadelab_warnings INTERFACE -Wno-restrict)
endif()
if(SHADELAB_WARNINGS_AS_ERRORS)
  target_compile_options(shadelab_warnings INTERFACE -Werror)
endif()
