#pragma once
// Angle wrapping used by the field-angle construction.

namespace herding::core {

// Wraps an angle into [0, 2*pi) (docs/paper.md E5: angle differences live in [0, 2*pi)).
double wrapTwoPi(double angle);

// Wraps an angle into [-pi, pi).
double wrapPi(double angle);

}  // namespace herding::core
