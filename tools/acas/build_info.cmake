# Run at every build (tools/acas/CMakeLists.txt): writes build_info.h with the commit checked out
# now, so a manifest names the commit its toolchain was built from, not the one the tree was
# configured at. configure_file leaves the header untouched while the commit stays the same, so
# an unchanged checkout recompiles nothing.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE ACAS_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0)
  set(ACAS_GIT_COMMIT unknown)
endif()
configure_file(${INPUT} ${OUTPUT} @ONLY)
