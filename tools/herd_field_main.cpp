// herd_field: samples the formation field F^f of Eq. (combVectField1) for a scenario.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "common/herding/formation_field.h"
#include "common/herding/herding_model.h"
#include "common/io/scenario_loader.h"

int main(int argc, char** argv) {
  CLI::App app{
      "herd_field: print F^f (Eq. combVectField1, not normalised) and the largest sigma "
      "over the obstacles as CSV `x,y,fx,fy,sigma`.\nReads `x,y` lines on stdin, or "
      "samples a grid with --grid."};
  std::string scenario_path;
  std::vector<double> grid;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file")->required();
  app.add_option("--grid", grid, "XMIN XMAX YMIN YMAX STEP")->expected(5);
  bool outlines = false;
  app.add_flag("--outlines", outlines,
               "print instead CSV `obstacle,x,y`: the boundary of each inflated obstacle O^m "
               "(E = xi^m), for plots");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  using namespace herding::core;
  Scenario scenario;
  if (!loadScenarioOrReport(scenario_path, scenario, std::cerr)) return 2;
  const HerdingModel model = buildHerdingModel(scenario);
  if (outlines) {
    std::printf("obstacle,x,y\n");
    for (std::size_t k = 0; k < model.obstacles.size(); ++k) {
      const ObstacleModel& o = model.obstacles[k];
      for (int i = 0; i <= 360; ++i) {
        const Vec2 p = levelSetBoundaryPoint(o.shape, o.formation_levels.lower, 2.0 * kPi * i / 360.0);
        std::printf("%zu,%.6f,%.6f\n", k, p.x(), p.y());
      }
    }
    return 0;
  }
  const auto emit = [&](double x, double y) {
    const FieldSample s = formationField(model.obstacles, model.safe_area.center, Vec2(x, y));
    std::printf("%s,%s,%s,%s,%s\n", formatDouble(x).c_str(), formatDouble(y).c_str(), formatDouble(s.field.x()).c_str(),
                formatDouble(s.field.y()).c_str(), formatDouble(s.sigma).c_str());
  };
  std::printf("x,y,fx,fy,sigma\n");
  if (!grid.empty()) {
    const double x0 = grid[0], x1 = grid[1], y0 = grid[2], y1 = grid[3], step = grid[4];
    bool finite = true;
    for (double v : grid) finite &= std::isfinite(v);
    if (!finite || !(step > 0.0) || x1 < x0 || y1 < y0 || (x1 - x0) / step * (y1 - y0) / step > 1e8) {
      std::cerr << "--grid needs finite XMIN <= XMAX, YMIN <= YMAX and STEP > 0 (at most 1e8 points)\n";
      return 2;
    }
    const long nx = static_cast<long>(std::floor((x1 - x0) / step + 1e-9));
    const long ny = static_cast<long>(std::floor((y1 - y0) / step + 1e-9));
    for (long iy = 0; iy <= ny; ++iy) {
      for (long ix = 0; ix <= nx; ++ix) emit(x0 + static_cast<double>(ix) * step, y0 + static_cast<double>(iy) * step);
    }
    return 0;
  }
  std::string line;
  long line_number = 0;
  int bad = 0;
  while (std::getline(std::cin, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#' || line.rfind("x,y", 0) == 0) continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream in(line);
    double x, y;
    std::string rest;
    if (!(in >> x >> y) || (in >> rest) || !std::isfinite(x) || !std::isfinite(y)) {
      std::cerr << "stdin:" << line_number << ": expected `x,y` with two finite numbers\n";
      ++bad;
      continue;
    }
    emit(x, y);
  }
  return bad ? 2 : 0;
}
