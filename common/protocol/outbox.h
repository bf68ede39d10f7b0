#pragma once
// What a node's writer sends, in what order, and which sample may replace one not yet sent: the
// one rule the world node, the agent node and the protocol simulator share. A writer (a thread of
// the node, a simulated link in the tests) takes samples one at a time; while a write is blocked
// (the middleware stalls), posts queue up here.
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace herding::core {

enum class Delivery {
  // Steady state: only the newest matters (the protocol repeats its newest state or command), so a
  // sample still waiting is replaced by the next sample of this kind.
  kNewestOnly,
  // Catch-up (a takeover's re-published history): every sample reaches the wire, in order.
  kEvery,
};

template <typename Sample>
class Outbox {
 public:
  // A kNewestOnly sample replaces the last waiting sample if that one is kNewestOnly too; anything
  // else is appended. So every kEvery sample is taken exactly once, in the order posted, and the
  // newest sample posted is always the last taken.
  void post(Sample sample, Delivery delivery) {
    if (delivery == Delivery::kNewestOnly && !waiting_.empty() && waiting_.back().second == Delivery::kNewestOnly) {
      waiting_.back().first = std::move(sample);
      ++replaced_;
      return;
    }
    waiting_.emplace_back(std::move(sample), delivery);
  }

  // The next sample to write, oldest first.
  std::optional<Sample> take() {
    if (waiting_.empty()) return std::nullopt;
    std::optional<Sample> next(std::move(waiting_.front().first));
    waiting_.pop_front();
    return next;
  }

  bool empty() const { return waiting_.empty(); }
  // Samples replaced before they were written, since the start.
  std::uint64_t replaced() const { return replaced_; }

 private:
  std::deque<std::pair<Sample, Delivery>> waiting_;
  std::uint64_t replaced_ = 0;
};

}  // namespace herding::core
