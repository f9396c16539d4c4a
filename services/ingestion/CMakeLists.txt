# Ingestion: datasets of acquisition streams that gateways push, stored once
# each (rows on the sql:: seam, clouds Draco-compressed in the blob store),
# read back and exported; the importers for files people already have.
set(ING_TESTS ${PROJECT_SOURCE_DIR}/tests/services/ingestion)

# The domain and its store (no gRPC): datasets, streams, acquisitions.
gtb_library(gtb_ingestion_store
  SOURCES model.cc ingestion_store.cc
  DEPS gtb_sql gtb_storage gtb_auth gtb_cloud_codec gtb_strings gtb_base)

# The gRPC adapter: message conversions and payload checks, the Push
# session, reads and export.
gtb_library(gtb_ingestion_grpc
  SOURCES ingestion_proto.cc ingestion_service.cc push_session.cc stored_acquisitions.cc
  DEPS gtb_ingestion_store gtb_cloud_codec gtb_pointcloud gtb_trajectory gtb_auth_grpc
       gtb_server_common gtb_resource_names gtb_protos)

# The client side of Push, for the gateway's pusher and the CLI's importers.
gtb_library(gtb_ingestion_client SOURCES push_client.cc DEPS gtb_protos)

gtb_test(gtbench_ingestion_tests
  SOURCES ${ING_TESTS}/ingestion_store_test.cc ${ING_TESTS}/ingestion_proto_test.cc
  DEPS gtb_ingestion_grpc)

# Importers: files on disk (scan folders, trajectories, RAWSEEDS CSVs, ROS 2
# bags) to acquisitions for an AcquisitionSink. No gRPC, no store.
file(GLOB GTB_IMPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/import/*.cc)
if(GTB_IMPORT_SOURCES)
  gtb_library(gtb_ingestion_import
    SOURCES ${GTB_IMPORT_SOURCES}
    DEPS gtb_protos gtb_pointcloud gtb_trajectory gtb_storage gtb_crypto gtb_base Eigen3::Eigen)
  file(GLOB GTB_IMPORT_TESTS CONFIGURE_DEPENDS ${ING_TESTS}/import/*_test.cc)
  if(GTB_IMPORT_TESTS)
    gtb_test(gtbench_ingestion_import_tests SOURCES ${GTB_IMPORT_TESTS} DEPS gtb_ingestion_import)
  endif()
endif()

if(GTBENCH_BUILD_BENCHMARKS)
  add_executable(gtbench-ingestion-bench ${ING_TESTS}/bench/ingestion_bench.cc)
  target_compile_options(gtbench-ingestion-bench PRIVATE ${GTB_WARNINGS})
  target_include_directories(gtbench-ingestion-bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(gtbench-ingestion-bench PRIVATE
    GTBENCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(gtbench-ingestion-bench PRIVATE gtb_ingestion_grpc gtb_ingestion_client
    gtb_drivers benchmark::benchmark)
endif()
