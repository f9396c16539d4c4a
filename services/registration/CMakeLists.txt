# Registration: our fast core (Eigen + our own KD-tree + TBB, no PCL), global
# registration on PCL's FPFH + RANSAC (one .cc), and the `register pair`
# command the CLI wires. PCL headers cost ~1 GB and 10-16 s per translation
# unit, so they stay in global_registration.cc and one reference test.
find_package(TBB REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features registration filters surface)

gtb_library(gtb_registration_core
  SOURCES filters.cc kdtree.cc neighbour_table.cc pose_graph.cc registration.cc
          smallest_eigenvector.cc
          sequence_registration.cc statistical_filters.cc
  DEPS gtb_pointcloud gtb_stats gtb_base Eigen3::Eigen TBB::tbb)
# The hot loops (k-NN, the Gauss-Newton sums) unroll and vectorise further
# at -O3: 6-15 % off GICP on the real pairs (gtbench-registration-bench).
target_compile_options(gtb_registration_core PRIVATE -O3)

gtb_library(gtb_registration_global
  SOURCES global_registration.cc
  DEPS gtb_registration_core
  PRIVATE_DEPS ${PCL_LIBRARIES})
target_include_directories(gtb_registration_global SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gtb_registration_global PRIVATE ${PCL_DEFINITIONS})
# GCC 12 flags Eigen's unaligned SSE loads of Vector3f inside PCL's Umeyama
# (-Warray-bounds false positive in a system header it inlines here).
target_compile_options(gtb_registration_global PRIVATE -Wno-array-bounds)

gtb_library(gtb_registration_command
  SOURCES register_pair_command.cc register_sequence_command.cc
  DEPS gtb_registration_global gtb_registration_core gtb_trajectory gtb_text
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# MLS smoothing and screened Poisson reconstruction (PCL's surface module,
# in surface.cc only; surface.h is PCL-free), the mesh type and its PLY file.
gtb_library(gtb_registration_surface
  SOURCES surface.cc triangle_mesh.cc
  DEPS gtb_registration_core gtb_pointcloud gtb_strings gtb_base
  PRIVATE_DEPS ${PCL_LIBRARIES})
target_include_directories(gtb_registration_surface SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gtb_registration_surface PRIVATE ${PCL_DEFINITIONS})

# The offline cloud commands (cloud-stats, filter, assemble, reconstruct):
# entropies, the rotating table and the command lines. No PCL header here:
# filter's --mls step and reconstruct reach PCL through surface.h.
gtb_library(gtb_registration_cloud
  SOURCES cloud_entropy.cc rotating_table.cc cloud_commands.cc reconstruct_command.cc
  DEPS gtb_registration_surface gtb_registration_core gtb_pointcloud gtb_strings gtb_base
  PRIVATE_DEPS nlohmann_json::nlohmann_json CLI11::CLI11)

# The control-point error of a registered map against surveyed points (the
# Irma3D evaluation) and its command. Pure: no PCL.
gtb_library(gtb_registration_control_points
  SOURCES control_points.cc control_points_command.cc
  DEPS gtb_geometry gtb_pointcloud gtb_strings gtb_base Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json CLI11::CLI11)

set(REG_TESTS ${PROJECT_SOURCE_DIR}/tests/services/registration)
gtb_test(gtbench_registration_core_tests
  SOURCES ${REG_TESTS}/filters_test.cc
          ${REG_TESTS}/statistical_filters_test.cc ${REG_TESTS}/registration_test.cc
          ${REG_TESTS}/pose_graph_test.cc ${REG_TESTS}/smallest_eigenvector_test.cc
          ${REG_TESTS}/cloud_entropy_test.cc ${REG_TESTS}/rotating_table_test.cc
          ${REG_TESTS}/cloud_commands_test.cc
          ${REG_TESTS}/control_points_test.cc ${REG_TESTS}/control_points_command_test.cc
  DEPS gtb_registration_core gtb_registration_cloud gtb_registration_control_points
       nlohmann_json::nlohmann_json)
# MLS and Poisson (through surface.h, so no PCL header is compiled here), the
# mesh file, and the reconstruct / filter --mls command lines.
gtb_test(gtbench_registration_surface_tests
  SOURCES ${REG_TESTS}/surface_test.cc ${REG_TESTS}/surface_commands_test.cc
  DEPS gtb_registration_surface gtb_registration_cloud nlohmann_json::nlohmann_json)
gtb_test(gtbench_registration_tests
  SOURCES ${REG_TESTS}/real_pairs_test.cc ${REG_TESTS}/register_pair_command_test.cc
          ${REG_TESTS}/sequence_test.cc ${REG_TESTS}/register_sequence_command_test.cc
  DEPS gtb_registration_command nlohmann_json::nlohmann_json)

# PCL as the reference implementation, in its own binary so the PCL-heavy
# translation unit is built once and the core tests stay quick to build.
gtb_test(gtbench_registration_pcl_tests
  SOURCES ${REG_TESTS}/pcl_reference_test.cc
  DEPS gtb_registration_core)
if(TARGET gtbench_registration_pcl_tests)
  target_include_directories(gtbench_registration_pcl_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(gtbench_registration_pcl_tests PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(gtbench_registration_pcl_tests PRIVATE ${PCL_LIBRARIES})
  target_compile_options(gtbench_registration_pcl_tests PRIVATE -Wno-array-bounds)
endif()

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-registration-bench ${REG_TESTS}/registration_bench.cc)
  target_compile_options(gtbench-registration-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-registration-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_include_directories(gtbench-registration-bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(gtbench-registration-bench PRIVATE ${PCL_DEFINITIONS}
    GTBENCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(gtbench-registration-bench PRIVATE gtb_registration_core
    ${PCL_LIBRARIES} benchmark::benchmark)
  target_compile_options(gtbench-registration-bench PRIVATE -Wno-array-bounds)
endif()

add_executable(gtbench-register register_main.cc)
target_compile_options(gtbench-register PRIVATE ${GTB_WARNINGS})
target_link_libraries(gtbench-register PRIVATE gtb_registration_command gtb_registration_cloud
  gtb_registration_control_points CLI11::CLI11)

# The gRPC service: pairs synchronously, sequences as operations.
add_subdirectory(service)
