cmake_minimum_required(VERSION 3.25)
# Line tables only (-g1): backtraces and perf keep file:line, the code is the
# same -O2, and a translation unit compiles a quarter faster than with full
# -g (an integration test: 25.1 -> 19.4 s; -g0 19.3 s), which is most of a
# cold build on the 2-core CI machine. Variables and types need -g: set
# CMAKE_CXX_FLAGS_RELWITHDEBINFO for a debugging session. Seeded in the cache
# before project(), which then keeps it; an existing build keeps its own.
foreach(lang C CXX)
  if(NOT DEFINED CMAKE_${lang}_FLAGS_RELWITHDEBINFO)
    set(CMAKE_${lang}_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING
        "Flags used by the ${lang} compiler during RelWithDebInfo builds")
  endif()
endforeach()
# C is declared too: Debian's PCL/VTK config fails with CXX alone.
project(gtbench VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GTBENCH_BUILD_TESTS "Build the test suite" ON)
option(GTBENCH_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(GTBENCH_WERROR "Treat our own warnings as errors" OFF)
set(GTBENCH_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
# Module folders to leave out of a partial build, e.g. "drivers;registration".
set(GTBENCH_SKIP "" CACHE STRING "module folders to leave out")

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

if(GTBENCH_SANITIZE)
  add_compile_options(-fsanitize=${GTBENCH_SANITIZE} -fno-omit-frame-pointer)
  # Eigen switches to its own aligned allocator under __SANITIZE_ADDRESS__;
  # Debian's PCL libraries (built without ASan) allocate with malloc, so an
  # Eigen buffer made in libpcl and freed in our code would mismatch.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=${GTBENCH_SANITIZE})
endif()

# Our code builds warning-free; third-party headers come in as SYSTEM.
set(GTB_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(GTBENCH_WERROR)
  list(APPEND GTB_WARNINGS -Werror)
endif()

# gtb_library(NAME [SOURCES...] DEPS ...): one module, one static library.
function(gtb_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${GTB_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# gtb_test(NAME SOURCES... DEPS ...): a GoogleTest binary registered with ctest.
function(gtb_test name)
  if(NOT GTBENCH_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${GTB_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    GTBENCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    GTBENCH_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    GTBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  # NO_PRETTY_VALUES: our parameterised suites name their instances; without
  # it CTest appends gtest's "# GetParam() = 4-byte object <00-00 ...>".
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 NO_PRETTY_VALUES ${GTB_TEST_PROPERTIES})
endfunction()

# Under ASan, LeakSanitizer skips the leaks listed in tests/lsan.supp (inside
# Debian's PCL, not ours); the servers the integration tests start inherit it.
set(GTB_TEST_PROPERTIES "")
if(GTBENCH_SANITIZE MATCHES "address")
  set(GTB_TEST_PROPERTIES PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()

if(GTBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(GTBENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(protos)
add_subdirectory(common)
add_subdirectory(services)
if(EXISTS ${PROJECT_SOURCE_DIR}/drivers/CMakeLists.txt AND NOT "drivers" IN_LIST GTBENCH_SKIP)
  add_subdirectory(drivers)
endif()
add_subdirectory(tests)
