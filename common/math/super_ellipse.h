#pragma once
// Super-elliptic model of a rectangular obstacle: Eqs. (superEllDist1), (superQuadCont2) and
// (contour_tangent_slope).
#include "common/math/types.h"

namespace herding::core {

// The super-ellipse |dx/a|^(2n) + |dy/b|^(2n) = 1 + E around one rectangle.
struct SuperEllipse {
  Vec2 center{0.0, 0.0};
  double a = 1.0;     // a_ok = (w/2) 2^(1/2n)
  double b = 1.0;     // b_ok = (h/2) 2^(1/2n)
  double n = 1.0;     // n_ok
  double a_2n = 1.0;  // a^(2n), b^(2n): constants of Eq. (contour_tangent_slope)
  double b_2n = 1.0;
};

// Eq. (superEllDist1) with a, b from the rectangle: E = 0 at the rectangle's corners.
SuperEllipse makeSuperEllipse(const Rectangle& rect, double n);

// xi(d) = 0.5 (((w+2d)/w)^(2n) + ((h+2d)/h)^(2n)) - 1: the E value of the rectangle inflated by a
// margin d, measured at its corner (docs/paper.md G3). d = rho_f + R_safe gives xi^m of
// Eq. (superQuadCont2).
double inflationLevel(const Rectangle& rect, double margin, double n);

// n_ok of Eq. (superQuadCont2): the fixed point of n = 1 / (1 - exp(-xi^m(n))), iterated from
// n = 1 (docs/paper.md G3: a contraction, |f'| ~ 0.4). Returns NaN if it does not converge.
double solveExponent(const Rectangle& rect, double inflation_margin);

// Eq. (superEllDist1).
double superEllipticDistance(const SuperEllipse& s, const Vec2& r);

// Half extents of the level set E <= level: |dx| <= a (1+level)^(1/2n), likewise for y.
Vec2 levelSetHalfExtent(const SuperEllipse& s, double level);

// The point of the contour {E = level} at parameter t in [0, 2 pi):
// (a' sgn(C)|C|^(1/n), b' sgn(S)|S|^(1/n)) with a', b' the level set's half extents.
Vec2 levelSetBoundaryPoint(const SuperEllipse& s, double level, double t);

// Eq. (contour_tangent_slope), oriented as docs/paper.md E5: the outward normal
// g = (C|C|^(2n-2)/a^(2n), S|S|^(2n-2)/b^(2n)) rotated by +pi/2, so beta_bar = atan2(g_x, -g_y).
double tangentAngle(const SuperEllipse& s, double beta);

}  // namespace herding::core
