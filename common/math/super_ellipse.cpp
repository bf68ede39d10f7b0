#include "common/math/super_ellipse.h"

#include <cmath>
#include <limits>

namespace herding::core {

SuperEllipse makeSuperEllipse(const Rectangle& rect, double n) {
  const double scale = std::pow(2.0, 1.0 / (2.0 * n));
  SuperEllipse s;
  s.center = rect.center;
  s.a = 0.5 * rect.width * scale;
  s.b = 0.5 * rect.height * scale;
  s.n = n;
  s.a_2n = std::pow(s.a, 2.0 * n);
  s.b_2n = std::pow(s.b, 2.0 * n);
  return s;
}

// docs/paper.md G3 (the xi^m expression of Eq. (superQuadCont2) for any margin).
double inflationLevel(const Rectangle& rect, double margin, double n) {
  const double gx = (rect.width + 2.0 * margin) / rect.width;
  const double gy = (rect.height + 2.0 * margin) / rect.height;
  return 0.5 * (std::pow(gx, 2.0 * n) + std::pow(gy, 2.0 * n)) - 1.0;
}

// Eq. (superQuadCont2): n = 1 / (1 - exp(-xi^m(n))).
double solveExponent(const Rectangle& rect, double inflation_margin) {
  double n = 1.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double next = 1.0 / (1.0 - std::exp(-inflationLevel(rect, inflation_margin, n)));
    if (!std::isfinite(next)) break;
    if (std::abs(next - n) < 1e-13) return next;
    n = next;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Eq. (superEllDist1).
double superEllipticDistance(const SuperEllipse& s, const Vec2& r) {
  const double two_n = 2.0 * s.n;
  return std::pow(std::abs((r.x() - s.center.x()) / s.a), two_n) +
         std::pow(std::abs((r.y() - s.center.y()) / s.b), two_n) - 1.0;
}

Vec2 levelSetHalfExtent(const SuperEllipse& s, double level) {
  const double scale = std::pow(1.0 + level, 1.0 / (2.0 * s.n));
  return {s.a * scale, s.b * scale};
}

Vec2 levelSetBoundaryPoint(const SuperEllipse& s, double level, double t) {
  const Vec2 reach = levelSetHalfExtent(s, level);
  const double c = std::cos(t);
  const double sn = std::sin(t);
  const double inv = 1.0 / s.n;
  return s.center + Vec2(reach.x() * std::copysign(std::pow(std::abs(c), inv), c),
                         reach.y() * std::copysign(std::pow(std::abs(sn), inv), sn));
}

// Eq. (contour_tangent_slope) with docs/paper.md E5 (orientation) and E8 (|C|, |S| powers).
double tangentAngle(const SuperEllipse& s, double beta) {
  const double c = std::cos(beta);
  const double sn = std::sin(beta);
  const double power = 2.0 * s.n - 2.0;
  const double gx = c * std::pow(std::abs(c), power) / s.a_2n;
  const double gy = sn * std::pow(std::abs(sn), power) / s.b_2n;
  return std::atan2(gx, -gy);
}

}  // namespace herding::core
