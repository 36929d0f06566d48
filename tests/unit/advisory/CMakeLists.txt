# Flight code: the advisory state and the observation builder (runs on every preset).
acas_add_test(advisory_obs_test
  SOURCES advisory_state_test.cc observation_test.cc
  LIBS acas_obs acas_advisory
  LABELS runtime)
