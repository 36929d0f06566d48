acas_add_test(blob_loader_test
  SOURCES blob_loader_test.cc
  LIBS acas_blob acas_export acas_test_support
  LABELS blob)
