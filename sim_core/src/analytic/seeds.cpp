#include "sowsim/analytic/seeds.hpp"

#include <cmath>

namespace sowsim::analytic {
namespace {

// Shape volume ratios of meters/seed_shapes.cpp's shapes (our reading of the studies' words).
// Dent and rounder kernels: an ellipsoid whose thickness goes as (1 + beta u) from tip to crown,
// scaled so its thickest section is T: the volume falls by the profile's peak
// max_u (1 + beta u) sqrt(1 - u^2).
double wedge_ratio(double beta) {
    const double u = (-1.0 + std::sqrt(1.0 + 8.0 * beta * beta)) / (4.0 * beta);
    return 1.0 / ((1.0 + beta * u) * std::sqrt(1.0 - u * u));
}
const double kDentKernel = wedge_ratio(0.5);
const double kRoundKernel = wedge_ratio(0.25);
// Kidney (ginseng): the ellipsoid L x W' x T with a dent at its hilum (meters/kidney_clump.hpp:
// W' = 2 W / (1 + 0.9406), the dent W / 9 deep and 0.35 L / 2 half-wide), V / (pi/6 L W T) as
// meters::fit_seed_clump computes it (calibration_fields_test checks the two agree).
constexpr double kKidney = 0.991276779398482;

SeedClass make_class(const char* name, SizeDistribution l, SizeDistribution w, SizeDistribution t,
                     double thousand_seed_mass_g, double shape_volume_ratio) {
    const double m = thousand_seed_mass_g / 1000.0;
    return {name, 1.0, l, w, t, {m, 0.1 * m}, shape_volume_ratio};
}

} // namespace

double equivalent_sphere_diameter_mm(double length_mm, double width_mm, double thickness_mm,
                                     double shape_volume_ratio) {
    return std::cbrt(shape_volume_ratio * length_mm * width_mm * thickness_mm);
}

double equivalent_diameter_relative_sd(const SeedClass& c) {
    return std::sqrt(std::pow(c.length_mm.sd / c.length_mm.mean, 2) +
                     std::pow(c.width_mm.sd / c.width_mm.mean, 2) +
                     std::pow(c.thickness_mm.sd / c.thickness_mm.mean, 2)) /
           3.0;
}

SeedPopulation ginseng_population() {
    // devices.md §1: mean 5.8 x 4.7 x 3.0, max 6.5 x 5.8 x 3.6 read as mean + 2 sd.
    return {
        {make_class("ginseng stratified", {5.8, 0.35}, {4.7, 0.55}, {3.0, 0.30}, 43.24, kKidney)}};
}

SeedPopulation maize_population(MaizeClass graded_class) {
    // devices.md §2 table (mean +/- sd, mm; 1000-seed mass g).
    switch (graded_class) {
    case MaizeClass::flat_large:
        return {{make_class("flat large", {12.35, 0.83}, {9.24, 0.92}, {4.70, 0.87}, 331.08,
                            kDentKernel)}};
    case MaizeClass::flat_small:
        return {{make_class("flat small", {10.67, 0.75}, {6.40, 0.81}, {4.01, 0.91}, 281.12,
                            kDentKernel)}};
    case MaizeClass::round_large:
        return {{make_class("round large", {11.03, 0.73}, {10.45, 0.61}, {5.43, 0.80}, 302.87,
                            kRoundKernel)}};
    case MaizeClass::round_small:
        return {{make_class("round small", {7.29, 0.81}, {6.31, 0.69}, {3.52, 0.78}, 275.23,
                            kRoundKernel)}};
    }
    return {};
}

SeedPopulation maize_ungraded_mixture() {
    SeedPopulation p;
    for (MaizeClass c : {MaizeClass::flat_large, MaizeClass::flat_small, MaizeClass::round_large,
                         MaizeClass::round_small}) {
        p.classes.push_back(maize_population(c).classes.front());
    }
    return p;
}

SeedPopulation maize_danyu508_population() {
    return {{make_class("Dan Yu 508", {11.5, 0.8}, {8.5, 0.8}, {5.0, 0.8}, 365.0, kDentKernel)}};
}

SeedPopulation potato_population(PotatoCut cut) {
    // devices.md §4 table: mass g, largest, smallest size mm (mean +/- sd); W = (largest +
    // smallest) / 2 with the larger sd (not printed).
    auto tuber = [](const char* name, SizeDistribution mass, SizeDistribution largest,
                    SizeDistribution smallest) {
        const SizeDistribution middle{0.5 * (largest.mean + smallest.mean),
                                      largest.sd > smallest.sd ? largest.sd : smallest.sd};
        return SeedClass{name, 1.0, largest, middle, smallest, mass};
    };
    switch (cut) {
    case PotatoCut::whole:
        return {{tuber("whole tuber", {52.1, 8.0}, {49.5, 2.9}, {38.9, 2.7})}};
    case PotatoCut::cut_in_2:
        return {{tuber("cut in 2", {49.5, 6.7}, {56.8, 4.6}, {31.2, 3.1})}};
    case PotatoCut::cut_in_3:
        return {{tuber("cut in 3", {55.5, 6.4}, {59.6, 5.4}, {35.6, 3.7})}};
    }
    return {};
}

} // namespace sowsim::analytic
