// sowsim::analytic — seed populations: mixtures of size classes drawn per seed (spec/devices.md).
//
// A class gives mean and sd of the three principal sizes (L >= W >= T, mm) and of the mass; a seed
// is drawn by picking a class by its weight, then each size from a normal truncated at
// mean -/+ 3 sd (and at 0.3 mean), independently (the studies give no correlations).
#pragma once

#include <string>
#include <vector>

namespace sowsim::analytic {

struct SizeDistribution {
    double mean = 0.0;
    double sd = 0.0;
};

struct SeedClass {
    std::string name;
    double weight = 1.0;           // relative share in the mixture (normalised over the classes)
    SizeDistribution length_mm;    // largest size (L)
    SizeDistribution width_mm;     // W
    SizeDistribution thickness_mm; // smallest size (T / H)
    SizeDistribution mass_g;       // per seed (1000-seed mass / 1000 when only that is known)
    // The class's shape volume over the ellipsoid of its three sizes (pi/6 L W T): the shape
    // the DEM level gives the class (meters/seed_shapes.cpp; a test checks the two agree), so
    // the analytic level's volume-equivalent sphere is the one the dem_coarse seed is.
    double shape_volume_ratio = 1.0;
};

// Volume-equivalent sphere diameter of a seed of these sizes in the class's shape.
double equivalent_sphere_diameter_mm(double length_mm, double width_mm, double thickness_mm,
                                     double shape_volume_ratio);
// Relative sd of that diameter, ~cbrt(L W T), over the class's independent size spreads:
// sqrt(sum (sd_i / mean_i)^2) / 3. The disc's one-sphere cell is sized on mean + 3 sd of it, by
// the DEM builder and the analytic fill model alike.
double equivalent_diameter_relative_sd(const SeedClass& c);

struct SeedPopulation {
    std::vector<SeedClass> classes;
};

// Ginseng, stratified (devices.md §1): mean 5.8 x 4.7 x 3.0; sd not printed: we read the printed
// max (6.5 x 5.8 x 3.6) as mean + 2 sd, giving sd 0.35 / 0.55 / 0.30; mass 43.24 mg, sd 10 %.
SeedPopulation ginseng_population();

// Maize classes of the finger-spoon study (devices.md §2, mean +/- sd of L / W / T, 1000-seed mass;
// mass sd taken as 10 % of the mean, not printed).
enum class MaizeClass { flat_large, flat_small, round_large, round_small };
SeedPopulation maize_population(MaizeClass graded_class);
// Ungraded mixture: the four classes with equal weight (the study gives no shares).
SeedPopulation maize_ungraded_mixture();
// Dan Yu 508 (horizontal disc study): only the 1000-seed mass 365 g is printed; sizes taken from
// the generic dent maize row of materials.json (11.5 x 8.5 x 5.0) with sd 0.8 / 0.8 / 0.8.
SeedPopulation maize_danyu508_population();

// Potato seed tubers, Dongnong 311 (devices.md §4): largest / smallest size and mass per cut.
// The middle size is not printed; we take W = (largest + smallest) / 2 with the larger sd.
enum class PotatoCut { whole, cut_in_2, cut_in_3 };
SeedPopulation potato_population(PotatoCut cut);

} // namespace sowsim::analytic
