# The episode viewer's page (docs/VIEWER.md): its data model, the JSON and
# the self-contained HTML page, written by rbplan-sim, rbplan-episode and the
# rbplan CLI. The page template is compiled in, so the programs need no file
# beside them at run time.
set(viewer_template ${CMAKE_CURRENT_SOURCE_DIR}/viewer.html)
set(viewer_template_cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc)
add_custom_command(
  OUTPUT ${viewer_template_cc}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${viewer_template} -DOUTPUT=${viewer_template_cc}
          -DNAME=kViewerTemplate -DNAMESPACE=rbplan::viewer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_file.cmake
  DEPENDS ${viewer_template} ${CMAKE_CURRENT_SOURCE_DIR}/embed_file.cmake
  COMMENT "Embedding the viewer page template"
  VERBATIM)

add_library(rbplan_viewer STATIC viewer_document.cc viewer_page.cc viewer_proto.cc viewer_scene.cc
            models/localization/localization_scene.cc
            models/search_rescue/search_rescue_scene.cc
            ${viewer_template_cc})
target_include_directories(rbplan_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_viewer PUBLIC rbplan_client rbplan_json_writer absl::status
                      absl::strings absl::str_format absl::time)
rbplan_set_warnings(rbplan_viewer)
