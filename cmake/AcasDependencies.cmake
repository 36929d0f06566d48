# Third-party packages, all from Debian (tools/setup.sh installs them).

# libsodium: Ed25519 and SHA-256 for the weight blob. The flight binary links it statically so
# that the emulated board needs nothing but the kernel.
find_path(SODIUM_INCLUDE_DIR sodium.h REQUIRED)
find_library(SODIUM_LIBRARY NAMES libsodium.a sodium REQUIRED)
add_library(acas_sodium INTERFACE)
target_include_directories(acas_sodium SYSTEM INTERFACE ${SODIUM_INCLUDE_DIR})
target_link_libraries(acas_sodium INTERFACE ${SODIUM_LIBRARY})

if(ACAS_BUILD_OFFLINE)
  # Header-only; Debian ships them arch-independent, so the cross-build uses the same headers.
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 2.0 REQUIRED)
  # Eigen runs its large matrix products on OpenMP threads when compiled with it (training the
  # paper-size network). Optional: without it the same code runs them on one thread.
  find_package(OpenMP)
  if(NOT OpenMP_CXX_FOUND)
    message(STATUS "OpenMP not found: Eigen's products in training run on one thread")
  endif()
endif()

if(ACAS_BUILD_TESTS)
  if(CMAKE_CROSSCOMPILING)
    # Debian ships GoogleTest's sources: build them for the target rather than relying on an
    # arm64 binary package.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL)
    # GoogleTest >= 1.11 defines the GTest:: aliases itself (Debian 12 ships 1.12); older
    # sources do not, and the tests link against the namespaced names either way.
    if(NOT TARGET GTest::gtest)
      add_library(GTest::gtest ALIAS gtest)
    endif()
    if(NOT TARGET GTest::gtest_main)
      add_library(GTest::gtest_main ALIAS gtest_main)
    endif()
  else()
    find_package(GTest REQUIRED)
  endif()
endif()

if(ACAS_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING)
  find_package(benchmark REQUIRED)
endif()
