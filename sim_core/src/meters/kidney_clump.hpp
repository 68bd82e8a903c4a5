// The kidney-shaped (stratified ginseng) seed: its analytic shape and its clump of spheres.
//
// Shape (frame: L along x, W along y, T along z; u = x / a, s = 1 - u^2): in plan the ellipse
// a x b whose +y flank is pressed in by a dent at the hilum, Y+(u) = b sqrt(s) - delta g(u / w),
// g(xi) = (1 - xi^2)^2 for |xi| < 1, Y-(u) = b sqrt(s); each section across x is the half-ellipse
// of half-width Y+/- and half-thickness c sqrt(s). The study prints only L x W x T and "kidney-
// shaped"; the dent's depth (kKidneyBayOfWidth W, the chord between the shoulders over the
// dent's bottom) and half-width (kKidneyBayHalfWidth a) are our assumptions. A narrow dent keeps
// the outline inside the seed's L x W ellipse but for its shoulders, as the study's design rules
// (L_max < A, W_max < B) take the seed to be.
//
// Clump: a spine of spheres of radius T/2 along x (the seed's full thickness) and a ring of
// equal spheres inside the outline, each touching it from inside in plan, so that the clump's
// plan footprint is the seed's outline, not its bounding box. One knob t in [0, 1] sets the
// ring's radius and the spine's reach; the fit bisects it for the shape's volume.
#pragma once

#include "sowsim/dem/clump_template.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include <vector>

namespace sowsim::meters::detail {

inline constexpr double kKidneyBayOfWidth = 1.0 / 9.0; // dent depth / W (0.52 mm on the mean seed)
inline constexpr double kKidneyBayHalfWidth = 0.35;    // dent half-width / (L / 2)

struct KidneyOutline {
    double a = 0.0, b = 0.0, c = 0.0; // semi-axes of the undented ellipsoid
    double dent = 0.0;                // delta, the dent's depth below the undented flank at x = 0
    double half_width_u = kKidneyBayHalfWidth;
    double plus(double u) const;  // Y+(u) >= 0
    double minus(double u) const; // Y-(u) >= 0 (the convex flank, as a half-width)
};

// The outline whose bounding box is L x W (its +y extreme at the dent's shoulders).
KidneyOutline kidney_outline(const SeedSize& size);
double kidney_volume_m3(const SeedSize& size);
// The bay the shape shows: the shoulders' chord over the dent's bottom, kKidneyBayOfWidth W.
double kidney_bay_m(const SeedSize& size);

// The clump of `spheres` (>= 6) for knob t, its bounding box iterated to L x W x T and centred on
// the origin; empty when the count is too small for a spine and a ring.
std::vector<dem::ClumpSphere> kidney_clump(const SeedSize& size, int spheres, double t);

} // namespace sowsim::meters::detail
