# Formal verification of networks: VNN-LIB properties and branch-and-bound verifiers of the float
# network and of the integer network a blob holds, and properties over the encounter state
# through the observation builder's bounds.
find_package(Threads REQUIRED)
add_library(acas_verify STATIC
  property.cc
  vnnlib.cc
  network_bounds.cc
  verdict.cc
  refutation.cc
  float_verifier.cc
  observation_bounds.cc
  state_verifier.cc
  symmetry.cc
  integer_bounds.cc
  integer_verifier.cc)
target_include_directories(acas_verify PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_verify PUBLIC acas_model acas_quantize acas_mlp acas_obs Eigen3::Eigen PRIVATE Threads::Threads)
acas_project_target(acas_verify)
