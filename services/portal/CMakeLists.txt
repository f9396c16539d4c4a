gtb_library(gtb_portal SOURCES demo.cc demo_rig.cc
  DEPS gtb_scoring_store gtb_trajectory gtb_ingestion_store gtb_auth_store gtb_pointcloud gtb_drivers)
add_executable(gtbenchd main.cc)
target_compile_options(gtbenchd PRIVATE ${GTB_WARNINGS})
target_link_libraries(gtbenchd PRIVATE gtb_portal gtb_scoring_grpc gtb_ingestion_grpc gtb_auth_grpc gtb_fusion_service gtb_registration_service gRPC::grpc++_reflection CLI11::CLI11)
