# rbplan_world: the world layer (docs/ARCHITECTURE.md, Layers): the true
# world of a scenario (world.h, one module per model in models/) and the map
# family. It depends on the core only and is shared by the simulator, the
# experiments and the load tester.
add_library(rbplan_world STATIC
  world_factories.cc
  models/localization/localization_world.cc
  models/search_rescue/search_rescue_world.cc
  models/plugin/plugin_world.cc
  models/plugin/make_plugin_world.cc
  maps/map_family.cc
  maps/search_rescue_maps.cc)
target_include_directories(rbplan_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_world PUBLIC rbplan_core)
rbplan_set_warnings(rbplan_world)
