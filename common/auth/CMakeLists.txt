# Principals, roles and API tokens for every service: the token primitives,
# the store on the sql:: seam, and the gRPC side (interceptor, AuthService).
gtb_library(gtb_auth SOURCES token.cc principal.cc DEPS gtb_crypto gtb_strings gtb_base)
gtb_library(gtb_auth_store SOURCES auth_store.cc DEPS gtb_auth gtb_resource_names gtb_sql)
gtb_library(gtb_auth_grpc SOURCES authenticator.cc auth_service.cc
  DEPS gtb_auth_store gtb_protos gtb_server_common gRPC::grpc++)
