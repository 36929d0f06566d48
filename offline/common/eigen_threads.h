// Eigen's products on one thread for the life of a scope: where the caller's own workers are the
// parallelism (each product would otherwise start an OpenMP team of its own and oversubscribe
// the cores), and where a result must not depend on the thread count (Eigen's parallel GEMM
// re-blocks the depth for several threads, which moves the last bits of a float product).
#pragma once

#include <Eigen/Core>

namespace acas::offline {

class SingleThreadedEigen {
 public:
  SingleThreadedEigen() : saved_(Eigen::nbThreads()) { Eigen::setNbThreads(1); }
  ~SingleThreadedEigen() { Eigen::setNbThreads(saved_); }
  SingleThreadedEigen(const SingleThreadedEigen&) = delete;
  SingleThreadedEigen& operator=(const SingleThreadedEigen&) = delete;

 private:
  int saved_;
};

}  // namespace acas::offline
