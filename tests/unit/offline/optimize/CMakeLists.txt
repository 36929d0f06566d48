# The optimizer: search space, designs, box minimizer, surrogate, expected improvement, proposals
# (constrained ones too).
acas_add_test(offline_optimize_test
  SOURCES search_space_test.cc latin_hypercube_test.cc box_minimizer_test.cc
          gaussian_process_test.cc expected_improvement_test.cc proposer_test.cc
          constrained_proposer_test.cc
  LIBS acas_optimize
  LABELS offline)
