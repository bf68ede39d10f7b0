#include "common/math/angles.h"

#include <cmath>

#include "common/math/types.h"

namespace herding::core {

double wrapTwoPi(double angle) {
  double wrapped = std::fmod(angle, 2.0 * kPi);
  if (wrapped < 0.0) wrapped += 2.0 * kPi;
  // fmod can return exactly 2*pi after the correction for tiny negative inputs.
  return wrapped >= 2.0 * kPi ? 0.0 : wrapped;
}

double wrapPi(double angle) { return wrapTwoPi(angle + kPi) - kPi; }

}  // namespace herding::core
