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
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
