# Flight core, track table and multi-threat rule (flight code; host and qemu-user). The blobs are
# made in the test by the offline exporter, as in tests/unit/blob.
add_library(acas_fc_test_support STATIC fc_test_support.cc)
target_link_libraries(acas_fc_test_support PUBLIC acas_fc acas_bus_inputs acas_export
  acas_random_network GTest::gtest)
acas_project_target(acas_fc_test_support)

acas_add_test(flight_core_test
  SOURCES track_table_test.cc multi_threat_test.cc flight_core_test.cc
  LIBS acas_fc_test_support
  LABELS runtime)

# The real flight loop in-process over the Unix transport (tools/harness: the driver and the
# loop's files and storage, shared with the no-allocation test, the streamer's flight-loop test
# and the cycle-time benchmark).
if(TARGET acas_loop_driver)
  acas_add_test(flight_loop_test
    SOURCES flight_loop_test.cc
    LIBS acas_loop_driver acas_fc_test_support
    LABELS runtime)
endif()

# The flight core against the offline evaluator's policy on the same encounters and blob.
if(ACAS_BUILD_OFFLINE)
  acas_add_test(flight_core_offline_test
    SOURCES offline_equivalence_test.cc
    LIBS acas_fc_test_support acas_eval acas_sim
    LABELS runtime)
endif()
