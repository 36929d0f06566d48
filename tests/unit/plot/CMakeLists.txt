# Pictures: the policy plot's cells against the policy, PNG/SVG output, training-log parsing.
acas_add_test(offline_plot_test
  SOURCES plot_test.cc
  LIBS acas_plot acas_rl
  LABELS offline)
