// Static data parallelism: [0, n) split into `threads` contiguous chunks, one std::thread each.
// Work items are independent and keyed by index (see counter_rng.h), so results do not depend on
// the thread count; only the wall time does.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace acas::offline {

// Threads to use when a config says 0: the machine's hardware threads (at least 1).
inline unsigned default_threads() {
  return std::max(1U, std::thread::hardware_concurrency());
}

// Calls body(begin, end, chunk) for each chunk; the first exception thrown by any chunk is
// rethrown here after every thread has finished.
template <typename Body>
void parallel_for(std::size_t n, unsigned threads, Body&& body) {
  threads = std::max(1U, threads);
  const std::size_t chunks = std::min<std::size_t>(threads, std::max<std::size_t>(n, 1));
  if (chunks <= 1) {
    body(std::size_t{0}, n, 0U);
    return;
  }
  std::vector<std::exception_ptr> errors(chunks);
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  auto run = [&](unsigned c) {
    const std::size_t begin = n * c / chunks;
    const std::size_t end = n * (c + 1) / chunks;
    try {
      body(begin, end, c);
    } catch (...) {
      errors[c] = std::current_exception();
    }
  };
  for (unsigned c = 1; c < chunks; ++c) {
    workers.emplace_back(run, c);
  }
  run(0);
  for (std::thread& t : workers) {
    t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
}

}  // namespace acas::offline
