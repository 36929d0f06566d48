# Closed-loop evaluation: metrics, score, determinism, and the int8 paths agreeing.
acas_add_test(offline_eval_test
  SOURCES evaluate_test.cc
  LIBS acas_eval acas_rl acas_export
  LABELS offline)

# The re-weighted estimator: its interval's coverage in simulation (schemas/metrics.md).
acas_add_test(offline_stratified_estimate_test
  SOURCES stratified_estimate_test.cc
  LIBS acas_eval
  LABELS offline)
