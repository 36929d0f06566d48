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

# A study with a look-ahead, exported and certified with it (a tiny study through the CLI).
if(TARGET acas_study AND TARGET acas AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME tune_lookahead_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_lookahead_test.sh $<TARGET_FILE:acas>)
  set_tests_properties(tune_lookahead_test PROPERTIES LABELS "integration;offline" TIMEOUT 300)
endif()
