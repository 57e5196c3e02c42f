add_executable(bench_ghld bench_ghld.cpp)
target_include_directories(bench_ghld PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench_ghld PRIVATE horizon benchmark::benchmark)
target_compile_definitions(bench_ghld PRIVATE HORIZON_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
