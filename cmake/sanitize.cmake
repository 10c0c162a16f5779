# SHADELAB_SANITIZE="address,undefined" adds the sanitizer to every target (OIIO's SANITIZE).
if(SHADELAB_SANITIZE)
  add_compile_options(-fsanitize=${SHADELAB_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SHADELAB_SANITIZE})
endif()

# shadelab_sanitizer_unity(target...): in sanitizer trees only, compile each listed target as
# unity batches (CMake UNITY_BUILD), so that the Boost.Beast/Asio templates every server source
# instantiates are parsed, instrumented and compiled once per batch instead of once per file.
# Measured cold (ASan+UBSan, -O1 -g1): four route files cost 134 CPU-seconds one by one and 39
# as one unit. The core and api libraries and every test target (shadelab_test) are batched too;
# generated sources (embedded files) and files whose file-local names clash with a neighbour's
# stay out (SKIP_UNITY_BUILD_INCLUSION beside their target). The ci and release trees compile
# file by file as before (ccache hits, incremental rebuilds, include hygiene), so a new clash
# shows only here: mark the file, or give the name a file-specific spelling.
set(SHADELAB_SANITIZE_UNITY_BATCH 16 CACHE STRING "Sources per unity batch in sanitizer trees")
function(shadelab_sanitizer_unity)
  if(NOT SHADELAB_SANITIZE)
    return()
  endif()
  foreach(t IN LISTS ARGN)
    set_target_properties(${t} PROPERTIES UNITY_BUILD ON
                          UNITY_BUILD_BATCH_SIZE ${SHADELAB_SANITIZE_UNITY_BATCH})
  endforeach()
endfunction()
