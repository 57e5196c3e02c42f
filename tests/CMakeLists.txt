find_package(GTest REQUIRED)
include(GoogleTest)

set(HORIZON_TESTS
  test_segment
  test_processing
  test_glyphs
  test_sky_beyond
  test_cascade
  test_lsd
  test_line_extract
  test_geometry
  test_attitude
  test_camera
  test_pipeline_sim
  test_eval_metrics
  test_bad_input
  test_dehaze
  test_hsv
  test_tracker
  test_polar
  test_cli
  test_dataset
  test_io
  test_sim
  test_active_area
  test_confidence
  test_thermal
  test_haze_horizon
  test_live
  test_mavlink
)
foreach(t ${HORIZON_TESTS})
  add_executable(${t} ${t}.cpp)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${t} PRIVATE horizon horizon_io horizon_sim horizon_eval GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE
    HORIZON_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    HORIZON_CLI="$<TARGET_FILE:horizon_cli>")
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()
add_dependencies(test_cli horizon_cli)
add_dependencies(test_live horizon_cli)

# MAVLink against node-mavlink over loopback UDP (tests/mavlink/run_test.sh; 77 = skipped).
add_test(NAME mavlink.node_mavlink COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mavlink/run_test.sh $<TARGET_FILE:horizon_cli>)
set_tests_properties(mavlink.node_mavlink PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
