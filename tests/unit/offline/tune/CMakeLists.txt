# Reward tuning: the paper's space and its hand overrides.
acas_add_test(offline_tune_test
  SOURCES reward_space_test.cc overrides_test.cc
  LIBS acas_tune
  LABELS offline)

# Studies: config, study file, Slurm executor pieces (where SQLite was found).
if(TARGET acas_study)
  acas_add_test(offline_study_test
    SOURCES study_config_test.cc study_store_test.cc executor_test.cc gates_test.cc
    LIBS acas_study
    LABELS offline)
  target_compile_definitions(offline_study_test PRIVATE
    ACAS_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()

