#pragma once
// Plain value types shared by every part of the herding core.
#include <cmath>

#include <Eigen/Core>

namespace herding::core {

using Vec2 = Eigen::Vector2d;

inline constexpr double kPi = 3.14159265358979323846;

// A disc such as the protected area P or the safe area S.
struct Circle {
  Vec2 center{0.0, 0.0};
  double radius = 0.0;
};

// Axis-aligned rectangular obstacle O_k: |x - x_ok| <= w/2, |y - y_ok| <= h/2.
struct Rectangle {
  Vec2 center{0.0, 0.0};
  double width = 0.0;
  double height = 0.0;
};

inline Vec2 unitFromAngle(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Unit vector along v, or zero where v vanishes (the fields are defined as 0 at their centres).
inline Vec2 unitOrZero(const Vec2& v) {
  const double norm = v.norm();
  return norm > 0.0 ? Vec2(v / norm) : Vec2::Zero();
}

inline bool isFinite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace herding::core
