# Surrogate reward tuning (issue 5, item 1): Latin hypercube designs, the Matern 5/2 Gaussian
# process, expected improvement with asynchronous (pending-point) proposals, and the paper's hand
# overrides. Study storage and executors build on propose() (schemas/tune.md).
add_library(acas_tune STATIC
  search_space.cc
  latin_hypercube.cc
  box_minimizer.cc
  matern_kernel.cc
  gaussian_process.cc
  expected_improvement.cc
  proposer.cc
  overrides.cc)
target_include_directories(acas_tune PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_tune PUBLIC Eigen3::Eigen acas_offline_common)
acas_project_target(acas_tune)
