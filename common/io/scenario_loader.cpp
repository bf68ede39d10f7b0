#include "common/io/scenario_loader.h"
#include "common/herding/scenario_checks.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace herding::core {

ScenarioError::ScenarioError(std::vector<std::string> messages)
    : std::runtime_error(messages.empty() ? std::string("invalid scenario") : messages.front()),
      messages_(std::move(messages)) {}

std::string commaSeparated(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ", ") + item;
  return text;
}

std::string formatDouble(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Walks the YAML tree, collecting every error with its line, and remembering each key's line so
// that validation messages can point at it.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  void error(int line, const std::string& message) {
    errors_.push_back(origin_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message);
  }
  static int lineOf(const YAML::Node& node) { return node.Mark().line + 1; }
  int lineOfKey(const std::string& key) const {
    // The key itself, else its nearest recorded parent ("obstacles[2].size" -> "obstacles[2]").
    std::string k = key;
    while (!k.empty()) {
      const auto it = lines_.find(k);
      if (it != lines_.end()) return it->second;
      const std::size_t cut = k.find_last_of(".[");
      if (cut == std::string::npos) break;
      k.resize(cut);
    }
    return 0;
  }
  const std::vector<std::string>& errors() const { return errors_; }

  // Checks that `node` is a map with only `allowed` keys; suggests the nearest for a typo.
  bool map(const YAML::Node& node, const std::string& path, const std::set<std::string>& allowed) {
    if (!node.IsMap()) {
      error(lineOf(node), path + " must be a mapping");
      return false;
    }
    for (const auto& item : node) {
      const std::string key = item.first.Scalar();
      if (allowed.count(key)) continue;
      std::string best;
      std::size_t best_distance = 3;
      for (const std::string& candidate : allowed) {
        const std::size_t d = editDistance(key, candidate);
        if (d < best_distance) {
          best_distance = d;
          best = candidate;
        }
      }
      const std::string full = path.empty() ? key : path + "." + key;
      error(lineOf(item.first),
            "unknown key " + full +
                (best.empty() ? std::string() : " (did you mean " + (path.empty() ? best : path + "." + best) + "?)"));
    }
    return true;
  }

  // The child `key` of a map, recording its line; an error if required and absent.
  YAML::Node child(const YAML::Node& parent, const std::string& key, const std::string& path, bool required) {
    const std::string full = path.empty() ? key : path + "." + key;
    if (parent.IsMap()) {
      const YAML::Node value = parent[key];
      if (value.IsDefined() && !value.IsNull()) {
        lines_[full] = lineOf(value);
        return value;
      }
    }
    if (required) error(parent.IsDefined() ? lineOf(parent) : 0, "missing key " + full);
    return YAML::Node(YAML::NodeType::Undefined);
  }

  bool number(const YAML::Node& node, const std::string& path, double& out) {
    if (!node.IsScalar()) {
      error(lineOf(node), path + " must be a number");
      return false;
    }
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      error(lineOf(node), path + " (" + node.Scalar() + ") must be a number");
      return false;
    }
    if (!std::isfinite(value)) {
      error(lineOf(node), path + " (" + node.Scalar() + ") must be a finite number");
      return false;
    }
    out = value;
    return true;
  }

  void number(const YAML::Node& parent, const std::string& key, const std::string& path, double& out,
              bool required = true) {
    const YAML::Node value = child(parent, key, path, required);
    if (value.IsDefined()) number(value, path.empty() ? key : path + "." + key, out);
  }

  bool numbers(const YAML::Node& node, const std::string& path, std::size_t count, double* out) {
    if (!node.IsSequence() || node.size() != count) {
      error(lineOf(node), path + " must be a list of " + std::to_string(count) + " numbers");
      return false;
    }
    bool ok = true;
    for (std::size_t i = 0; i < count; ++i) ok &= number(node[i], path, out[i]);
    return ok;
  }

  void vec2(const YAML::Node& parent, const std::string& key, const std::string& path, Vec2& out,
            bool required = true) {
    const YAML::Node value = child(parent, key, path, required);
    double xy[2] = {0.0, 0.0};
    if (value.IsDefined() && numbers(value, path.empty() ? key : path + "." + key, 2, xy)) {
      out = {xy[0], xy[1]};
    }
  }

  void circle(const YAML::Node& root, const std::string& key, Circle& out) {
    const YAML::Node node = child(root, key, "", true);
    if (!node.IsDefined() || !map(node, key, {"center", "radius"})) return;
    vec2(node, "center", key, out.center);
    number(node, "radius", key, out.radius);
  }

 private:
  std::string origin_;
  std::vector<std::string> errors_;
  std::map<std::string, int> lines_;
};

void readHerding(Reader& reader, const YAML::Node& root, HerdingParams& h) {
  const YAML::Node node = reader.child(root, "herding", "", false);
  if (!node.IsDefined()) return;
  const std::string p = "herding";
  if (!reader.map(node, p,
                  {"approach", "spread_deg", "formation_radius", "safe_margin", "transition_time", "trap_eps", "k_d2",
                   "psi_prime_rate_max", "deadlock_eps", "attacker_defender_triplet", "defender_defender_triplet",
                   "formation_obstacle_margins", "defender_obstacle_margins", "attacker_obstacle_margins"})) {
    return;
  }
  const YAML::Node approach = reader.child(node, "approach", p, false);
  if (approach.IsDefined()) {
    if (approach.IsScalar() && approach.Scalar() == "paper")
      h.approach = Approach::kPaper;
    else if (approach.IsScalar() && approach.Scalar() == "safe")
      h.approach = Approach::kSafe;
    else
      reader.error(Reader::lineOf(approach), "herding.approach (" +
                                                 (approach.IsScalar() ? approach.Scalar() : std::string("?")) +
                                                 ") must be paper or safe");
  }
  reader.number(node, "spread_deg", p, h.spread_deg, false);
  reader.number(node, "formation_radius", p, h.formation_radius, false);
  reader.number(node, "safe_margin", p, h.safe_margin, false);
  reader.number(node, "transition_time", p, h.transition_time, false);
  reader.number(node, "trap_eps", p, h.trap_eps, false);
  reader.number(node, "k_d2", p, h.k_d2, false);
  reader.number(node, "psi_prime_rate_max", p, h.psi_prime_rate_max, false);
  reader.number(node, "deadlock_eps", p, h.deadlock_eps, false);
  const auto triplet = [&](const std::string& key, Triplet& t) {
    const YAML::Node value = reader.child(node, key, p, false);
    double v[3];
    if (value.IsDefined() && reader.numbers(value, p + "." + key, 3, v)) t = {v[0], v[1], v[2]};
  };
  const auto pair = [&](const std::string& key, double& bar, double& upper) {
    const YAML::Node value = reader.child(node, key, p, false);
    double v[2];
    if (value.IsDefined() && reader.numbers(value, p + "." + key, 2, v)) {
      bar = v[0];
      upper = v[1];
    }
  };
  triplet("attacker_defender_triplet", h.attacker_defender);
  triplet("defender_defender_triplet", h.defender_defender);
  triplet("defender_obstacle_margins", h.defender_obstacle);
  pair("formation_obstacle_margins", h.formation_obstacle_bar_extra, h.formation_obstacle_upper_extra);
  pair("attacker_obstacle_margins", h.attacker_obstacle_bar_extra, h.attacker_obstacle_upper_extra);
}

void readObstacles(Reader& reader, const YAML::Node& root, std::vector<Rectangle>& out) {
  const YAML::Node obstacles = reader.child(root, "obstacles", "", false);
  if (obstacles.IsDefined()) {
    if (!obstacles.IsSequence()) {
      reader.error(Reader::lineOf(obstacles), "obstacles must be a list");
    } else {
      for (std::size_t k = 0; k < obstacles.size(); ++k) {
        const std::string p = "obstacles[" + std::to_string(k) + "]";
        const YAML::Node o = obstacles[k];
        Rectangle rect;
        if (!reader.map(o, p, {"center", "size"})) continue;
        reader.child(o, "center", p, false);  // records the obstacle's line
        reader.vec2(o, "center", p, rect.center);
        Vec2 size{0.0, 0.0};
        reader.vec2(o, "size", p, size);
        rect.width = size.x();
        rect.height = size.y();
        out.push_back(rect);
      }
    }
  }
}

void readAttacker(Reader& reader, const YAML::Node& node, const std::string& p, bool with_id, AttackerSpec& a) {
  if (!reader.map(node, p,
                  with_id ? std::set<std::string>{"id", "position", "radius", "max_speed", "sensing_radius"}
                          : std::set<std::string>{"position", "radius", "max_speed", "sensing_radius"})) {
    return;
  }
  if (with_id) {
    const YAML::Node id = reader.child(node, "id", p, false);
    if (id.IsDefined()) {
      if (id.IsScalar())
        a.id = id.Scalar();
      else
        reader.error(Reader::lineOf(id), p + ".id must be a string");
    }
  }
  reader.child(node, "position", p, false);  // records the entry's line
  reader.vec2(node, "position", p, a.position);
  reader.number(node, "radius", p, a.radius);
  reader.number(node, "max_speed", p, a.max_speed);
  reader.number(node, "sensing_radius", p, a.sensing_radius);
}

// `attacker:` (one attacker, id "attacker", today's files) or `attackers:` (a list), exactly one.
void readAttackers(Reader& reader, const YAML::Node& root, Scenario& s) {
  const YAML::Node attacker = reader.child(root, "attacker", "", false);
  const YAML::Node attackers = reader.child(root, "attackers", "", false);
  if (attacker.IsDefined() && attackers.IsDefined()) {
    reader.error(Reader::lineOf(attackers),
                 "attackers: and attacker: are both given; a scenario has exactly one of them");
  } else if (attacker.IsDefined()) {
    readAttacker(reader, attacker, "attacker", false, s.attackers.front());
  } else if (attackers.IsDefined()) {
    if (!attackers.IsSequence() || attackers.size() == 0) {
      reader.error(Reader::lineOf(attackers), "attackers must be a non-empty list of attackers");
    } else {
      s.attackers.assign(attackers.size(), AttackerSpec{});
      for (std::size_t i = 0; i < attackers.size(); ++i) {
        s.attackers[i].id = listedAttackerId(static_cast<int>(i));
        readAttacker(reader, attackers[i], "attackers[" + std::to_string(i) + "]", true, s.attackers[i]);
      }
    }
  } else {
    reader.error(Reader::lineOf(root), "missing key attacker (or attackers, a list)");
  }
}

void readDefenders(Reader& reader, const YAML::Node& root, DefenderTeamSpec& out) {
  const YAML::Node defenders = reader.child(root, "defenders", "", true);
  if (defenders.IsDefined() &&
      reader.map(defenders, "defenders", {"radius", "max_speed", "sensing_radius", "positions"})) {
    reader.number(defenders, "radius", "defenders", out.radius);
    reader.number(defenders, "max_speed", "defenders", out.max_speed);
    reader.number(defenders, "sensing_radius", "defenders", out.sensing_radius);
    const YAML::Node positions = reader.child(defenders, "positions", "defenders", true);
    if (positions.IsDefined()) {
      if (!positions.IsSequence()) {
        reader.error(Reader::lineOf(positions), "defenders.positions must be a list of [x, y]");
      } else {
        for (std::size_t j = 0; j < positions.size(); ++j) {
          double xy[2];
          if (reader.numbers(positions[j], "defenders.positions[" + std::to_string(j) + "]", 2, xy)) {
            out.positions.emplace_back(xy[0], xy[1]);
          }
        }
      }
    }
  }
}

const char* modelName(DynamicsModel model) {
  switch (model) {
    case DynamicsModel::kUnicycle: return "unicycle";
    case DynamicsModel::kDoubleIntegrator: return "double_integrator";
    case DynamicsModel::kSingleIntegrator: break;
  }
  return "single_integrator";
}

// `dynamics.<kind>`: a model and the keys of that model only.
void readKindDynamics(Reader& reader, const YAML::Node& parent, const std::string& kind, DynamicsSpec& d) {
  const std::string p = "dynamics." + kind;
  const YAML::Node node = reader.child(parent, kind, "dynamics", false);
  if (!node.IsDefined() ||
      !reader.map(node, p, {"model", "max_turn_rate", "offset", "initial_heading", "max_acceleration"})) {
    return;
  }
  const YAML::Node model = reader.child(node, "model", p, true);
  if (!model.IsDefined()) return;
  const std::string name = model.IsScalar() ? model.Scalar() : std::string("?");
  if (name == "single_integrator")
    d.model = DynamicsModel::kSingleIntegrator;
  else if (name == "unicycle")
    d.model = DynamicsModel::kUnicycle;
  else if (name == "double_integrator")
    d.model = DynamicsModel::kDoubleIntegrator;
  else {
    reader.error(Reader::lineOf(model),
                 p + ".model (" + name + ") must be single_integrator, unicycle or double_integrator");
    return;
  }
  const auto key = [&](const std::string& k, DynamicsModel of, double& out) {
    const YAML::Node value = reader.child(node, k, p, false);
    if (!value.IsDefined()) return;
    if (d.model != of) {
      reader.error(Reader::lineOf(value),
                   p + "." + k + " is a key of the " + modelName(of) + " model, not of " + modelName(d.model));
      return;
    }
    reader.number(value, p + "." + k, out);
  };
  key("max_turn_rate", DynamicsModel::kUnicycle, d.max_turn_rate);
  key("offset", DynamicsModel::kUnicycle, d.offset);
  key("initial_heading", DynamicsModel::kUnicycle, d.initial_heading);
  key("max_acceleration", DynamicsModel::kDoubleIntegrator, d.max_acceleration);
}

void readDynamics(Reader& reader, const YAML::Node& root, Scenario& s) {
  const YAML::Node node = reader.child(root, "dynamics", "", false);
  if (!node.IsDefined() || !reader.map(node, "dynamics", {"defenders", "attackers"})) return;
  readKindDynamics(reader, node, "defenders", s.defender_dynamics);
  readKindDynamics(reader, node, "attackers", s.attacker_dynamics);
}

void readSensing(Reader& reader, const YAML::Node& root, SensingSpec& out) {
  const YAML::Node node = reader.child(root, "sensing", "", false);
  if (!node.IsDefined() || !reader.map(node, "sensing", {"position_sigma", "delay_steps", "state_loss", "seed"})) {
    return;
  }
  reader.number(node, "position_sigma", "sensing", out.position_sigma, false);
  reader.number(node, "state_loss", "sensing", out.state_loss, false);
  const auto whole = [&](const std::string& key, std::uint64_t max, std::uint64_t& value) {
    const YAML::Node v = reader.child(node, key, "sensing", false);
    if (!v.IsDefined()) return false;
    const std::string text = v.IsScalar() ? v.Scalar() : std::string("?");
    std::uint64_t parsed = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), parsed);
    if (ec != std::errc() || end != text.data() + text.size() || parsed > max) {
      reader.error(Reader::lineOf(v),
                   "sensing." + key + " (" + text + ") must be a whole number from 0 to " + std::to_string(max));
      return false;
    }
    value = parsed;
    return true;
  };
  std::uint64_t delay = 0;
  if (whole("delay_steps", 100000, delay)) out.delay_steps = static_cast<int>(delay);
  whole("seed", std::numeric_limits<std::uint64_t>::max(), out.seed);
}

}  // namespace

Scenario parseScenario(const std::string& yaml_text, const std::string& origin) {
  Reader reader(origin);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError({origin + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg});
  }
  if (!root.IsMap()) throw ScenarioError({origin + ": a scenario must be a YAML mapping"});

  Scenario s;
  reader.map(root, "",
             {"name", "dt", "duration", "protected_area", "safe_area", "obstacles", "attacker", "attackers",
              "defenders", "herding", "dynamics", "sensing"});
  const YAML::Node name = reader.child(root, "name", "", true);
  if (name.IsDefined()) {
    if (name.IsScalar())
      s.name = name.Scalar();
    else
      reader.error(Reader::lineOf(name), "name must be a string");
  }
  reader.number(root, "dt", "", s.dt);
  reader.number(root, "duration", "", s.duration);
  reader.circle(root, "protected_area", s.protected_area);
  reader.circle(root, "safe_area", s.safe_area);

  readObstacles(reader, root, s.obstacles);
  readAttackers(reader, root, s);
  readDefenders(reader, root, s.defenders);
  readHerding(reader, root, s.herding);
  readDynamics(reader, root, s);
  readSensing(reader, root, s.sensing);

  if (!reader.errors().empty()) throw ScenarioError(reader.errors());
  std::vector<std::string> messages;
  for (const Violation& v : validateScenario(s)) {
    const int line = reader.lineOfKey(v.key);
    messages.push_back(origin + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + v.message);
  }
  if (!messages.empty()) throw ScenarioError(messages);
  return s;
}

Scenario loadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError({path + ": cannot open the scenario file"});
  std::ostringstream text;
  text << in.rdbuf();
  return parseScenario(text.str(), path);
}

bool loadScenarioOrReport(const std::string& path, Scenario& out, std::ostream& errors) {
  try {
    out = loadScenarioFile(path);
    return true;
  } catch (const ScenarioError& e) {
    for (const std::string& m : e.messages()) errors << m << "\n";
    return false;
  }
}

std::string toYaml(const Scenario& s) {
  const auto v2 = [](const Vec2& v) { return "[" + formatDouble(v.x()) + ", " + formatDouble(v.y()) + "]"; };
  const auto t3 = [](const Triplet& t) {
    return "[" + formatDouble(t.lower) + ", " + formatDouble(t.bar) + ", " + formatDouble(t.upper) + "]";
  };
  const auto circle = [&](const Circle& c) {
    return "{center: " + v2(c.center) + ", radius: " + formatDouble(c.radius) + "}";
  };
  std::ostringstream o;
  // The name is quoted as a YAML double-quoted scalar so that any text survives.
  std::string quoted;
  for (char c : s.name) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  o << "name: \"" << quoted << "\"\n";
  o << "dt: " << formatDouble(s.dt) << "\n";
  o << "duration: " << formatDouble(s.duration) << "\n";
  o << "protected_area: " << circle(s.protected_area) << "\n";
  o << "safe_area: " << circle(s.safe_area) << "\n";
  o << "obstacles:" << (s.obstacles.empty() ? " []" : "") << "\n";
  for (const Rectangle& r : s.obstacles) {
    o << "  - {center: " << v2(r.center) << ", size: [" << formatDouble(r.width) << ", " << formatDouble(r.height)
      << "]}\n";
  }
  const auto attacker = [&](const AttackerSpec& a) {
    return "position: " + v2(a.position) + ", radius: " + formatDouble(a.radius) +
           ", max_speed: " + formatDouble(a.max_speed) + ", sensing_radius: " + formatDouble(a.sensing_radius);
  };
  if (!s.listsAttackers()) {
    o << "attacker: {" << attacker(s.attackers.front()) << "}\n";
  } else {
    o << "attackers:\n";
    for (const AttackerSpec& a : s.attackers) o << "  - {id: \"" << a.id << "\", " << attacker(a) << "}\n";
  }
  o << "defenders:\n  radius: " << formatDouble(s.defenders.radius)
    << "\n  max_speed: " << formatDouble(s.defenders.max_speed)
    << "\n  sensing_radius: " << formatDouble(s.defenders.sensing_radius) << "\n  positions: [";
  for (std::size_t j = 0; j < s.defenders.positions.size(); ++j) {
    o << (j ? ", " : "") << v2(s.defenders.positions[j]);
  }
  o << "]\n";
  const HerdingParams& h = s.herding;
  o << "herding:\n"
    << "  approach: " << (h.approach == Approach::kSafe ? "safe" : "paper") << "\n"
    << "  spread_deg: " << formatDouble(h.spread_deg) << "\n"
    << "  formation_radius: " << formatDouble(h.formation_radius) << "\n"
    << "  safe_margin: " << formatDouble(h.safe_margin) << "\n"
    << "  transition_time: " << formatDouble(h.transition_time) << "\n"
    << "  trap_eps: " << formatDouble(h.trap_eps) << "\n"
    << "  k_d2: " << formatDouble(h.k_d2) << "\n"
    << "  psi_prime_rate_max: " << formatDouble(h.psi_prime_rate_max) << "\n"
    << "  deadlock_eps: " << formatDouble(h.deadlock_eps) << "\n"
    << "  attacker_defender_triplet: " << t3(h.attacker_defender) << "\n"
    << "  defender_defender_triplet: " << t3(h.defender_defender) << "\n"
    << "  formation_obstacle_margins: [" << formatDouble(h.formation_obstacle_bar_extra) << ", "
    << formatDouble(h.formation_obstacle_upper_extra) << "]\n"
    << "  defender_obstacle_margins: " << t3(h.defender_obstacle) << "\n"
    << "  attacker_obstacle_margins: [" << formatDouble(h.attacker_obstacle_bar_extra) << ", "
    << formatDouble(h.attacker_obstacle_upper_extra) << "]\n";
  // Written only when not the paper's ideal agents, so that those scenarios keep their bytes.
  if (s.hasDynamics()) {
    o << "dynamics:\n";
    const auto kind = [&](const char* name, const DynamicsSpec& d) {
      o << "  " << name << ": {model: " << modelName(d.model);
      if (d.model == DynamicsModel::kUnicycle) {
        o << ", max_turn_rate: " << formatDouble(d.max_turn_rate) << ", offset: " << formatDouble(d.offset)
          << ", initial_heading: " << formatDouble(d.initial_heading);
      } else if (d.model == DynamicsModel::kDoubleIntegrator) {
        o << ", max_acceleration: " << formatDouble(d.max_acceleration);
      }
      o << "}\n";
    };
    kind("defenders", s.defender_dynamics);
    kind("attackers", s.attacker_dynamics);
  }
  if (!s.sensing.ideal()) {
    o << "sensing: {position_sigma: " << formatDouble(s.sensing.position_sigma)
      << ", delay_steps: " << s.sensing.delay_steps << ", state_loss: " << formatDouble(s.sensing.state_loss)
      << ", seed: " << s.sensing.seed << "}\n";
  }
  return o.str();
}

}  // namespace herding::core
