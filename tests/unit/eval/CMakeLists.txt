# Closed-loop evaluation: metrics, score, determinism, and the int8 paths agreeing.
acas_add_test(offline_eval_test
  SOURCES evaluate_test.cc
  LIBS acas_eval acas_rl acas_export
  LABELS offline)
