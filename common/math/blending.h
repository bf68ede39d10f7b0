#pragma once
// The C^1 blending function sigma of Eq. (blendFun).

namespace herding::core {

// A blending triplet delta_sigma = (delta^m, delta_bar, delta^u).
struct Triplet {
  double lower = 0.0;  // delta^m: the minimum allowed distance
  double bar = 0.0;    // delta_bar: sigma is 1 up to here
  double upper = 0.0;  // delta^u: sigma is 0 from here on
};

// True when lower <= bar < upper and all are finite.
bool isValidTriplet(const Triplet& t);

struct CubicCoefficients {
  double a, b, c, d;
};

// Coefficients A, B, C, D of Eq. (blendFun) for the cubic on [delta_bar, delta^u].
CubicCoefficients blendCoefficients(const Triplet& t);

// Eq. (blendFun). Below delta^m the paper leaves sigma undefined; it is 1 there (docs/paper.md E9).
double blend(double delta, const Triplet& t);

}  // namespace herding::core
