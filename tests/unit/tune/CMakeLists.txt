# The reward-tuning optimizer: designs, surrogate, expected improvement, proposals, overrides.
acas_add_test(offline_tune_test
  SOURCES search_space_test.cc latin_hypercube_test.cc box_minimizer_test.cc
          gaussian_process_test.cc expected_improvement_test.cc proposer_test.cc
          overrides_test.cc
  LIBS acas_tune
  LABELS offline)
