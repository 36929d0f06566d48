# The reward-tuning optimizer: designs, surrogate, expected improvement, proposals, overrides.
acas_add_test(offline_tune_test
  SOURCES search_space_test.cc latin_hypercube_test.cc box_minimizer_test.cc
          gaussian_process_test.cc expected_improvement_test.cc proposer_test.cc
          overrides_test.cc
  LIBS acas_tune
  LABELS offline)

# Studies: config, study file, Slurm executor pieces (where SQLite was found).
if(TARGET acas_study)
  acas_add_test(offline_study_test
    SOURCES study_config_test.cc study_store_test.cc study_slurm_test.cc gates_test.cc
    LIBS acas_study
    LABELS offline)
  target_compile_definitions(offline_study_test PRIVATE
    ACAS_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
