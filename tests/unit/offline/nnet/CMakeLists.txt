# NNet import and export.
acas_add_test(offline_nnet_test
  SOURCES nnet_reader_test.cc nnet_writer_test.cc
  LIBS acas_nnet
  LABELS offline)
target_compile_definitions(offline_nnet_test PRIVATE
  ACAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
