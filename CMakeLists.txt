cmake_minimum_required(VERSION 3.25)
project(acas-drl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The offline toolchain and the tools cross-build too (everything they use is header-only or
# available for arm64), but benchmarks need Google Benchmark, which only the host has.
option(ACAS_BUILD_OFFLINE "Build the offline toolchain and the acas CLI" ON)
option(ACAS_BUILD_TESTS "Build the tests" ON)
option(ACAS_BUILD_BENCH "Build the benchmarks (tools/bench)" ON)
# Offline code for this machine's instruction set (training speed); never for a cross-build.
if(CMAKE_CROSSCOMPILING)
  set(ACAS_OFFLINE_NATIVE_DEFAULT OFF)
else()
  set(ACAS_OFFLINE_NATIVE_DEFAULT ON)
endif()
option(ACAS_OFFLINE_NATIVE "Build offline code and tools with -march=native" ${ACAS_OFFLINE_NATIVE_DEFAULT})
option(ACAS_UNITY_BUILD "Compile offline, tool and test sources in batches (faster full builds)" ON)
option(ACAS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AcasTargets)
include(AcasDependencies)

if(ACAS_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(runtime)
if(ACAS_BUILD_OFFLINE)
  add_subdirectory(offline)
  add_subdirectory(tools)
endif()
if(ACAS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
