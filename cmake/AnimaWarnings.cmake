# anima_warnings(target): the warning set every Anima target builds with.
function(anima_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
endfunction()
