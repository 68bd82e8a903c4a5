// Internal: the seed clump templates of one DEM replicate. Each class of the scene's population
// gets `variants` templates, each a seed drawn from the class's size and mass distributions
// (normals truncated at mean -/+ 3 sd and at 0.3 mean, as the analytic level), fitted as a clump
// of `spheres` spheres, with density = drawn mass / clump volume so the clump has that mass.
// Insertion picks a class by its weight, then one of its templates uniformly.
// Multi-sphere seeds with max_spheres > spheres: each drawn size is fitted at `spheres` or at the
// nearest count up to max_spheres that meets the fit's tolerances (the count follows the shape: a
// thin draw needs more spheres than the class mean); a draw that no count up to the cap fills is
// thickened at the cap when thicken_thin_seeds is set.
// One-sphere seeds (spheres == 1) are inserted as plain spheres, not 1-sphere clumps (the
// engine's sphere path skips the clump bookkeeping): a plain sphere's mass is its material's
// density times its volume, so each class gets one density, sum of its drawn masses over the sum
// of its sphere volumes (the class's mean mass is kept; a seed's own mass follows its volume).
#pragma once

#include "sowsim/analytic/seeds.hpp"
#include "sowsim/common/random.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/dem/clump_template.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include <string>
#include <vector>

namespace sowsim::meters::detail {

struct SeedVariant {
    int class_index = 0;
    SeedShape shape = SeedShape::ellipsoid;
    SeedSize size;
    double mass_kg = 0.0;
    double density_kg_m3 = 0.0;
    double shape_volume_m3 = 0.0;
    dem::ClumpTemplate clump;
    bool plain_sphere = false;      // insert as dem::Simulation::add_sphere
    double sphere_radius_m = 0.0;   // plain_sphere only
    double drawn_thickness_m = 0.0; // T as drawn; size.thickness_m is larger where thickened
    int spheres = 1;                // the fitted count
};

struct SeedTemplates {
    std::vector<SeedVariant> variants;           // class-major: class c owns [c * per_class, ...)
    std::vector<double> class_cumulative_weight; // normalised, last = 1
    int per_class = 1;
    double smallest_sphere_m = 0.0;
    double largest_bounding_radius_m = 0.0;
    double mean_mass_kg = 0.0;
    bool plain_spheres = false;              // every variant is a plain sphere
    std::vector<double> class_density_kg_m3; // plain spheres: by class index
    int thickened = 0;                       // variants thickened for the sphere count
    double largest_thickening_m = 0.0;
    int min_spheres = 0, max_spheres = 0; // fitted counts over the variants
    // By class index: the class name and the density its published mean mass (1000-seed mass /
    // 1000) implies in the class's shape at its mean size (every level keeps the mass, so the
    // density is whatever it takes: an assumption stated in the results).
    std::vector<std::string> class_names;
    std::vector<double> class_implied_density_kg_m3;

    // Draws the template index of the next inserted seed.
    int pick(RandomStream& rng) const;
};

// thicken_thin_seeds (dem_coarse clumps): a variant drawn too thin for `spheres` spheres (the fit
// refuses the count) is fitted at the thinnest thickness the count fills, its L, W and mass kept;
// otherwise such a draw fails the run with the fit's message.
// one_sphere_rule: with spheres == 1, how big each drawn seed's sphere is (one_sphere_seed.hpp);
// the class's mass is kept through its density whatever the size. thickness_clump with 2 or 3
// spheres: each draw is fitted by fit_thickness_clump (spheres of its T; neither thickened nor
// fitted to the volume; mass kept through the density).
Result<SeedTemplates>
make_seed_templates(const analytic::SeedPopulation& population, int spheres, int variants,
                    RandomStream& rng, bool thicken_thin_seeds = false, int max_spheres = 0,
                    OneSphereRule one_sphere_rule = OneSphereRule::volume_equivalent);

} // namespace sowsim::meters::detail
