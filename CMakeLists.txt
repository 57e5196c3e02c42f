cmake_minimum_required(VERSION 3.25)
project(horizon VERSION 0.2.0 DESCRIPTION "Roll and pitch from the horizon line of a forward camera"
        HOMEPAGE_URL "https://github.com/horizon-attitude/horizon" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every library is position-independent, so that it links into shared objects (the Python
# module, a user's plugin) as well as executables.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Tests and benchmarks only when Horizon is the top-level project, not under add_subdirectory.
option(HORIZON_BUILD_TESTS "Build the unit tests and the examples" ${PROJECT_IS_TOP_LEVEL})
option(HORIZON_BUILD_BENCH "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
# `make sanitize` and `make fuzz` (build-san/): every target with AddressSanitizer and
# UndefinedBehaviorSanitizer, any report fatal. With HORIZON_FUZZ (Clang only) the code is also
# instrumented for libFuzzer and the targets in fuzz/ are built.
option(HORIZON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HORIZON_FUZZ "Build the libFuzzer targets in fuzz/ (Clang; implies HORIZON_SANITIZE)" OFF)
if(HORIZON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HORIZON_FUZZ needs Clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(HORIZON_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HORIZON_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# ERFA (the IAU's SOFA routines) has no CMake or pkg-config file: checked here, linked by name
# so that the exported targets ask for -lerfa rather than this machine's path.
find_library(ERFA_LIBRARY erfa REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-deprecated-enum-enum-conversion)

# The core library: public API in include/, stages and internals in src/. It links only
# OpenCV's core, imgproc and calib3d; decoding, writing, simulation and evaluation are tooling
# targets beside it.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs videoio)
add_library(horizon
  src/common/error.cpp
  src/common/version.cpp
  src/geometry/line.cpp
  src/geometry/line_fit.cpp
  src/geometry/camera.cpp
  src/geometry/attitude.cpp
  src/geometry/horizon_curve.cpp
  src/image/image.cpp
  src/image/processing.cpp
  src/image/active_area.cpp
  src/image/glyphs.cpp
  src/refine/edge_refine.cpp
  src/refine/haze_horizon.cpp
  src/ghld/segment.cpp
  src/ghld/cascade.cpp
  src/ghld/sky_grow.cpp
  src/ghld/sky_beyond.cpp
  src/ghld/line_extract.cpp
  src/ghld/lsd.cpp
  src/ghld/confidence.cpp
  src/ghld/detector.cpp
  src/image/filters.cpp
  src/image/dehaze.cpp
  src/hsv/segment.cpp
  src/hsv/edges.cpp
  src/hsv/detector.cpp
  src/track/kalman.cpp
  src/track/gaussian.cpp
  src/track/gyro_ekf.cpp
  src/track/noise_estimator.cpp
  src/track/tracker.cpp
  src/pipeline/detector_factory.cpp
  src/pipeline/pipeline.cpp
  src/polar/sun.cpp
  src/polar/stokes.cpp
  src/polar/heading.cpp
  src/polar/sun_vector.cpp
)
# The version header, generated from the project's version.
configure_file(include/horizon/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/horizon/version.hpp @ONLY)
target_include_directories(horizon
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(horizon PUBLIC opencv_core opencv_imgproc opencv_calib3d PRIVATE yaml-cpp erfa)

# Tooling: frame sources and writers (imgcodecs, videoio), the renderer, dataset evaluation.
add_library(horizon_io
  src/io/csv.cpp
  src/io/frame_source.cpp
  src/io/image_header.cpp
  src/io/writer.cpp
  src/io/overlay.cpp
  src/io/sensor_log.cpp
  src/io/mavlink.cpp
  src/io/mavlink_link.cpp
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

# The names a user links: horizon::horizon (the core), horizon::io (frame sources, writers),
# horizon::sim (the renderer), horizon::eval (datasets and metrics); the same inside this tree.
set_target_properties(horizon_io PROPERTIES EXPORT_NAME io)
set_target_properties(horizon_sim PROPERTIES EXPORT_NAME sim)
set_target_properties(horizon_eval PROPERTIES EXPORT_NAME eval)
add_library(horizon::horizon ALIAS horizon)
add_library(horizon::io ALIAS horizon_io)
add_library(horizon::sim ALIAS horizon_sim)
add_library(horizon::eval ALIAS horizon_eval)

# The Python module (python/): the pipeline and the tracker over numpy images.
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
  pybind11_add_module(horizon_python python/horizon_module.cpp)
  set_target_properties(horizon_python PROPERTIES OUTPUT_NAME horizon
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(horizon_python PRIVATE horizon)
  set(HORIZON_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
  # Debian's own place for modules of a prefix: /usr/lib/python3/dist-packages for the .deb,
  # /usr/local/lib/python3/dist-packages for `cmake --install` (both on Debian's sys.path).
  set(HORIZON_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
      "Where cmake --install puts the Python module, relative to the prefix")
  install(TARGETS horizon_python LIBRARY DESTINATION ${HORIZON_PYTHON_INSTALL_DIR} COMPONENT python)
endif()

# The command-line tool: one file per subcommand, in a library that the fuzz targets also link.
add_library(horizon_cli_lib STATIC
  apps/horizon/common.cpp
  apps/horizon/cmd_detect.cpp
  apps/horizon/cmd_eval.cpp
  apps/horizon/cmd_simulate.cpp
  apps/horizon/cmd_demo.cpp
  apps/horizon/cmd_enhance.cpp
  apps/horizon/cmd_compare.cpp
  apps/horizon/cmd_heading.cpp
  apps/horizon/mavlink_bridge.cpp
)
target_link_libraries(horizon_cli_lib PUBLIC horizon horizon_io horizon_sim horizon_eval CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)
add_executable(horizon_cli apps/horizon/main.cpp)
set_target_properties(horizon_cli PROPERTIES OUTPUT_NAME horizon)
target_link_libraries(horizon_cli PRIVATE horizon_cli_lib)

# Installation: the libraries with their exported targets (horizonConfig.cmake, its version
# file, horizonTargets.cmake), the headers, the CLI and a pkg-config file. The libraries are
# static, so their private dependencies (yaml-cpp, ERFA, threads) travel with the targets as
# link-only entries, and horizonConfig.cmake finds them again.
install(TARGETS horizon horizon_io horizon_sim horizon_eval EXPORT horizonTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS horizon_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/horizon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/horizon/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/horizon)
set(HORIZON_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/horizon)
install(EXPORT horizonTargets NAMESPACE horizon:: DESTINATION ${HORIZON_CMAKE_DIR})
configure_package_config_file(cmake/horizonConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/horizonConfig.cmake
                              INSTALL_DESTINATION ${HORIZON_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/horizonConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/horizonConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/horizonConfigVersion.cmake
        DESTINATION ${HORIZON_CMAKE_DIR})
# The .pc file finds the prefix from its own place, so that it holds for `cmake --install
# --prefix` and for the .deb alike.
file(RELATIVE_PATH HORIZON_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/horizon.pc.in ${CMAKE_CURRENT_BINARY_DIR}/horizon.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/horizon.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES LICENSE CHANGELOG.md README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cpack -G DEB` in the build folder: one package with the libraries, headers, CLI and module.
set(CPACK_PACKAGE_NAME horizon)
set(CPACK_PACKAGE_VENDOR "Horizon developers")
set(CPACK_PACKAGE_CONTACT "Horizon developers <horizon@localhost>")
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_CURRENT_SOURCE_DIR}/LICENSE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# What the CLI runs on and what the headers and static libraries need to be linked.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libopencv-dev (>= 4.5), libyaml-cpp-dev, liberfa-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

if(HORIZON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(HORIZON_FUZZ)
  # The image stages compare pixel values in their inner loops, where libFuzzer's comparison
  # tracing finds no structure of the input and costs most of the time: their edges are still
  # traced for coverage, their comparisons are not.
  file(GLOB HORIZON_PIXEL_LOOPS ${CMAKE_CURRENT_SOURCE_DIR}/src/ghld/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/hsv/*.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/src/image/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/refine/*.cpp)
  set_source_files_properties(${HORIZON_PIXEL_LOOPS} PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
  add_subdirectory(fuzz)
endif()
if(HORIZON_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
