#pragma once
// How a process's readers of the per-step topics (world states, commands) take a lost sample.
// Writers always offer RELIABLE and each reader chooses (a best-effort reader matches a reliable
// writer), so processes started with different choices still talk, and a recorder keeps its
// reliable stream from the same writers.
#include <optional>
#include <string>

namespace herding::dds {

enum class Reliability {
  kReliable,    // the middleware repairs losses (acknowledgments, 10 ms heartbeats): lossy networks
  kBestEffort,  // the lockstep repairs them (the world re-publishes every 150 ms and agents answer
                // again): one host, large teams (docs/performance.md, "Best-effort readers")
};

inline constexpr const char* kReliabilityNames[] = {"reliable", "best-effort"};

inline const char* toString(Reliability r) { return kReliabilityNames[static_cast<int>(r)]; }

inline std::optional<Reliability> parseReliability(const std::string& name) {
  if (name == toString(Reliability::kReliable)) return Reliability::kReliable;
  if (name == toString(Reliability::kBestEffort)) return Reliability::kBestEffort;
  return std::nullopt;
}

}  // namespace herding::dds
