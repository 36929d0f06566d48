# Bayesian optimization over a box, knowing nothing of what it optimizes: the search space,
# Latin hypercube designs, a box minimizer, the Matern 5/2 kernel, the Gaussian process, expected
# improvement and asynchronous (pending-point) proposals. offline/tune's studies build on it.
add_library(acas_optimize STATIC
  search_space.cc
  latin_hypercube.cc
  box_minimizer.cc
  matern_kernel.cc
  gaussian_process.cc
  expected_improvement.cc
  proposer.cc)
target_include_directories(acas_optimize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_optimize PUBLIC Eigen3::Eigen acas_offline_common)
acas_project_target(acas_optimize)
