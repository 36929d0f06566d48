# obs/, lookahead/, threat/ and tracks/ have no CMakeLists.txt: their tests are built into
# advisory_obs_test (advisory/) and flight_core_test (fc/).
add_subdirectory(mlp)
add_subdirectory(blob)
add_subdirectory(advisory)
add_subdirectory(can)
add_subdirectory(fc)
