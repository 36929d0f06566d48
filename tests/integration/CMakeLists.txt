# Replacing malloc conflicts with the sanitizers' own allocator, so this test is left out of the
# sanitizer build (which checks memory errors instead).
if(NOT ACAS_SANITIZE)
  acas_add_test(no_allocation_test
    SOURCES no_allocation_test.cc
    LIBS acas_blob acas_export acas_test_support
    LABELS alloc)
endif()
