# cmake -DTOOL=<rbplan-experiments> -DOUT=<dir> -DPLUGIN=<light-dark .so> -P run_quick.cmake
file(REMOVE_RECURSE ${OUT})
# light_dark_sweep loads the example plug-in from a directory only its owner
# may change, as the loader requires.
file(MAKE_DIRECTORY ${OUT}/plugins)
file(CHMOD ${OUT}/plugins PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
     GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(COPY ${PLUGIN} DESTINATION ${OUT}/plugins
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
     WORLD_EXECUTE)
execute_process(COMMAND ${TOOL} --quick --out=${OUT} --model_plugin_dir=${OUT}/plugins
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "rbplan-experiments --quick failed: ${result}")
endif()
foreach(name table1 ess nees nees_summary reward_vs_iterations reward_vs_time speedup
        equal_time_maps speedup_curves speedup_equal_reward root_q_actions root_q_summary
        presets_maps sar_belief sar_belief_paired sar_planning sar_planning_paired sar_conditioned
        sar_dimensions light_dark_sweep light_dark_sweep_paired)
  set(path ${OUT}/${name}.csv)
  if(NOT EXISTS ${path})
    message(FATAL_ERROR "missing ${path}")
  endif()
  file(STRINGS ${path} lines)
  list(LENGTH lines count)
  if(count LESS 2)
    message(FATAL_ERROR "${path}: no data rows")
  endif()
  file(READ ${path} text)
  if(text MATCHES "(nan|inf)")
    message(FATAL_ERROR "${path}: a non-finite number")
  endif()
endforeach()
# --only runs one experiment against the same directory.
execute_process(COMMAND ${TOOL} --quick --out=${OUT} --only=speedup RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "rbplan-experiments --only=speedup failed: ${result}")
endif()
