# Ground-truth fusion: the pure core (prism poses, station chaining, frame
# calibration, time alignment, CSV sources, EKF + RTS smoother) and the
# offline `gtbench fuse` entry point. No gRPC, no database here.
gtb_library(gtb_fusion
  SOURCES csv_rows.cc frame_calibration.cc fuse.cc fuse_command.cc
          fusion_csv.cc planar_model.cc prism_pose.cc station_chain.cc
          time_alignment.cc validation.cc clock_estimation.cc gtlaser.cc
          gtlaser_background.cc gtlaser_hull_icp.cc gtlaser_scan.cc
  DEPS gtb_lie gtb_stats gtb_trajectory gtb_base Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

file(GLOB GTB_FUSION_TESTS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tests/services/fusion/*_test.cc)
gtb_test(gtbench_fusion_tests SOURCES ${GTB_FUSION_TESTS}
  DEPS gtb_fusion)

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-fusion-bench ${PROJECT_SOURCE_DIR}/tests/services/fusion/bench/fusion_bench.cc)
  target_compile_options(gtbench-fusion-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-fusion-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(gtbench-fusion-bench PRIVATE gtb_fusion benchmark::benchmark)
endif()

add_executable(gtbench-fuse fuse_main.cc)
target_compile_options(gtbench-fuse PRIVATE ${GTB_WARNINGS})
target_link_libraries(gtbench-fuse PRIVATE gtb_fusion CLI11::CLI11)

# T_tracked_scanner from repeated scans of a calibration room: the one part
# of fusion that registers scans (our ICP core, no PCL).
gtb_library(gtb_fusion_scan_calibration SOURCES scan_calibration.cc
  DEPS gtb_fusion gtb_registration_core)

add_subdirectory(service)
