# Every target of the project compiles with warnings as errors (docs/ARCHITECTURE.md,
# Invariants).
# rbplan_set_warnings(<target>) applies them; third-party headers are SYSTEM includes.
function(rbplan_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
                                           -Wshadow -Wnon-virtual-dtor)
endfunction()
