// A depth-first branch and bound shared among worker threads, for every verifier's search (the
// float network's inputs, the integer network's quantized inputs, encounter states): each thread
// goes on depth first with the last part of its own split, and the other parts go to a shared
// pool, where an idle thread finds them. The tree of boxes is the step's, whatever the thread
// count: only the order differs, so a search that runs to the end decides the same.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

namespace acas::offline::verify {

// `threads` 0: one per core. step(Item, std::vector<Item>& parts) decides one item: true ends the
// search (a counterexample, which the step records itself); otherwise it appends the item's parts
// still to decide (none: decided), the one to go on with last. It is called concurrently. Returns
// true when the deadline ended the search; what a step throws ends it and is rethrown here.
template <typename Item, typename Step>
bool search_shared(std::vector<Item> roots, unsigned threads,
                   std::optional<std::chrono::steady_clock::time_point> deadline,
                   const Step& step) {
  struct Shared {
    std::mutex mutex;
    std::condition_variable ready;
    std::vector<Item> pending;
    unsigned threads = 1;
    unsigned idle = 0;
    std::atomic<bool> stop{false};
    bool timed_out = false;
    std::exception_ptr error;  // the first a step threw, rethrown on the calling thread
  } s;
  s.pending = std::move(roots);
  s.threads = std::max(1U, threads != 0 ? threads : std::thread::hardware_concurrency());
  const auto end = [&s](bool timed_out) {
    std::lock_guard lock(s.mutex);
    s.timed_out = s.timed_out || (timed_out && !s.stop);
    s.stop = true;
    s.ready.notify_all();
  };
  const auto work = [&] {
    std::optional<Item> item;
    std::vector<Item> parts;
    for (;;) {
      if (!item) {
        std::unique_lock lock(s.mutex);
        ++s.idle;
        // Every waiting thread counts itself idle: the search is over when all are and nothing
        // is pending.
        s.ready.wait(lock, [&] { return s.stop || !s.pending.empty() || s.idle == s.threads; });
        if (s.stop || s.pending.empty()) {
          s.stop = true;
          s.ready.notify_all();
          return;
        }
        --s.idle;
        item = std::move(s.pending.back());
        s.pending.pop_back();
      }
      if (s.stop.load(std::memory_order_relaxed)) {
        return;  // another thread found a counterexample, or ran out of time
      }
      if (deadline && std::chrono::steady_clock::now() > *deadline) {
        end(true);
        return;
      }
      parts.clear();
      bool found = false;
      try {
        found = step(std::move(*item), parts);
      } catch (...) {
        std::lock_guard lock(s.mutex);
        if (!s.error) {
          s.error = std::current_exception();
        }
        found = true;
      }
      if (found) {
        end(false);
        return;
      }
      item.reset();
      if (parts.empty()) {
        continue;
      }
      item = std::move(parts.back());
      parts.pop_back();
      if (!parts.empty()) {
        {
          std::lock_guard lock(s.mutex);
          for (Item& p : parts) {
            s.pending.push_back(std::move(p));
          }
        }
        s.ready.notify_all();
      }
    }
  };
  std::vector<std::thread> workers;
  for (unsigned t = 1; t < s.threads; ++t) {
    workers.emplace_back(work);
  }
  work();
  for (std::thread& w : workers) {
    w.join();
  }
  if (s.error) {
    std::rethrow_exception(s.error);
  }
  return s.timed_out;
}

// The deadline `timeout_seconds` from now; none for 0.
inline std::optional<std::chrono::steady_clock::time_point> deadline_after(double timeout_seconds) {
  if (timeout_seconds <= 0.0) {
    return std::nullopt;
  }
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(timeout_seconds));
}

}  // namespace acas::offline::verify
