# libFuzzer targets, one per reader of external files (MVF_FUZZ=ON with clang; scripts/fuzz).
# corpus/NAME/ holds each target's seed inputs and the inputs of crashes found and fixed.
foreach(name capture_json detection_json ply obj mcap ros1_bag)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzzer PRIVATE mvf_io mvf_ros)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
