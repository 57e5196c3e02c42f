# libFuzzer targets (HORIZON_FUZZ, Clang): one per reader of outside input. Each has a seed
# corpus in corpus/<target>/; `make fuzz` runs them (scripts/fuzz.sh).
add_library(horizon_fuzz_util STATIC fuzz_util.cpp)

set(HORIZON_FUZZ_TARGETS
  fuzz_camera_yaml
  fuzz_sensor_csv
  fuzz_heading_batch
  fuzz_time
  fuzz_compare
  fuzz_decode_detect
  fuzz_mavlink
)
foreach(t ${HORIZON_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/apps/horizon)
  target_link_libraries(${t} PRIVATE horizon_fuzz_util horizon_cli_lib)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_targets DEPENDS ${HORIZON_FUZZ_TARGETS})
