# Flight code: the advisory state, the observation builder and the look-ahead's rows (runs on every
# preset); the builder's and the look-ahead's tests live in ../obs and ../lookahead, the folders of
# runtime/core/obs and runtime/core/lookahead.
acas_add_test(advisory_obs_test
  SOURCES advisory_state_test.cc ../obs/observation_test.cc ../lookahead/lookahead_test.cc
  LIBS acas_lookahead acas_obs acas_advisory
  LABELS runtime)
