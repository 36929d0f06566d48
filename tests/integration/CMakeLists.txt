# Replacing malloc conflicts with the sanitizers' own allocator, so this test is left out of the
# sanitizer build (which checks memory errors instead).
if(NOT ACAS_SANITIZE)
  acas_add_test(no_allocation_test
    SOURCES no_allocation_test.cc
    LIBS acas_blob acas_export acas_test_support acas_platform_linux
    LABELS alloc)
  if(ACAS_STATIC_LINK)
    target_compile_definitions(no_allocation_test PRIVATE ACAS_WRAP_HEAP=1)
    target_link_options(no_allocation_test PRIVATE
      -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free,--wrap=memalign,--wrap=aligned_alloc,--wrap=posix_memalign)
  endif()
endif()

# The training CLI end to end: SIGKILL and resume, bad config (host builds: it runs the real
# binary for a few seconds of training).
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME train_cli_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_cli_test.sh $<TARGET_FILE:acas>)
  set_tests_properties(train_cli_test PROPERTIES LABELS "integration;offline" TIMEOUT 600)
endif()
