# Formal verification: the VNN-LIB reader, the soundness of the bounds, and the verifier's
# answers against exhaustive checks and the ACAS Xu properties, and the integer verifier against
# brute force over every point of small quantized boxes (offline/verify).
acas_add_test(offline_verify_test
  SOURCES vnnlib_test.cc network_bounds_test.cc float_verifier_test.cc integer_verifier_test.cc
    observation_bounds_test.cc state_verifier_test.cc symmetry_test.cc
    state_integer_verifier_test.cc
  LIBS acas_verify acas_nnet acas_model acas_random_network
  LABELS offline verify)
target_compile_definitions(offline_verify_test PRIVATE
  ACAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  ACAS_PROPERTIES_DIR="${PROJECT_SOURCE_DIR}/data/properties")
