# gtbench, the command-line client. The commands are libraries so that tests
# can walk the command tree in-process: gtb_cli, the offline tree (score, and
# the names of the remote commands); gtb_cli_remote, the commands that talk
# to a gtbenchd, with gRPC. main.cc makes gtbench, remote_main.cc
# gtbench-remote.
gtb_library(gtb_cli SOURCES commands.cc score_command.cc evaluation_json.cc
  DEPS gtb_scoring_core gtb_strings CLI11::CLI11 nlohmann_json::nlohmann_json)
gtb_library(gtb_cli_remote
  SOURCES benchmark_commands.cc client.cc json_output.cc leaderboard_commands.cc
          remote_commands.cc remote_common.cc sequence_commands.cc submission_commands.cc
          token_commands.cc dataset_commands.cc import_commands.cc operation_commands.cc
          registration_commands.cc
  DEPS gtb_cli gtb_protos gtb_server_common gtb_crypto gtb_ingestion_import gtb_ingestion_client
       gtb_text)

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

# gtbench (offline, execs gtbench-remote for the server commands) and
# gtbench-remote, linked alike. From the static archives only what is
# referenced is taken, so gtbench carries no gRPC, OpenSSL or protobuf code
# and runs none of their static initialisers.
function(gtb_cli_executable name main)
  add_executable(${name} ${main})
  target_compile_options(${name} PRIVATE ${GTB_WARNINGS})
  if(GTB_CLI_STATIC_FOUND AND NOT GTBENCH_SANITIZE)
    target_link_libraries(${name} PRIVATE ${ARGN}
      -Wl,-Bstatic -Wl,--start-group ${GTB_CLI_STATIC_LIBS} -Wl,--end-group -Wl,-Bdynamic
      Threads::Threads)
    target_link_options(${name} PRIVATE -no-pie -static-libstdc++ -static-libgcc LINKER:--as-needed)
  else()
    target_link_libraries(${name} PRIVATE ${ARGN})
  endif()
endfunction()
gtb_cli_executable(gtbench main.cc
  gtb_cli gtb_scoring_core gtb_trajectory gtb_text gtb_geometry gtb_auth gtb_strings)
gtb_cli_executable(gtbench-remote remote_main.cc
  gtb_cli_remote gtb_cli gtb_scoring_core gtb_trajectory gtb_text gtb_geometry gtb_auth gtb_strings
  gtb_protos gtb_server_common gtb_crypto gtb_ingestion_import gtb_ingestion_client gtb_pointcloud
  gtb_storage)
add_dependencies(gtbench gtbench-remote)

gtb_test(gtbench_cli_tests
  SOURCES ${PROJECT_SOURCE_DIR}/tests/services/cli/cli_commands_test.cc
  DEPS gtb_cli_remote)
