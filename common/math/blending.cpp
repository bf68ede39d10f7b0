#include "common/math/blending.h"

#include <cmath>

namespace herding::core {

bool isValidTriplet(const Triplet& t) {
  return std::isfinite(t.lower) && std::isfinite(t.bar) && std::isfinite(t.upper) && t.lower <= t.bar &&
         t.bar < t.upper;
}

// Eq. (blendFun): coefficients chosen so that sigma is C^1.
CubicCoefficients blendCoefficients(const Triplet& t) {
  const double u = t.upper;
  const double b = t.bar;
  const double cube = (u - b) * (u - b) * (u - b);
  return {2.0 / cube, -3.0 * (u + b) / cube, 6.0 * u * b / cube, u * u * (u - 3.0 * b) / cube};
}

// Eq. (blendFun), with sigma = 1 below delta^m (docs/paper.md E9).
double blend(double delta, const Triplet& t) {
  if (delta <= t.bar) return 1.0;
  if (delta >= t.upper) return 0.0;
  // The Horner form of A d^3 + B d^2 + C d + D, written in the shifted variable
  // s = (d - bar)/(u - bar) so that it stays exact near the ends: 1 - 3 s^2 + 2 s^3.
  const double s = (delta - t.bar) / (t.upper - t.bar);
  return 1.0 + s * s * (2.0 * s - 3.0);
}

}  // namespace herding::core
