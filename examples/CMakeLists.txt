# Short programs that use the library as an application would; built and run by ctest.
add_executable(attitude_from_image attitude_from_image.cpp)
target_link_libraries(attitude_from_image PRIVATE horizon horizon_io horizon_sim)
add_test(NAME example.attitude_from_image COMMAND attitude_from_image)

add_executable(track_sequence track_sequence.cpp)
target_link_libraries(track_sequence PRIVATE horizon)
add_test(NAME example.track_sequence COMMAND track_sequence)

if(TARGET horizon_python)
  add_test(NAME example.attitude_from_image.py COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/attitude_from_image.py)
  add_test(NAME python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  # The plotting example on a short rendered flight (needs python3-matplotlib).
  add_test(NAME example.plot_flight.py COMMAND bash -c
           "d=$(mktemp -d) && trap 'rm -rf $d' EXIT && $<TARGET_FILE:horizon_cli> simulate $d/flt --flight --frames 20 > /dev/null && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plot_flight.py $d/flt --out $d/flight.png && test -s $d/flight.png")
  set_tests_properties(example.attitude_from_image.py python.pytest example.plot_flight.py PROPERTIES ENVIRONMENT
                       "PYTHONPATH=${HORIZON_PYTHON_DIR};HORIZON_CLI=$<TARGET_FILE:horizon_cli>")
endif()
