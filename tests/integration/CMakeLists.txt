# Replacing malloc conflicts with the sanitizers' own allocator, so this test is left out of the
# sanitizer build (which checks memory errors instead).
if(NOT ACAS_SANITIZE)
  acas_add_test(no_allocation_test
    SOURCES no_allocation_test.cc
    LIBS acas_blob acas_export acas_random_network acas_platform_linux acas_fc_test_support
         acas_loop_driver
    LABELS alloc)
  # The day-long soak (Soak.*): its own entry, label soak (README: "Soak"); under a minute here,
  # so the dev suite runs it too. The aarch64 preset leaves the label out (qemu-user).
  acas_split_test(no_allocation_test soak_test "Soak.*")
  set_tests_properties(soak_test PROPERTIES LABELS "soak" TIMEOUT 600)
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

# The x86 golden results of the end-to-end fixture (tests/data/e2e), which the emulator tests of
# the cross build compare the flight computer's advisories with, are this build's evaluator's.
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME e2e_golden_current
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e_golden_test.sh $<TARGET_FILE:acas> ${PROJECT_SOURCE_DIR}/tests/data/e2e)
  set_tests_properties(e2e_golden_current PROPERTIES LABELS "integration;offline" TIMEOUT 300)
endif()

# Reward-tuning studies end to end through the local executor (real `acas tune task` processes):
# SIGKILL and resume, rescore, overrides, bad input. Only where `acas tune` is built (SQLite).
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING AND TARGET acas_study)
  add_test(NAME tune_cli_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_cli_test.sh $<TARGET_FILE:acas>)
  set_tests_properties(tune_cli_test PROPERTIES LABELS "integration;offline" TIMEOUT 900)
endif()
# `acas export --study` (certification gates, provenance) and `acas tune report` on a tiny study.
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING AND TARGET acas_study)
  add_test(NAME tune_export_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_export_test.sh $<TARGET_FILE:acas>
      $<TARGET_EXISTS:acas_study_plot>)
  set_tests_properties(tune_export_test PROPERTIES LABELS "integration;offline" TIMEOUT 600)
endif()
# A study with a look-ahead, exported and certified with it (a tiny study through the CLI).
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING AND TARGET acas_study)
  add_test(NAME tune_lookahead_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_lookahead_test.sh $<TARGET_FILE:acas>)
  set_tests_properties(tune_lookahead_test PROPERTIES LABELS "integration;offline" TIMEOUT 300)
endif()
# The Slurm executor on a real one-node cluster that the script starts on localhost (Debian's
# slurmctld, slurmd, munge, which the test command installs: tools/setup.sh --slurm). Skipped, and
# shown as skipped, only when not root; missing packages or daemons that do not start fail it.
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING AND TARGET acas_study)
  add_test(NAME tune_slurm_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_slurm_test.sh $<TARGET_FILE:acas>)
  set_tests_properties(tune_slurm_test PROPERTIES LABELS "slurm;offline;integration" TIMEOUT 600
    SKIP_RETURN_CODE 77)
endif()
# One export recipe: eval of a float model equals eval of the blob export writes from it.
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME export_recipe_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_recipe_test.sh $<TARGET_FILE:acas>
      ${PROJECT_SOURCE_DIR}/models/reference.fmlp)
  set_tests_properties(export_recipe_test PROPERTIES LABELS "integration;offline" TIMEOUT 600)
endif()
# Formal verification: the repository's ACAS Xu networks with the properties decided within a
# minute, and a violated one with its counterexample (offline/verify). Label proof: each instance
# runs under VNN-COMP's 116 s timeout, which the asan preset's -O1 build with Eigen's assertions
# cannot keep, so that preset leaves it out (its unit tests, offline_verify_test, still run
# there).
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME verify_acasxu_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verify_acasxu_test.sh $<TARGET_FILE:acas>
      ${PROJECT_SOURCE_DIR})
  set_tests_properties(verify_acasxu_test PROPERTIES LABELS "integration;offline;verify;proof"
    TIMEOUT 1200)
endif()
# ONNX in and out against the real libraries: a PyTorch-trained MLP through torch.onnx.export and
# `acas import-onnx` evaluates as PyTorch does; `acas export-onnx` passes the onnx checker and
# evaluates in NumPy as ours does; export-nnet -> import-nnet is the identity. It runs Debian's
# python3-torch and python3-onnx (/usr/bin/python3; tools/setup.sh installs them) and fmlp_eval,
# our float evaluator on CSV rows.
if(ACAS_BUILD_OFFLINE AND NOT CMAKE_CROSSCOMPILING)
  add_executable(fmlp_eval fmlp_eval.cc)
  acas_project_target(fmlp_eval)
  target_link_libraries(fmlp_eval PRIVATE acas_model acas_offline_common)
  add_test(NAME onnx_roundtrip_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/onnx_roundtrip_test.py
      $<TARGET_FILE:acas> $<TARGET_FILE:fmlp_eval> ${PROJECT_SOURCE_DIR})
  set_tests_properties(onnx_roundtrip_test PROPERTIES LABELS "integration;offline" TIMEOUT 300)
endif()
