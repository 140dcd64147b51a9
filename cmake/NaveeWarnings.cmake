# Warnings every navee target gets; -Werror when NAVEE_WERROR is on (CI).
function(navee_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-psabi)
  if(NAVEE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
