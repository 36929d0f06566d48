add_library(acas_test_support STATIC support/random_network.cc)
target_include_directories(acas_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_test_support PUBLIC acas_quantize acas_mlp)
acas_project_target(acas_test_support)

# The DBC reader of the CAN contract tests (schemas/acas.dbc); no offline dependencies, so it
# builds wherever the flight code's tests do.
add_library(acas_test_dbc STATIC support/dbc.cc)
target_include_directories(acas_test_dbc PUBLIC ${PROJECT_SOURCE_DIR})
acas_project_target(acas_test_dbc)

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(fuzz)
# The emulated flight computer runs the cross build's static aarch64 binaries (tools/fce).
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(emulator)
endif()

# Formatting and clang-tidy on the flight code, in the host build that has the compilation
# database for them.
if(NOT CMAKE_CROSSCOMPILING AND NOT ACAS_SANITIZE)
  add_test(NAME lint COMMAND bash ${PROJECT_SOURCE_DIR}/tools/lint.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(lint PROPERTIES LABELS lint)
endif()
