# Fuzz targets (issue 14, item 5): every request message, the stored-session
# decoder, and the text parsers. Each builds two ways:
# - rbplan_fuzz_replay_<target>: with the ordinary compiler, replaying the
#   committed corpus (fuzz/corpus/<target>) in ctest on every build;
# - <target> with -DRBPLAN_FUZZ=ON and clang: the libFuzzer binary, with
#   ASan and UBSan (scripts/fuzz.sh MINUTES runs them).
set(RBPLAN_FUZZ_TARGETS request_fuzzer snapshot_fuzzer text_fuzzer)
# What each target links: the wire layer for requests; the store room for
# the stored-session decoder and the --store parser; and the flag parsers of
# the client programs (their targets are defined later, CMake resolves them
# at the end).
set(RBPLAN_FUZZ_request_fuzzer_LIBS rbplan_wire)
set(RBPLAN_FUZZ_snapshot_fuzzer_LIBS rbplan_server_store)
set(RBPLAN_FUZZ_text_fuzzer_LIBS rbplan_server_store rbplan_load_lib rbplan_sim_lib rbplan_client
    rbplan_command_line)
foreach(target ${RBPLAN_FUZZ_TARGETS})
  if(RBPLAN_FUZZ)
    add_executable(${target} ${target}.cc)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${target} PRIVATE ${RBPLAN_FUZZ_${target}_LIBS})
  else()
    add_executable(rbplan_fuzz_replay_${target} ${target}.cc replay_main.cc)
    target_link_libraries(rbplan_fuzz_replay_${target} PRIVATE ${RBPLAN_FUZZ_${target}_LIBS})
    rbplan_set_warnings(rbplan_fuzz_replay_${target})
    if(RBPLAN_BUILD_TESTS)
      # The corpus, and every crash input found and committed.
      set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
        list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
      endif()
      add_test(NAME fuzz.replay.${target} COMMAND rbplan_fuzz_replay_${target} ${inputs})
      set_tests_properties(fuzz.replay.${target} PROPERTIES LABELS fuzz TIMEOUT 300)
    endif()
  endif()
endforeach()

# The snapshot fuzzer's seeds come from the server's own encoder.
if(NOT RBPLAN_FUZZ)
  add_executable(rbplan_fuzz_make_seeds make_seeds.cc)
  target_link_libraries(rbplan_fuzz_make_seeds PRIVATE rbplan_server_store)
  rbplan_set_warnings(rbplan_fuzz_make_seeds)
endif()
