# The fusion service: streams of a dataset into the smoother, the result
# published as a GT version; runs as an operation.
gtb_library(gtb_fusion_service
  SOURCES stream_sources.cc fusion_job.cc fusion_service.cc
  DEPS gtb_fusion gtb_ingestion_grpc gtb_scoring_store gtb_operations_grpc gtb_protos)

file(GLOB GTB_FUSION_SERVICE_TESTS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tests/services/fusion/service/*_test.cc)
gtb_test(gtbench_fusion_service_tests SOURCES ${GTB_FUSION_SERVICE_TESTS}
  DEPS gtb_fusion_service gtb_fusion_scan_calibration)
