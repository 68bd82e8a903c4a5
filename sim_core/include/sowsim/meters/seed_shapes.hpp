// sowsim::meters — seeds as rigid multi-sphere clumps fitted in code to their triaxial sizes.
//
// Each preset class of the scene (scene/seeds_map.cpp: ginseng_stratified, maize_flat_large ..
// maize_dan_yu_508, potato_whole, potato_cut_in_2, potato_cut_in_3, custom) has a shape: the
// kidney-shaped flat ginseng seed, the flat (dent) and the round maize kernel, the whole and the
// cut tuber. fit_seed_clump() places `spheres` component spheres so that the clump's bounding
// sizes equal (L, W, T) and its union volume is within 3 % of the shape's volume; with
// spheres = 1 it is the volume-equivalent sphere (the dem_coarse seed). The frame: L along x,
// W along y, T along z, origin at the shape's centre (dem::ClumpTemplate moves it to the centre
// of mass). The density that gives a seed its sampled mass is mass / clump union volume.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/clump_template.hpp"

#include <string_view>
#include <vector>

namespace sowsim::meters {

enum class SeedShape {
    ellipsoid,    // custom classes and anything without a known shape
    kidney,       // stratified ginseng: flat, one flank concave
    flat_kernel,  // maize flat (dent): wedge-like, thicker at the crown than at the tip
    round_kernel, // maize round: near-circular outline, flat
    tuber_whole,  // potato whole: ellipsoid with the size ratio of the sample
    tuber_cut,    // potato cut in 2 or 3: one flat cut face
};
const char* to_string(SeedShape shape);
SeedShape shape_of_class(std::string_view class_name);

struct SeedSize {
    double length_m = 0.0; // L >= W >= T
    double width_m = 0.0;
    double thickness_m = 0.0;
};

struct SeedClumpFit {
    std::vector<dem::ClumpSphere> spheres;
    double shape_volume_m3 = 0.0; // the analytic shape's volume
    double clump_volume_m3 = 0.0; // the union of the spheres (numerically integrated)
};

// invalid_value for sizes that are not positive or not ordered, spheres outside 1..128, or a count
// too small to meet the tolerances (spheres no larger than T/2 cannot fill a long flat seed: the
// message names the smallest count that can) or too large for the thinnest tips allowed.
// The shape constants and volumes of each shape are stated in sim_core/src/meters/seed_shapes.cpp.
Result<SeedClumpFit> fit_seed_clump(SeedShape shape, const SeedSize& size, int spheres);

// fit_seed_clump at `spheres`, or else at the nearest count that meets the tolerances (more
// spheres tried before fewer): a seed drawn thin from its class (T small against W) needs more
// spheres than the class mean. The fit's spheres.size() is the count used; the first error when
// no count up to max_spheres fits (the thinnest maize draws need 36-110 spheres, and spheres that
// small shrink the time step with their radius: a level caps the count and says so).
Result<SeedClumpFit> fit_seed_clump_near(SeedShape shape, const SeedSize& size, int spheres,
                                         int max_spheres = 128);

// The coarse seed that keeps the seed's thickness (dem_coarse where a pocket takes the seed
// edge-on, one_sphere_seed.hpp's thickness_clump): `spheres` equal spheres of diameter T with
// their centres in the seed's L-W plane, 2 along the length (L x T x T) or 3 spanning L x W (a
// pair across the width at the crown, +x, where maize kernels are widest, and one at the tip;
// three in a row where W is T), so its thickness is exactly T wherever it is touched. Its volume
// is the spheres' union, below the shape's (the fullest clump of so few spheres no larger than
// T/2: 64-82 % for the four maize classes at their mean sizes); the mass is kept through the
// density.
// invalid_value for sizes that are not positive or not ordered, or spheres outside 2..3.
Result<SeedClumpFit> fit_thickness_clump(SeedShape shape, const SeedSize& size, int spheres);

// The density that gives the fitted clump the mass `mass_kg` (mass / clump union volume); 0 when
// the fit has no volume.
double seed_density_kg_m3(const SeedClumpFit& fit, double mass_kg);

} // namespace sowsim::meters
