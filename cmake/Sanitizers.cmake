# RBPLAN_SANITIZE: ASan + UBSan for the whole build; RBPLAN_TSAN: ThreadSanitizer.
# They are exclusive: the runtimes cannot be combined in one process.
if(RBPLAN_SANITIZE AND RBPLAN_TSAN)
  message(FATAL_ERROR "RBPLAN_SANITIZE and RBPLAN_TSAN cannot be enabled together")
endif()
if(RBPLAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RBPLAN_TSAN)
  # GCC 12's -Wmaybe-uninitialized is flow analysis after inlining, and
  # TSan's instrumentation changes the inlining: at -O2 it reports vectors
  # that are written before every read (core/planners/expected_transition.h's
  # residual, read only under the condition that writes it), which the
  # uninstrumented -O3 build and the ASan build do not. The warning stays on,
  # as a warning; -Werror keeps every other one fatal.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-error=maybe-uninitialized)
  add_link_options(-fsanitize=thread)
endif()
