cmake_minimum_required(VERSION 3.21)
project(shadelab VERSION 0.1.0 LANGUAGES CXX)

# ---- Options ---------------------------------------------------------------------------------
option(SHADELAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHADELAB_BUILD_BENCH "Build the Google Benchmark target `bench`" OFF)
option(SHADELAB_WARNINGS_AS_ERRORS "Treat warnings as errors (ON in CI)" OFF)
option(SHADELAB_BUILD_FUZZ "Build libFuzzer targets (clang only)" OFF)
set(SHADELAB_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/warnings.cmake)
include(cmake/sanitize.cmake)

# ---- Dependencies (all Debian packages; see scripts/install-deps.sh) -------------------------
find_package(glm REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
# Debian's OpenImageIOConfig.cmake references optional packages (OpenCV, the command-line tools)
# and fails without them; its pkg-config file is exact, so use that.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)
add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO)
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # the GET image routes' scene parameter (api/scene_url.h)

# The version string every response carries; also part of image ETags.
set(SHADELAB_RENDERER_VERSION "${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(examples)   # make_plots, the generator of the two plot pictures

if(SHADELAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHADELAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SHADELAB_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
