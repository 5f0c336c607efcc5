# Applies ASan + UBSan to everything built after this point when LUNAR_SANITIZE is on.
if(LUNAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
