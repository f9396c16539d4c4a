# Resource names and pagination: what every service's adapter and store parse.
gtb_library(gtb_resource_names SOURCES resource_name.cc DEPS gtb_strings gtb_base)
gtb_library(gtb_server_common SOURCES transport.cc uploaded_file.cc
  DEPS gtb_resource_names gtb_crypto gtb_base gRPC::grpc++ spdlog::spdlog OpenSSL::SSL OpenSSL::Crypto)
