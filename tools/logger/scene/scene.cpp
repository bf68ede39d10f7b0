#include "tools/logger/scene/scene.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "common/io/scenario_loader.h"
#include "common/math/super_ellipse.h"

namespace herding::logger {

namespace {

using Json = nlohmann::ordered_json;

constexpr std::size_t kTrailPoints = 50;  // 5 s of simulated time at one point per kSceneEverySteps
constexpr double kAgentDiameter = 0.6;    // m: drawn larger than rho (0.1 m) to be seen at 100 m

Json timeOf(double t) {
  const double sec = std::floor(t);
  long long nsec = std::llround((t - sec) * 1e9);
  long long whole = static_cast<long long>(sec);
  if (nsec >= 1000000000LL) {
    ++whole;
    nsec -= 1000000000LL;
  }
  return {{"sec", std::max(0LL, whole)}, {"nsec", nsec}};
}

Json point(double x, double y, double z = 0.0) { return {{"x", x}, {"y", y}, {"z", z}}; }
Json pose(double x, double y, double z = 0.0) {
  return {{"position", point(x, y, z)}, {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}};
}
Json colour(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

Json entity(const std::string& id, const Json& timestamp) {
  return {{"timestamp", timestamp},
          {"frame_id", "world"},
          {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", false},
          {"metadata", Json::array()},
          {"arrows", Json::array()},
          {"cubes", Json::array()},
          {"spheres", Json::array()},
          {"cylinders", Json::array()},
          {"lines", Json::array()},
          {"triangles", Json::array()},
          {"texts", Json::array()},
          {"models", Json::array()}};
}

// Drawn points to the millimetre: a scene with full doubles was 44 KB, most of it outline and trail
// digits nobody sees (the agents' own positions stay exact, in their spheres and metadata).
double millimetres(double v) { return std::round(v * 1000.0) / 1000.0; }

Json line(int type, const std::vector<core::Vec2>& points, const Json& c, double thickness) {
  Json pts = Json::array();
  for (const core::Vec2& p : points) pts.push_back(point(millimetres(p.x()), millimetres(p.y()), 0.05));
  return {{"type", type},  {"pose", pose(0, 0)}, {"thickness", thickness},  {"scale_invariant", false},
          {"points", pts}, {"color", c},         {"colors", Json::array()}, {"indices", Json::array()}};
}

Json text(const core::Vec2& at, double z, const std::string& s, double size, const Json& c) {
  return {{"pose", pose(at.x(), at.y(), z)}, {"billboard", true}, {"font_size", size},
          {"scale_invariant", true},         {"color", c},        {"text", s}};
}

// Colour group i: attacker i in a strong colour, its team in one colour of another family, the
// colours of plot.py's GROUPS (the team's is its colour map at 0.7). Spare defenders are grey.
struct ColourGroup {
  double attacker[3];
  double team[3];
};
const ColourGroup kColourGroups[] = {
    {{1.0, 0.0, 0.0}, {0.179, 0.493, 0.735}},        // red, Blues
    {{1.0, 0.549, 0.0}, {0.182, 0.593, 0.307}},      // darkorange, Greens
    {{0.502, 0.0, 0.502}, {0.235, 0.554, 0.526}},    // purple, Teals
    {{0.647, 0.165, 0.165}, {0.449, 0.384, 0.674}},  // brown, Purples
    {{1.0, 0.078, 0.576}, {0.887, 0.332, 0.031}},    // deeppink, Oranges
};
constexpr std::size_t kGroupCount = sizeof kColourGroups / sizeof kColourGroups[0];
const double kSpareColour[3] = {0.6, 0.6, 0.6};

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", v);
  return buffer;
}

// The outline O^m an obstacle's formation keeps out of, as 72 points.
std::vector<core::Vec2> outlineOf(const core::ObstacleModel& o) {
  std::vector<core::Vec2> outline;
  outline.reserve(72);
  for (int i = 0; i < 72; ++i)
    outline.push_back(core::levelSetBoundaryPoint(o.shape, o.formation_levels.lower, 2.0 * core::kPi * i / 72.0));
  return outline;
}

// "x_min,y_min,x_max,y_max" (m) of what a viewer must show: the obstacles with their outlines, P, S
// and every agent's start. The live page fits its view to it once per run, so nothing jumps.
std::string extentText(const core::Scenario& scenario, const core::HerdingModel& model) {
  core::Vec2 lo = core::Vec2::Constant(std::numeric_limits<double>::infinity());
  core::Vec2 hi = -lo;
  const auto add = [&](const core::Vec2& p, double r) {  // a disc of radius r at p
    lo = lo.cwiseMin(p - core::Vec2::Constant(r));
    hi = hi.cwiseMax(p + core::Vec2::Constant(r));
  };
  for (const core::ObstacleModel& o : model.obstacles) {
    for (const core::Vec2& p : outlineOf(o)) add(p, 0.0);  // the outline encloses the obstacle
  }
  add(scenario.protected_area.center, scenario.protected_area.radius);
  add(scenario.safe_area.center, scenario.safe_area.radius);
  for (const core::AttackerSpec& a : scenario.attackers) add(a.position, 0.0);
  for (const core::Vec2& p : scenario.defenders.positions) add(p, 0.0);
  return number(lo.x()) + "," + number(lo.y()) + "," + number(hi.x()) + "," + number(hi.y());
}

}  // namespace

SceneBuilder::SceneBuilder(const core::Scenario& scenario, std::uint64_t run_id)
    : scenario_(scenario), model_(core::buildHerdingModel(scenario_)), teams_(model_, scenario_), run_id_(run_id) {
  trails_.resize(scenario_.agentCount());
  const Json epoch = timeOf(0.0);
  Json obstacles = entity("obstacles", epoch);
  for (const core::ObstacleModel& o : model_.obstacles) {
    obstacles["cubes"].push_back({{"pose", pose(o.rect.center.x(), o.rect.center.y(), 0.5)},
                                  {"size", point(o.rect.width, o.rect.height, 1.0)},
                                  {"color", colour(0.35, 0.35, 0.35, 1.0)}});
    obstacles["lines"].push_back(line(1, outlineOf(o), colour(0.5, 0.5, 0.5, 0.8), 0.08));
  }
  Json areas = entity("areas", epoch);
  const auto disc = [&](const core::Circle& c, const Json& col, const std::string& label) {
    areas["cylinders"].push_back({{"pose", pose(c.center.x(), c.center.y(), 0.01)},
                                  {"size", point(2 * c.radius, 2 * c.radius, 0.02)},
                                  {"bottom_scale", 1.0},
                                  {"top_scale", 1.0},
                                  {"color", col}});
    areas["texts"].push_back(text(c.center, 0.5, label, 14.0, colour(1, 1, 1, 1)));
  };
  disc(scenario_.protected_area, colour(0.8, 0.1, 0.8, 0.35), "P");
  disc(scenario_.safe_area, colour(0.1, 0.75, 0.2, 0.35), "S");
  areas["metadata"].push_back({{"key", "extent"}, {"value", extentText(scenario_, model_)}});
  // Each static entity is dumped once, without its leading timestamp, which update() writes in front.
  for (const Json* e : {&obstacles, &areas}) {
    Json rest = *e;
    rest.erase("timestamp");
    static_entities_after_timestamp_.push_back(rest.dump().substr(1));  // `"frame_id":...}`
  }
}

void SceneBuilder::addDiagnostics(const core::DiagnosticsMessage& d) {
  if (core::isFinite(d.goal)) goals_[d.agent_id] = d.goal;
}

void SceneBuilder::observe(const core::WorldState& state) {
  if (state.slotCount() != scenario_.agentCount()) return;
  if (last_step_ && state.step <= *last_step_) return;  // a repeat or an older state
  last_step_ = state.step;
  core::observeForDefender(state, observation_);
  teams_.update(observation_);
  now_ = core::safetyRatios(model_, state);
  worst_.e_ao = std::max(worst_.e_ao, now_.e_ao);
  worst_.e_do = std::max(worst_.e_do, now_.e_do);
  worst_.r_dd = std::max(worst_.r_dd, now_.r_dd);
  worst_.r_ad = std::max(worst_.r_ad, now_.r_ad);
  if (state.step % kSceneEverySteps != 0) return;
  for (std::size_t slot = 0; slot < trails_.size(); ++slot) {
    std::vector<core::Vec2>& trail = trails_[slot];
    trail.push_back(state.agent(slot).position);
    if (trail.size() > kTrailPoints) trail.erase(trail.begin());
  }
}

std::string SceneBuilder::update(const core::WorldState& state) {
  observe(state);
  const Json stamp = timeOf(state.time);
  Json agents = entity("agents", stamp);
  Json trails = entity("trails", stamp);
  Json goals = entity("goals", stamp);
  const core::TeamPlan& plan = teams_.plan();
  const std::size_t m = scenario_.attackers.size();
  Json teams = Json::array();
  for (std::size_t slot = 0; slot < state.slotCount() && slot < scenario_.agentCount(); ++slot) {
    const core::AgentState& a = state.agent(slot);
    const std::string id = scenario_.agentId(slot);
    const double* rgb = kSpareColour;
    std::string team;  // a defender's attacker, or "spare"
    if (slot < m) {
      rgb = kColourGroups[slot % kGroupCount].attacker;
    } else {
      int attacker = plan.attacker_of[slot - m];
      if (attacker < 0 && m == 1) attacker = 0;  // one team: before it forms too
      if (attacker >= 0) rgb = kColourGroups[static_cast<std::size_t>(attacker) % kGroupCount].team;
      team = attacker < 0 ? "spare" : scenario_.agentId(static_cast<std::size_t>(attacker));
      teams.push_back({{"key", "team " + id}, {"value", team}});
    }
    const double alpha = a.alive ? 1.0 : 0.3;
    agents["spheres"].push_back({{"pose", pose(a.position.x(), a.position.y(), 0.3)},
                                 {"size", point(kAgentDiameter, kAgentDiameter, kAgentDiameter)},
                                 {"color", colour(rgb[0], rgb[1], rgb[2], alpha)}});
    agents["texts"].push_back(text(a.position, 1.0, id, 11.0, colour(rgb[0], rgb[1], rgb[2], 1.0)));
    agents["metadata"].push_back(
        {{"key", id},
         {"value", core::formatDouble(a.position.x()) + "," + core::formatDouble(a.position.y()) +
                       (slot < m ? ",attacker" : ",defender") + (a.alive ? "" : ",lost")}});
    if (trails_[slot].size() >= 2)
      trails["lines"].push_back(line(0, trails_[slot], colour(rgb[0], rgb[1], rgb[2], 0.6), 0.12));
    if (slot >= m) {
      const auto g = goals_.find(id);
      if (g != goals_.end()) {
        goals["spheres"].push_back({{"pose", pose(g->second.x(), g->second.y(), 0.1)},
                                    {"size", point(0.25, 0.25, 0.25)},
                                    {"color", colour(rgb[0], rgb[1], rgb[2], 0.5)}});
      }
    }
  }
  // Groups of attackers herded by one team (attacker_groups.h): "group aK" is the lead's id, and a
  // circle round each group of several (1 m outside its members), in its lead's colour.
  Json groups = entity("groups", stamp);
  for (std::size_t a = 0; a < m && a < state.attackers.size(); ++a) {
    const int lead = plan.group_of[a] >= 0 ? plan.group_of[a] : static_cast<int>(a);
    teams.push_back(
        {{"key", "group " + scenario_.agentId(a)}, {"value", scenario_.agentId(static_cast<std::size_t>(lead))}});
    if (lead != static_cast<int>(a)) continue;
    std::vector<core::Vec2> members;
    for (std::size_t b = 0; b < m; ++b) {
      if (plan.group_of[b] == static_cast<int>(a)) members.push_back(state.attackers[b].position);
    }
    if (members.size() < 2) continue;
    core::Vec2 centre = core::Vec2::Zero();
    for (const core::Vec2& p : members) centre += p;
    centre /= static_cast<double>(members.size());
    double radius = 0.0;
    for (const core::Vec2& p : members) radius = std::max(radius, (p - centre).norm());
    radius += 1.0;
    std::vector<core::Vec2> circle;
    for (int k = 0; k < 48; ++k) circle.push_back(centre + radius * core::unitFromAngle(2.0 * core::kPi * k / 48.0));
    const double* rgb = kColourGroups[a % kGroupCount].attacker;
    groups["lines"].push_back(line(1, circle, colour(rgb[0], rgb[1], rgb[2], 0.8), 0.08));
  }
  Json status = entity("status", stamp);
  const std::pair<const char*, double> values[] = {
      {"E_ao", now_.e_ao},       {"E_do", now_.e_do},       {"R_dd", now_.r_dd},       {"R_ad", now_.r_ad},
      {"max_E_ao", worst_.e_ao}, {"max_E_do", worst_.e_do}, {"max_R_dd", worst_.r_dd}, {"max_R_ad", worst_.r_ad}};
  status["metadata"].push_back({{"key", "step"}, {"value", std::to_string(state.step)}});
  status["metadata"].push_back({{"key", "time"}, {"value", core::formatDouble(state.time)}});
  status["metadata"].push_back({{"key", "phase"}, {"value", phase_}});
  if (run_id_ != 0) status["metadata"].push_back({{"key", "run_id"}, {"value", std::to_string(run_id_)}});
  for (const auto& [key, value] : values)
    status["metadata"].push_back({{"key", key}, {"value", core::formatDouble(value)}});
  for (Json& t : teams) status["metadata"].push_back(std::move(t));
  const core::Vec2 corner = scenario_.protected_area.center + core::Vec2(0.0, -scenario_.protected_area.radius - 3.0);
  status["texts"].push_back(text(corner, 2.0,
                                 "step " + std::to_string(state.step) + ", t = " + number(state.time) + " s, " +
                                     phase_ + "  E_ao " + number(now_.e_ao) + "  E_do " + number(now_.e_do) +
                                     "  R_dd " + number(now_.r_dd) + "  R_ad " + number(now_.r_ad),
                                 12.0, colour(1, 1, 1, 1)));
  // The JSON of {"deletions": [], "entities": [static..., agents, trails, goals, groups, status]}, written
  // directly: parsing and copying the static part each time was most of a scene's cost.
  const std::string stamp_text = stamp.dump();
  std::string out = R"({"deletions":[],"entities":[)";
  for (const std::string& rest : static_entities_after_timestamp_)
    out.append(R"({"timestamp":)").append(stamp_text).append(",").append(rest).append(",");
  for (const Json* e : {&agents, &trails, &goals, &groups, &status}) out += e->dump() + ",";
  out.back() = ']';
  return out + "}";
}

}  // namespace herding::logger
