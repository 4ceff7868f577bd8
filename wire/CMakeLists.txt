# rbplan_wire: the wire layer (docs/ARCHITECTURE.md, "Layers"). The
# conversions between the rbplan.v1 messages and the core's types, request
# checks, session names, durations and statuses. It depends on the core and
# the generated protos only (no gRPC, no I/O), so that the server, the store's
# codec, the load tester, the fuzzers and the benches share it without
# linking the server.
add_library(rbplan_wire STATIC
  config_conversion.cc
  config_to_proto.cc
  proto_time.cc
  request_validation.cc
  result_conversion.cc
  model_descriptions.cc
  scenario_codecs.cc
  models/localization/localization_codec.cc
  models/search_rescue/search_rescue_codec.cc
  models/plugin/plugin_codec.cc
  session_name.cc
  utf8_validation.cc
  wire_decoding.cc)
target_include_directories(rbplan_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_wire
  PUBLIC rbplan_core rbplan_proto absl::status absl::statusor absl::strings absl::str_format
         absl::time)
rbplan_set_warnings(rbplan_wire)
