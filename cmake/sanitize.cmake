# SHADELAB_SANITIZE="address,undefined" adds the sanitizer to every target (OIIO's SANITIZE).
if(SHADELAB_SANITIZE)
  add_compile_options(-fsanitize=${SHADELAB_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SHADELAB_SANITIZE})
endif()
