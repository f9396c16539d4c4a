# Unit tests of common/ and scoring (module tests of the other services are
# declared in their own CMakeLists), integration tests and benchmarks.
file(GLOB GTB_UNIT_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/common/text/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/trajectory/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/storage/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/auth/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/strings/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/server/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/common/operations/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/services/scoring/*_test.cc)
gtb_test(gtbench_unit_tests SOURCES ${GTB_UNIT_TESTS}
  DEPS gtb_scoring_store gtb_auth_store gtb_protos gtb_server_common gtb_operations
       nlohmann_json::nlohmann_json)

file(GLOB GTB_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cc)
if(GTBENCH_BUILD_TESTS AND GTB_INTEGRATION_TESTS)
  gtb_test(gtbench_integration_tests SOURCES ${GTB_INTEGRATION_TESTS}
    DEPS gtb_scoring_grpc gtb_auth_grpc gtb_portal gtb_ingestion_client gtb_pointcloud gtb_crypto
         gtb_trajectory gtb_drivers)
  add_dependencies(gtbench_integration_tests gtbenchd gtbench gtbench-gateway)
endif()

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-bench bench/trajectory_bench.cc)
  target_compile_options(gtbench-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(gtbench-bench PRIVATE gtb_scoring_core benchmark::benchmark)
  target_compile_definitions(gtbench-bench PRIVATE
    GTBENCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-leaderboard-bench bench/leaderboard_bench.cc)
  target_compile_options(gtbench-leaderboard-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-leaderboard-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(gtbench-leaderboard-bench PRIVATE gtb_scoring_grpc)
endif()

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-throughput-bench bench/throughput_bench.cc)
  target_compile_options(gtbench-throughput-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-throughput-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(gtbench-throughput-bench PRIVATE gtb_scoring_store gtb_auth_store benchmark::benchmark)
endif()
