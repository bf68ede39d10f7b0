#include "common/io/run_output.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "common/io/scenario_loader.h"

namespace herding::core {

std::vector<std::string> agentIds(const Scenario& scenario) {
  std::vector<std::string> ids;
  for (std::size_t slot = 0; slot < scenario.agentCount(); ++slot) ids.push_back(scenario.agentId(slot));
  return ids;
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, std::vector<std::string> ids, bool with_heading)
    : path_(path), ids_(std::move(ids)), with_heading_(with_heading) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  buffer_.resize(1 << 16);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  std::fputs(with_heading_ ? "t,id,x,y,vx,vy,heading\n" : "t,id,x,y,vx,vy\n", file_);
}

TrajectoryWriter::~TrajectoryWriter() {
  if (file_) std::fclose(file_);
}

void TrajectoryWriter::write(const WorldState& state) {
  const std::string t = formatDouble(state.time);
  const auto row = [&](const std::string& id, const AgentState& a) {
    line_.clear();
    line_ += t;
    line_ += ',';
    line_ += id;
    for (double v : {a.position.x(), a.position.y(), a.velocity.x(), a.velocity.y()}) {
      line_ += ',';
      line_ += formatDouble(v);
    }
    if (with_heading_) {
      line_ += ',';
      line_ += formatDouble(a.heading);
    }
    line_ += '\n';
    std::fwrite(line_.data(), 1, line_.size(), file_);
  };
  for (std::size_t slot = 0; slot < state.slotCount() && slot < ids_.size(); ++slot) row(ids_[slot], state.agent(slot));
}

void TrajectoryWriter::close() {
  if (!file_) return;
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) throw std::runtime_error(path_ + ": write failed");
}

std::string summaryJson(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["name"] = s.name;
  j["success"] = s.success;
  j["completed"] = s.completed;
  j["herded"] = s.herded;
  j["t_safe"] = s.t_safe ? nlohmann::ordered_json(*s.t_safe) : nlohmann::ordered_json(nullptr);
  j["t_first_entry"] = s.t_first_entry ? nlohmann::ordered_json(*s.t_first_entry) : nlohmann::ordered_json(nullptr);
  j["breached"] = s.breached;
  j["t_breach"] = s.t_breach ? nlohmann::ordered_json(*s.t_breach) : nlohmann::ordered_json(nullptr);
  j["max_ratio_E_ao"] = s.max_ratio.e_ao;
  j["max_ratio_E_do"] = s.max_ratio.e_do;
  j["max_ratio_R_dd"] = s.max_ratio.r_dd;
  j["max_ratio_R_ad"] = s.max_ratio.r_ad;
  j["max_defender_speed_ratio"] = s.max_defender_speed_ratio;
  j["steps"] = s.steps;
  j["duration"] = s.duration;
  j["rejected_commands"] = s.rejected_commands;
  j["late_commands"] = s.late_commands;
  j["missing_commands"] = s.missing_commands;
  const auto events = [](const std::vector<AgentEvent>& list) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const AgentEvent& e : list) a.push_back({{"id", e.id}, {"t", e.time}});
    return a;
  };
  j["lost_agents"] = events(s.lost_agents);
  j["rejoined_agents"] = events(s.rejoined_agents);
  nlohmann::ordered_json takeovers = nlohmann::ordered_json::array();
  for (const WorldTakeover& w : s.world_takeovers) {
    takeovers.push_back({{"t", w.time}, {"step", w.step}, {"wall_s", w.wall_s}});
  }
  j["world_takeovers"] = takeovers;
  if (s.has_dynamics) {
    j["clamped_inputs"] = {
        {"speed", s.clamps.speed}, {"turn_rate", s.clamps.turn_rate}, {"acceleration", s.clamps.acceleration}};
  }
  if (s.lists_attackers) {
    const auto optional = [](const std::optional<double>& v) {
      return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    nlohmann::ordered_json attackers = nlohmann::ordered_json::array();
    for (const AttackerOutcome& a : s.attackers) {
      attackers.push_back({{"id", a.id},
                           {"herded", a.herded},
                           {"t_safe", optional(a.t_safe)},
                           {"breached", a.breached},
                           {"team", a.team},
                           {"group", a.group},
                           {"t_first_entry", optional(a.t_first_entry)},
                           {"t_breach", optional(a.t_breach)},
                           {"max_ratio_E_ao", a.max_ratio.e_ao},
                           {"max_ratio_E_do", a.max_ratio.e_do},
                           {"max_ratio_R_dd", a.max_ratio.r_dd},
                           {"max_ratio_R_ad", a.max_ratio.r_ad}});
    }
    j["attackers"] = attackers;
  }
  return j.dump(2) + "\n";
}

void writeSummaryFile(const std::string& path, const RunSummary& summary) {
  std::ofstream out(path);
  out << summaryJson(summary);
  if (!out) throw std::runtime_error(path + ": cannot write");
}

std::string summaryLine(const RunSummary& s) {
  const SafetyRatios& r = s.max_ratio;
  const std::pair<const char*, double> ratios[] = {
      {"E_ao", r.e_ao}, {"E_do", r.e_do}, {"R_dd", r.r_dd}, {"R_ad", r.r_ad}, {"speed", s.max_defender_speed_ratio}};
  const auto worst = *std::max_element(std::begin(ratios), std::end(ratios),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
  // A run that did not reach its duration says so first: whatever it shows is not the outcome.
  const char* verdict = !s.completed ? "INTERRUPTED"
                        : s.success  ? "SUCCESS"
                        : s.breached ? "BREACH"
                        : s.herded   ? "herded, unsafe"
                                     : "NOT HERDED";
  std::string herded_count;
  if (s.lists_attackers) {
    int herded = 0;
    for (const AttackerOutcome& a : s.attackers) herded += a.herded;
    herded_count = " (" + std::to_string(herded) + "/" + std::to_string(s.attackers.size()) + " attackers herded)";
  }
  char buffer[320];
  std::snprintf(buffer, sizeof buffer, "%s: %s%s, T_s = %s, worst ratio %s = %.3f%s (%lld steps)", s.name.c_str(),
                verdict, herded_count.c_str(),
                s.t_safe ? (formatDouble(std::round(*s.t_safe * 100.0) / 100.0) + " s").c_str() : "never", worst.first,
                worst.second, worst.second >= 1.0 ? " (>= 1: violated)" : "", static_cast<long long>(s.steps));
  return buffer;
}

void makeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create the folder: " + ec.message());
}

}  // namespace herding::core
