#pragma once
// Which steps of one run a recording holds: the world states seen (in any order, repeated), and
// the gaps between the first and the last one. A gap is a recorder that the world's writer history
// ran past (docs/architecture.md, "Recording"); the recorder reports it, export refuses it. A
// recording that starts late (a recorder started mid-run) has no gap for that. Pure.
#include <cstdint>
#include <string>
#include <vector>

namespace herding::logger {

class StepCoverage {
 public:
  void add(std::int64_t step);  // a negative step is ignored
  bool empty() const { return seen_.empty(); }
  std::int64_t firstStep() const { return first_; }
  std::int64_t lastStep() const { return static_cast<std::int64_t>(seen_.size()) - 1; }
  std::int64_t missingCount() const { return missing_ - first_; }  // between the first and the last
  // The missing steps as ranges, at most `max_ranges` of them: "5", "1090-2113, 4000 and 2 more".
  std::string describeMissing(std::size_t max_ranges = 3) const;
  // The one sentence of the recorder's warning and of export's error, "" when nothing is missing:
  // "world states 3-5 and 8 are missing from WHERE (4 of 9)", counted from the first step seen.
  std::string missingSentence(const std::string& where) const;

 private:
  std::vector<bool> seen_;    // by step, up to the last one seen
  std::int64_t missing_ = 0;  // the steps unseen from 0 to the last one
  std::int64_t first_ = 0;    // the first step seen
};

}  // namespace herding::logger
