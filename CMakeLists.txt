cmake_minimum_required(VERSION 3.25)
project(horizon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HORIZON_BUILD_TESTS "Build the unit tests" ON)
option(HORIZON_BUILD_BENCH "Build the Google Benchmark suite" ON)

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_library(ERFA_LIBRARY erfa REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-deprecated-enum-enum-conversion)

# The core library: public API in include/, stages and internals in src/. It links only
# OpenCV's core, imgproc and calib3d; decoding, writing, simulation and evaluation are tooling
# targets beside it.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs videoio)
add_library(horizon
  src/common/error.cpp
  src/geometry/line.cpp
  src/geometry/line_fit.cpp
  src/geometry/camera.cpp
  src/geometry/attitude.cpp
  src/image/image.cpp
  src/image/processing.cpp
  src/image/active_area.cpp
  src/refine/edge_refine.cpp
  src/refine/haze_horizon.cpp
  src/ghld/segment.cpp
  src/ghld/cascade.cpp
  src/ghld/sky_grow.cpp
  src/ghld/line_extract.cpp
  src/ghld/lsd.cpp
  src/ghld/confidence.cpp
  src/ghld/detector.cpp
  src/image/dehaze.cpp
  src/hsv/segment.cpp
  src/hsv/edges.cpp
  src/hsv/detector.cpp
  src/track/kalman.cpp
  src/track/gaussian.cpp
  src/track/gyro_ekf.cpp
  src/track/tracker.cpp
  src/pipeline/detector_factory.cpp
  src/pipeline/pipeline.cpp
  src/polar/sun.cpp
  src/polar/stokes.cpp
  src/polar/heading.cpp
)
target_include_directories(horizon
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(horizon PUBLIC opencv_core opencv_imgproc opencv_calib3d PRIVATE yaml-cpp ${ERFA_LIBRARY})

# Tooling: frame sources and writers (imgcodecs, videoio), the renderer, dataset evaluation.
add_library(horizon_io
  src/io/csv.cpp
  src/io/frame_source.cpp
  src/io/writer.cpp
  src/io/overlay.cpp
  src/io/sensor_log.cpp
)
target_include_directories(horizon_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(horizon_io PUBLIC horizon opencv_imgcodecs opencv_videoio PRIVATE Threads::Threads)

add_library(horizon_sim
  src/sim/forward_camera.cpp
  src/sim/rayleigh_sky.cpp
)
target_include_directories(horizon_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(horizon_sim PUBLIC horizon PRIVATE horizon_io opencv_imgcodecs)

add_library(horizon_eval
  src/eval/metrics.cpp
  src/eval/dataset.cpp
)
target_include_directories(horizon_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(horizon_eval PUBLIC horizon PRIVATE horizon_io opencv_imgcodecs)

# The Python module (python/): the pipeline and the tracker over numpy images. The libraries it
# links are built position-independent for it.
option(HORIZON_BUILD_PYTHON "Build the Python module when pybind11 is installed" ON)
if(HORIZON_BUILD_PYTHON)
  # Debian's interpreter, for which apt installs numpy and pytest, unless one is given.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 CONFIG QUIET)
endif()
if(HORIZON_BUILD_PYTHON AND pybind11_FOUND AND Python3_FOUND)
  set_target_properties(horizon PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(horizon_python python/horizon_module.cpp)
  set_target_properties(horizon_python PROPERTIES OUTPUT_NAME horizon
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(horizon_python PRIVATE horizon)
  set(HORIZON_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
endif()

# The command-line tool: one file per subcommand.
add_executable(horizon_cli
  apps/horizon/main.cpp
  apps/horizon/common.cpp
  apps/horizon/cmd_detect.cpp
  apps/horizon/cmd_eval.cpp
  apps/horizon/cmd_simulate.cpp
  apps/horizon/cmd_demo.cpp
  apps/horizon/cmd_enhance.cpp
  apps/horizon/cmd_compare.cpp
  apps/horizon/cmd_heading.cpp
)
set_target_properties(horizon_cli PROPERTIES OUTPUT_NAME horizon)
target_link_libraries(horizon_cli PRIVATE horizon horizon_io horizon_sim horizon_eval CLI11::CLI11 nlohmann_json::nlohmann_json
                      Threads::Threads)

if(HORIZON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(HORIZON_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
