#include "tools/logger/recording/step_coverage.h"

#include <utility>

namespace herding::logger {

void StepCoverage::add(std::int64_t step) {
  if (step < 0) return;
  if (seen_.empty() || step < first_) first_ = step;
  const auto i = static_cast<std::size_t>(step);
  if (i >= seen_.size()) {
    missing_ += static_cast<std::int64_t>(i - seen_.size());  // the steps jumped over
    seen_.resize(i + 1, false);
  } else if (!seen_[i]) {
    --missing_;  // a hole filled (a takeover re-publishes earlier states)
  } else {
    return;
  }
  seen_[i] = true;
}

std::string StepCoverage::describeMissing(std::size_t max_ranges) const {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (auto i = static_cast<std::size_t>(first_); i < seen_.size(); ++i) {
    if (seen_[i]) continue;
    if (!ranges.empty() && ranges.back().second + 1 == i) {
      ranges.back().second = i;
    } else {
      ranges.emplace_back(i, i);
    }
  }
  std::string text;
  for (std::size_t r = 0; r < ranges.size() && r < max_ranges; ++r) {
    if (r > 0) text += ranges.size() > max_ranges || r + 1 < ranges.size() ? ", " : " and ";
    text += std::to_string(ranges[r].first);
    if (ranges[r].second != ranges[r].first) text += "-" + std::to_string(ranges[r].second);
  }
  if (ranges.size() > max_ranges) text += " and " + std::to_string(ranges.size() - max_ranges) + " more";
  return text;
}

std::string StepCoverage::missingSentence(const std::string& where) const {
  const std::int64_t missing = missingCount();
  if (missing == 0) return "";
  return "world state" + std::string(missing > 1 ? "s " : " ") + describeMissing() + (missing > 1 ? " are" : " is") +
         " missing from " + where + " (" + std::to_string(missing) + " of " +
         std::to_string(lastStep() - firstStep() + 1) + ")";
}

}  // namespace herding::logger
