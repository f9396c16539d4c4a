# Long jobs as operations: the store on the sql:: seam, the worker threads
# that run them, and the gRPC OperationsService.
gtb_library(gtb_operations SOURCES operation_store.cc operation_runner.cc
  DEPS gtb_sql gtb_strings gtb_base PRIVATE_DEPS spdlog::spdlog)
gtb_library(gtb_operations_grpc SOURCES operations_service.cc
  DEPS gtb_operations gtb_auth_grpc gtb_server_common gtb_resource_names gtb_protos)
