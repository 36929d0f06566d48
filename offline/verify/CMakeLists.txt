# Formal verification of networks: VNN-LIB properties and a branch-and-bound verifier.
find_package(Threads REQUIRED)
add_library(acas_verify STATIC
  property.cc
  vnnlib.cc
  network_bounds.cc
  float_verifier.cc)
target_include_directories(acas_verify PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_verify PUBLIC acas_model Eigen3::Eigen PRIVATE Threads::Threads)
acas_project_target(acas_verify)
