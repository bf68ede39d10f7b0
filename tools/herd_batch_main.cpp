// herd_batch: K random feasible scenarios from a seed, run with the embedded simulator on J
// threads; one table of how often the method works. The same seed gives the same table.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

#include "common/io/random_scenario.h"
#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/math/split_mix.h"
#include "common/sim/embedded_simulator.h"

namespace {

using namespace herding::core;

struct Row {
  int index = 0;
  int defenders = 0;
  int obstacles = 0;
  RunSummary summary;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

struct BatchOptions {
  int count = 100;
  std::uint64_t seed = 1;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string out_dir;
  std::string approach = "paper";
  int attackers = 1;
  std::string dynamics = "single_integrator";  // of the defenders: MODEL[:BOUND]
  DynamicsSpec defender_dynamics;
  SensingSpec sensing;
};

// --dynamics MODEL[:BOUND]: unicycle:OMEGA_MAX (rad/s), double_integrator:A_MAX (m/s^2), or
// single_integrator. Empty when it parses, else what is wrong.
std::string parseDynamics(const std::string& text, DynamicsSpec& out) {
  const std::size_t colon = text.find(':');
  const std::string model = text.substr(0, colon);
  const std::string bound = colon == std::string::npos ? "" : text.substr(colon + 1);
  out = DynamicsSpec{};
  if (model == "single_integrator") {
    return bound.empty() ? "" : "single_integrator takes no bound";
  }
  if (model != "unicycle" && model != "double_integrator") {
    return "the model must be single_integrator, unicycle[:OMEGA_MAX] or double_integrator[:A_MAX]";
  }
  out.model = model == "unicycle" ? DynamicsModel::kUnicycle : DynamicsModel::kDoubleIntegrator;
  if (bound.empty()) return "";
  double value = 0.0;
  try {
    std::size_t used = 0;
    value = std::stod(bound, &used);
    if (used != bound.size()) throw std::invalid_argument(bound);
  } catch (const std::exception&) {
    return "the bound (" + bound + ") must be a number";
  }
  if (!(value > 0.0) || !std::isfinite(value)) return "the bound (" + bound + ") must be positive";
  (out.model == DynamicsModel::kUnicycle ? out.max_turn_rate : out.max_acceleration) = value;
  return "";
}

// Scenario `index` of the batch: the seed's random layout, with the batch's approach, the
// defenders' dynamics and the sensing (its draws seeded by the batch's seed and the index).
Scenario batchScenario(const BatchOptions& o, int index) {
  Scenario s = randomScenario(o.seed, index, o.attackers);
  s.herding.approach = o.approach == "safe" ? Approach::kSafe : Approach::kPaper;
  s.defender_dynamics = o.defender_dynamics;
  s.sensing = o.sensing;
  s.sensing.seed = splitMix64(o.seed ^ splitMix64(static_cast<std::uint64_t>(index)));
  return s;
}

// "unicycle 2 rad/s, noise 0.1 m, delay 5 steps" for the table's title; empty for ideal agents.
std::string conditions(const BatchOptions& o) {
  std::string text;
  const auto add = [&](const std::string& item) { text += (text.empty() ? "" : ", ") + item; };
  const DynamicsSpec& d = o.defender_dynamics;
  if (d.model == DynamicsModel::kUnicycle) add("unicycle defenders " + formatDouble(d.max_turn_rate) + " rad/s");
  if (d.model == DynamicsModel::kDoubleIntegrator)
    add("double-integrator defenders " + formatDouble(d.max_acceleration) + " m/s^2");
  if (o.sensing.position_sigma > 0.0) add("noise " + formatDouble(o.sensing.position_sigma) + " m");
  if (o.sensing.delay_steps > 0) add("delay " + std::to_string(o.sensing.delay_steps) + " steps");
  if (o.sensing.state_loss > 0.0) add("state loss " + formatDouble(o.sensing.state_loss));
  return text;
}

// Every scenario of the batch, run on o.jobs threads; a progress bar on a terminal.
std::vector<Row> runBatch(const BatchOptions& o) {
  std::vector<Row> rows(static_cast<std::size_t>(o.count));
  std::atomic<int> next{0}, done{0};
  const bool progress = isatty(STDERR_FILENO) != 0;
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(o.jobs));
  for (int w = 0; w < o.jobs; ++w) {
    workers.emplace_back([&] {
      for (int i = next++; i < o.count; i = next++) {
        const Scenario s = batchScenario(o, i);
        EmbeddedSimulator sim(s);
        sim.run(s.stepCount());
        rows[static_cast<std::size_t>(i)] = {i, s.defenderCount(), static_cast<int>(s.obstacles.size()), sim.summary()};
        ++done;
      }
    });
  }
  while (progress && done < o.count) {
    const int d = done;
    std::fprintf(stderr, "\r[%-40.*s] %d/%d", 40 * d / o.count, "########################################", d, o.count);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (std::thread& t : workers) t.join();
  if (progress) std::fprintf(stderr, "\r%60s\r", "");
  return rows;
}

// How many runs of the batch had each outcome.
struct Tally {
  int success = 0, breach = 0, herded = 0, e_ao = 0, e_do = 0, r_dd = 0, r_ad = 0, speed = 0;
  int attackers_herded = 0, attackers_breached = 0;
  std::vector<double> t_safe;
};

Tally tally(const std::vector<Row>& rows) {
  Tally t;
  for (const Row& r : rows) {
    const RunSummary& s = r.summary;
    t.success += s.success;
    t.breach += s.breached;
    t.herded += s.herded;
    t.e_ao += s.max_ratio.e_ao >= 1.0;
    t.e_do += s.max_ratio.e_do >= 1.0;
    t.r_dd += s.max_ratio.r_dd >= 1.0;
    t.r_ad += s.max_ratio.r_ad >= 1.0;
    t.speed += s.max_defender_speed_ratio > 1.0;
    if (s.t_safe) t.t_safe.push_back(*s.t_safe);
    for (const AttackerOutcome& a : s.attackers) {
      t.attackers_herded += a.herded;
      t.attackers_breached += a.breached;
    }
  }
  return t;
}

void printTable(const BatchOptions& o, const Tally& t) {
  const auto pct = [&](int k) { return 100.0 * k / o.count; };
  const std::string extra = conditions(o);
  std::printf("herd_batch: %d scenarios, seed %llu, approach %s%s%s\n", o.count,
              static_cast<unsigned long long>(o.seed), o.approach.c_str(),
              o.attackers > 1 ? (", " + std::to_string(o.attackers) + " attackers").c_str() : "",
              extra.empty() ? "" : (", " + extra).c_str());
  std::printf("%-34s %7s\n", "", "rate");
  std::printf("%-34s %6.1f%%\n", "success (herded, safe, in bounds)", pct(t.success));
  std::printf("%-34s %6.1f%%\n", "herded into S and kept there", pct(t.herded));
  std::printf("%-34s %6.1f%%\n", "breach of P", pct(t.breach));
  std::printf("%-34s %6.1f%%\n", "E_rel^ao >= 1 (attacker-obstacle)", pct(t.e_ao));
  std::printf("%-34s %6.1f%%\n", "E_rel^do >= 1 (defender-obstacle)", pct(t.e_do));
  std::printf("%-34s %6.1f%%\n", "R_rel^dd >= 1 (defender-defender)", pct(t.r_dd));
  std::printf("%-34s %6.1f%%\n", "R_rel^ad >= 1 (attacker-defender)", pct(t.r_ad));
  std::printf("%-34s %6.1f%%\n", "defender speed saturated", pct(t.speed));
  if (o.attackers > 1) {
    const double all = static_cast<double>(o.count) * o.attackers;
    std::printf("%-34s %6.1f%%\n", "attackers herded (of every one)", 100.0 * t.attackers_herded / all);
    std::printf("%-34s %6.1f%%\n", "attackers in P (of every one)", 100.0 * t.attackers_breached / all);
  }
  std::printf("%-34s %7.2f s\n",
              o.attackers > 1 ? "T_s median (last attacker, herded)" : "T_s median (runs that entered S)",
              percentile(t.t_safe, 0.5));
  std::printf("%-34s %7.2f s\n", "T_s p90", percentile(t.t_safe, 0.9));
}

// --out: batch.csv, one line per scenario, and failed_I.yaml for each run that did not succeed.
void writeOutFolder(const BatchOptions& o, const std::vector<Row>& rows) {
  makeDirectories(o.out_dir);
  std::ofstream csv(o.out_dir + "/batch.csv");
  csv << "index,defenders,obstacles,success,herded,breached,t_safe,max_ratio_E_ao,max_ratio_E_do,"
         "max_ratio_R_dd,max_ratio_R_ad,max_defender_speed_ratio,attackers,attackers_herded\n";
  for (const Row& r : rows) {
    const RunSummary& s = r.summary;
    csv << r.index << ',' << r.defenders << ',' << r.obstacles << ',' << s.success << ',' << s.herded << ','
        << s.breached << ',' << (s.t_safe ? formatDouble(*s.t_safe) : "") << ',' << formatDouble(s.max_ratio.e_ao)
        << ',' << formatDouble(s.max_ratio.e_do) << ',' << formatDouble(s.max_ratio.r_dd) << ','
        << formatDouble(s.max_ratio.r_ad) << ',' << formatDouble(s.max_defender_speed_ratio) << ','
        << s.attackers.size() << ','
        << std::count_if(s.attackers.begin(), s.attackers.end(), [](const AttackerOutcome& a) { return a.herded; })
        << '\n';
    if (!s.success) {
      std::ofstream(o.out_dir + "/failed_" + std::to_string(r.index) + ".yaml")
          << "# herd_batch --seed " << o.seed << ", scenario " << r.index << ": " << summaryLine(s) << "\n"
          << toYaml(batchScenario(o, r.index));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "herd_batch: run K random feasible scenarios (seeded) with the embedded simulator "
      "and print success, breach and safety-violation rates. --out keeps one CSV line per "
      "scenario and the failing scenarios as YAML files that herd_sim replays exactly."};
  BatchOptions o;
  app.add_option("--approach", o.approach, "paper (default) or safe: herding.approach of every scenario")
      ->check(CLI::IsMember({"paper", "safe"}));
  app.add_option("--count", o.count, "number of scenarios")->check(CLI::Range(1, 1000000));
  app.add_option("--attackers", o.attackers,
                 "attackers per scenario (default 1); M > 1 gives a1..aM and 3M, 4M or 5M defenders")
      ->check(CLI::Range(1, 20));
  app.add_option("--seed", o.seed, "seed of the batch");
  app.add_option("--jobs", o.jobs, "threads")->check(CLI::Range(1, 256));
  app.add_option("--out", o.out_dir, "folder for batch.csv and the failing scenarios");
  app.add_option("--dynamics", o.dynamics,
                 "the defenders' dynamics: single_integrator (default), unicycle[:OMEGA_MAX rad/s, default 2] or "
                 "double_integrator[:A_MAX m/s^2, default 2]")
      ->check([&o](const std::string& text) { return parseDynamics(text, o.defender_dynamics); });
  app.add_option("--noise", o.sensing.position_sigma, "sensing: Gaussian position noise sigma, m (default 0)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--delay", o.sensing.delay_steps, "sensing: delay of what agents see, steps (default 0)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--state-loss", o.sensing.state_loss,
                 "sensing: probability that a state never reaches an agent (default 0)")
      ->check(CLI::Range(0.0, 0.999));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  parseDynamics(o.dynamics, o.defender_dynamics);
  const std::vector<Row> rows = runBatch(o);
  printTable(o, tally(rows));
  if (!o.out_dir.empty()) writeOutFolder(o, rows);
  return 0;
}
