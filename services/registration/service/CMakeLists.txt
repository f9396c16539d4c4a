# Registration as a service: pairs while the caller waits, sequences as
# operations whose outputs go back into the dataset.
gtb_library(gtb_registration_service
  SOURCES registration_proto.cc scan_streams.cc map_builder.cc pair_job.cc sequence_job.cc
          registration_service.cc
  DEPS gtb_registration_command gtb_ingestion_grpc gtb_operations_grpc gtb_lie gtb_protos)

file(GLOB GTB_REGISTRATION_SERVICE_TESTS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tests/services/registration/service/*_test.cc)
gtb_test(gtbench_registration_service_tests SOURCES ${GTB_REGISTRATION_SERVICE_TESTS}
  DEPS gtb_registration_service)
