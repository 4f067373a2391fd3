// One-dimensional maximisation, written once for both searches of the fit: bracketing by
// doubling steps and golden-section refinement. Used on log gamma (the closed-form inner fit,
// free) and on log lengthscale (the outer fit, one data pass per probe, under a Budget).
#pragma once

#include <algorithm>
#include <cmath>

namespace commap::estimation {

// a < b < c, fb = f(b) the best value seen in [a, c] (so a maximum lies inside, if f is unimodal).
struct Bracket {
  double a = 0.0, b = 0.0, c = 0.0, fb = 0.0;
};

// f(t, ft) evaluates f at t into ft and returns true, or returns false if it may not (the
// budget is spent); the searches then stop and return false, leaving the best point in b.

// Golden-section refinement: each probe goes the golden fraction (3 - sqrt 5) / 2 into the
// larger of [a, b] and [b, c], which shrinks the bracket by a constant factor per probe
// (0.618 once the points are in golden ratio), until c - a <= tol.
template <class F>
bool golden_section_max(F&& f, Bracket& br, double tol) {
  const double r = 0.5 * (3.0 - std::sqrt(5.0));
  while (br.c - br.a > tol) {
    const bool left = (br.b - br.a) > (br.c - br.b);
    const double t = left ? br.b - r * (br.b - br.a) : br.b + r * (br.c - br.b);
    double ft = 0.0;
    if (!f(t, ft)) return false;
    if (ft > br.fb) {
      if (left) { br.c = br.b; } else { br.a = br.b; }
      br.b = t;
      br.fb = ft;
    } else {
      if (left) { br.a = t; } else { br.c = t; }
    }
  }
  return true;
}

// A bracket around a maximum near x0 (f0 = f(x0)) within [lo, hi]: one step up; if that does
// not improve, one step down; the improving direction is followed with doubling steps until f
// falls (or the range ends). Without improvement either way the bracket is x0 -+ step.
template <class F>
bool bracket_max(F&& f, double x0, double f0, double step, double lo, double hi, Bracket& br) {
  double fu = 0.0, fd = 0.0, fn = 0.0;
  if (!f(x0 + step, fu)) return false;
  if (fu > f0) {
    br = {x0, x0 + step, 0.0, fu};
    for (;;) {
      const double nx = std::min(br.b + 2.0 * step, hi);
      if (nx <= br.b) { br.c = br.b; return true; }
      if (!f(nx, fn)) return false;
      if (fn <= br.fb) { br.c = nx; return true; }
      br.a = br.b; br.b = nx; br.fb = fn; step *= 2.0;
    }
  }
  if (!f(x0 - step, fd)) return false;
  if (!(fd > f0)) {
    br = {x0 - step, x0, x0 + step, f0};
    return true;
  }
  br = {0.0, x0 - step, x0, fd};
  for (;;) {
    const double nx = std::max(br.b - 2.0 * step, lo);
    if (nx >= br.b) { br.a = br.b; return true; }
    if (!f(nx, fn)) return false;
    if (fn <= br.fb) { br.a = nx; return true; }
    br.c = br.b; br.b = nx; br.fb = fn; step *= 2.0;
  }
}

}  // namespace commap::estimation
