// sowsim::meters — the size of a one-sphere seed (dem_coarse): one rule, named in every result,
// that a device's builder selects for its pockets (MeterGeometry::one_sphere_rule; the level may
// override it through MeterRunSettings::one_sphere_rule). The seed's mass is kept whatever the
// rule (detail::make_seed_templates gives each class the density of its drawn masses over its
// spheres' volumes), so a larger sphere is a lighter material, not a heavier seed.
//
// Why a rule: fidelity.md's dem-coarse seed is the volume-equivalent sphere. A flat maize kernel
// (12.35 x 9.24 x 4.70 mm) has a 7.9 mm volume-equivalent sphere, so in a pocket that one real
// kernel fills edge-on (finger spoon: 13.5 mm along the cup, 13.5 mm deep) two to five such
// spheres fit side by side and on top of each other. The pocket's question is how much of it one
// seed occupies, which the seed's extents answer better than its volume.
#pragma once

#include "sowsim/meters/seed_shapes.hpp"

#include <string>
#include <string_view>

namespace sowsim::meters {

enum class OneSphereRule {
    // d = (6 V / pi)^(1/3), V the seed shape's volume: fidelity.md's dem-coarse seed.
    volume_equivalent,
    // d = (L + W + T) / 3, the arithmetic mean diameter of Mohsenin (Physical Properties of Plant
    // and Animal Materials, 1986, ch. 3): the seed's mean extent, which a pocket sized to the
    // seed's length and width excludes a second seed from.
    arithmetic_mean_diameter,
    // Not one sphere: where a level's seed has 2 or 3 spheres (the job's dem.spheres_per_seed at
    // dem_coarse), equal spheres of diameter T spanning L x W (fit_thickness_clump,
    // seed_shapes.hpp) instead of a clump fitted to the volume, which with so few spheres no
    // larger than T/2 must be made thicker than the seed. A pocket that a flat seed enters
    // edge-on (the finger spoon's 6.3 mm gap between its spoons, sized to the seed's thickness)
    // takes no sphere of the seed's extent, and one sphere of T would leave room for two seeds
    // where one lies; a few spheres of T keep the thickness and the outline.
    thickness_clump,
};

// The sphere counts a thickness_clump is built with (the job's spheres_per_seed); 3 spans both
// L and W, 2 only L.
inline constexpr bool thickness_clump_spheres(int spheres) {
    return spheres == 2 || spheres == 3;
}

const char* to_string(OneSphereRule rule);
// How the rule sizes the sphere, for results ("volume-equivalent sphere" for the default, so
// results of devices that keep it read as before).
std::string describe(OneSphereRule rule);
// The sphere's diameter for a seed of this shape and size (L >= W >= T, all > 0; 0 otherwise);
// for thickness_clump the diameter of its spheres, T: the narrowest slot it passes edge-on.
double one_sphere_diameter_m(OneSphereRule rule, SeedShape shape, const SeedSize& size);

} // namespace sowsim::meters
