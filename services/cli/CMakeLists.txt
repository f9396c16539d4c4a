# gtbench, the command-line client. The commands are a library (gtb_cli) so
# that tests can walk the command tree in-process; main.cc alone makes the
# executable.
file(GLOB GTB_CLI_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM GTB_CLI_SRCS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
gtb_library(gtb_cli SOURCES ${GTB_CLI_SRCS}
  DEPS gtb_scoring_core gtb_protos gtb_server_common gtb_crypto gtb_strings
       CLI11::CLI11 nlohmann_json::nlohmann_json)

# Start-up time is most of what `gtbench --help` or a small `score` costs, and
# on a VM it is dominated by the dynamic loader: mapping and relocating the
# ~55 shared objects of gRPC, Abseil and protobuf took ~25 ms here. So the
# executable takes those from their static archives (Debian ships them),
# links non-PIE (no start-up relocations of our own) with a static libstdc++,
# and leaves only libc and libm to the loader. The archives come right after
# our own libraries, in one group, and --as-needed drops the shared copies
# CMake still appends for the imported targets.
pkg_check_modules(GTB_CLI_STATIC QUIET grpc++ protobuf openssl)
set(GTB_CLI_STATIC_LIBS)
foreach(lib ${GTB_CLI_STATIC_STATIC_LIBRARIES})
  if(NOT lib MATCHES "^(dl|pthread|rt|m|atomic)$")
    list(APPEND GTB_CLI_STATIC_LIBS -l${lib})
  endif()
endforeach()
list(REMOVE_DUPLICATES GTB_CLI_STATIC_LIBS)

add_executable(gtbench main.cc)
target_compile_options(gtbench PRIVATE ${GTB_WARNINGS})
if(GTB_CLI_STATIC_FOUND AND NOT GTBENCH_SANITIZE)
  target_link_libraries(gtbench PRIVATE
    gtb_cli gtb_scoring_core gtb_trajectory gtb_text gtb_geometry gtb_strings gtb_protos
    gtb_server_common gtb_crypto
    -Wl,-Bstatic -Wl,--start-group ${GTB_CLI_STATIC_LIBS} -Wl,--end-group -Wl,-Bdynamic
    Threads::Threads)
  target_link_options(gtbench PRIVATE -no-pie -static-libstdc++ -static-libgcc LINKER:--as-needed)
else()
  target_link_libraries(gtbench PRIVATE gtb_cli)
endif()

gtb_test(gtbench_cli_tests
  SOURCES ${PROJECT_SOURCE_DIR}/tests/services/cli/cli_commands_test.cc
  DEPS gtb_cli)
