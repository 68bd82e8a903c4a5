// sowsim::analytic — horizontal disc meter (no-till maize) with miss-seeding compensation
// (spec/devices.md §3, spec/compensation.md). Disc speed n = 1000 v_m / (1080 L) (18 cells).
#pragma once

#include "sowsim/analytic/fill_coefficient.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/analytic/seeds.hpp"

#include <array>

namespace sowsim::analytic {

struct HorizontalDiscGeometry {
    int cells = 18;
    // Not printed in the study: a common maize disc (cell pitch radius 80 mm, cells 13.5 x 9 mm).
    // The cell length must hold the largest seeds the scene check looks at (mean + 2 sd of the
    // length: 11.5 + 2 x 0.8 = 13.1 mm for Dan Yu 508), with a little play; a shorter cell is
    // accepted with a warning. It also sets v_r of the fill model (D_n - d0/2 = 10.1 mm for d0
    // = 6.75).
    double cell_radius_mm = 80.0;
    double cell_length_mm = 13.5;          // along the rim: D_n of the edge-drop limit
    double fill_zone_deg = 120.0;          // arc under the seed mass
    double fill_zone_centre_pitches = 9.0; // pitches upstream of the outlet (half a turn)
};

struct HorizontalDiscOperating {
    OperatingPoint point{5.0, std::nullopt, 0.20};
};

// Per-cell fill from the fill time available against the seed's entry time. A seed over the
// cell opening drops in when it falls half its size d0 / 2 while the opening passes under it:
// entry time t_e = sqrt(d0 / g), so a seed can use a cell moving at v only while v < v_r =
// (D_n - d0/2) / t_e = (D_n - d0/2) sqrt(g / d0) (the edge-drop limit of devices.md §1). A cell
// spends T = fill zone / omega under the seed mass and has T / t_e entry times to take a seed in:
//   P(0) = exp(-Lambda), Lambda = entry_efficiency * (T / t_e) * exp(-(v / v_r)^m),
// entry_efficiency the share of entry times in which a seed lies over the opening, oriented to
// drop (not printed: the seed layer's areal packing about 0.6 times the one of three orientations
// that fits the cell = 0.2). T falls as 1 / n, so misses rise with planter speed and with a
// smaller spacing (n = v_m / (L z)), even well below v_r; cells that cross the fill zone during a
// boost (n_b) fill worse.
// Second seed: candidates come at extra_entry_share of the first seed's rate and one stays only
// where the cell holds the pair below the disc top, P(extra | filled) = 1 - exp(-extra_entry_share
// * Lambda * room), room = the share of the seeds present that fit beside the seated one (both
// flat on the plate when the cell's diagonal room holds them, or the second wedged on the first
// with its centre under the top; seeds as volume-equivalent spheres in the dem_coarse builder's
// cell section, 1.05 x the largest diameter wide, 0.75 x the mean deep). A cell a little longer
// than two small seeds keeps a second one; a cell too short for any pair keeps none.
// extra_entry_share is not printed (our reading: the first seed covers most of the opening).
struct HorizontalDiscFillModel {
    double entry_efficiency = 0.2;
    double speed_exponent = 2.0;
    double extra_entry_share = 0.01;
};

struct HorizontalDiscParams {
    HorizontalDiscGeometry geometry;
    HorizontalDiscOperating operating;
    SeedPopulation seeds = maize_danyu508_population();
    HorizontalDiscFillModel fill;
    // Seed tube of the no-till unit: outlet 0.30 m above the furrow bottom; the seed leaves at
    // the cell speed (beta 30 deg below horizontal, backward).
    ReleaseParams release{0.30, 30.0, std::nullopt, 1.0, 0.003, 0.008, 0.004};

    // What the device-generic code reads (analytic/scene.hpp visit_params).
    int cells() const { return geometry.cells; }
    double fill_centre_pitches() const { return geometry.fill_zone_centre_pitches; }
    static constexpr bool draws_seed_mass = false;
    static constexpr std::array<FillCoefficient<HorizontalDiscFillModel>, 2> calibrated_fill{{
        {"entry_efficiency", &HorizontalDiscFillModel::entry_efficiency},
        {"extra_entry_share", &HorizontalDiscFillModel::extra_entry_share},
    }};
};

} // namespace sowsim::analytic
