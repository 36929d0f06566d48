# The main of every GoogleTest binary (a skip makes the binary's CTest entry Skipped) and the
# host's declared requirements (a skip of something the host must run fails instead).
add_library(acas_gtest_main STATIC support/gtest_main.cc support/host_requirements.cc)
target_include_directories(acas_gtest_main PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_gtest_main PUBLIC GTest::gtest)
acas_project_target(acas_gtest_main)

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
  # lint fails, with its reason, when its compilation database names none of the flight code.
  add_test(NAME lint_refuses_zero_files
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/lint_zero_files_test.sh
      ${PROJECT_SOURCE_DIR}/tools/lint.sh)
  set_tests_properties(lint_refuses_zero_files PROPERTIES LABELS lint)
  # docs/DESIGN.md's dependency arrows, checked on every #include of the tree, and shown to fail
  # on a tree with wrong ones.
  add_test(NAME include_rules_test
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/include_rules_test.sh ${PROJECT_SOURCE_DIR})
  add_test(NAME include_rules_catches_a_wrong_include
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/include_rules_catch_test.sh
      ${PROJECT_SOURCE_DIR}/tests/integration/include_rules_test.sh)
  set_tests_properties(include_rules_test include_rules_catches_a_wrong_include PROPERTIES
    LABELS lint)
endif()
