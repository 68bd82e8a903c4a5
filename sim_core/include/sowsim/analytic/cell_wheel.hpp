// sowsim::analytic — convex-hull special-hole cell wheel for ginseng (spec/devices.md §1).
//
// Parameters default to the published design (lengths mm in the names, SI otherwise) and the
// calibration point (29.75 r/min, xi = 0.43, seed layer 53.92 mm, spacing 4 cm). Closed forms are
// in kinematics.hpp; the fill model is documented at CellWheelFillModel.
#pragma once

#include "sowsim/analytic/fill_coefficient.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/analytic/seeds.hpp"

#include <array>
#include <optional>

namespace sowsim::analytic {

struct CellWheelGeometry {
    double wheel_diameter_mm = 120.0; // d1 (R = 60)
    int cells_per_row = 20;           // z (studied 18, 20, 22, 24)
    int rows = 1;                     // three on the machine; one row answers the spacing question
    double cell_length_mm = 7.2;      // A, along the axle ("transverse" reading)
    double cell_width_mm = 6.2;       // B, along the rim
    double cell_depth_mm = 3.8;       // C
    double guide_slot_angle_deg = 35.0; // theta (25, 35, 45; 90 = no slot); must exceed 24.6
    // Largest cell opening D_n. Derived value is B + A1 (8.5 with these figures); the study prints
    // and uses 8.1 for its speed limit, so the default is the study's 8.1. Unset = derived B + A1.
    std::optional<double> opening_override_mm = 8.1;
    double hull_base_diameter_mm = 3.2; // d
    double hull_height_ratio = 0.43;    // xi = h / d (0.24..0.50); 0 = no convex hulls
    double hull_distance_mm = 14.5;     // L_s from the cell centre (allowed 5.2..23.4, data)
    double brush_diameter_mm = 80.0;
    double brush_speed_ratio = 1.7; // brush / wheel surface speed (1.0, 1.4, 1.7, 2.0)
    double seed_wheel_friction_deg = 24.6;
};

struct CellWheelOperating {
    OperatingPoint point{std::nullopt, 29.75, 0.04}; // calibration point, 4 cm spacing
    double seed_layer_height_mm = 53.92;             // 30..80, optimum 54
};

// Per-cell fill: P(0) = exp(-Lambda), Lambda = entry_rate * T * speed * agitation * layer, with
//   T = fill angle / omega (fill time), speed = exp(-(v_w / v_r)^m) (v_r the edge-drop limit speed
//   for this seed's d0 = (W + H) / 2, so misses rise toward the limit speed and for large seeds),
//   agitation = exp(-k_xi ((xi - xi_opt) / 0.1)^2), and without effective hulls (xi below the cap
//   friction requirement 2h/d > tan 24.6 deg) the factor no_hull_factor; layer = J(h) / J(h_opt)
//   with J(h) = 1 - exp(-h / h_J) the Janssen pressure of a seed column h high: a deeper layer
//   presses harder but saturates, so a layer above the optimum fills no worse (its cost is in the
//   multiples, below), and the optimum is where misses and multiples balance.
// Second seed: P(extra | filled) = (1 - exp(-extra_rate * T * pressure * lodge)) * brush_keep,
//   pressure = J(h) / J(h_opt); lodge = clamp((the largest free room beside the seated seed:
//   A - L, B - W or C - H) / H, 0, 1): a second seed must sink part of its thickness into the cell
//   to survive the brush, so a larger cell or a smaller seed gives more multiples;
//   brush_keep = (1 - removal_ref) (ratio_ref / ratio)^k_b, clamped.
// A filled cell holds 1 + Geometric(P(extra)) seeds (a third lodges with the same probability).
// Calibrated to the study's calibration point (tests/unit/analytic/calibration_test.cpp); the
// fill rates follow the spacing indices; the study's bench fill test (93.67 / 2.50) is not matched
// at the same time: its response surface and its bench disagree, and the spacing indices are the
// calibration target.
struct CellWheelFillModel {
    double fill_angle_deg = 60.0; // not printed in the study; our reading of the hopper opening
    double entry_rate_1_s = 14.5;
    double speed_exponent = 4.0; // m
    double xi_optimum = 0.43;
    double xi_sensitivity = 0.15; // k_xi
    double no_hull_factor = 0.55;
    double layer_optimum_mm = 54.0;
    // h_J = D / (4 mu_w K): hopper width D 60 mm (not printed), mu_w = tan 24.6 deg (the
    // seed-wheel friction), K = 1 - sin 30.05 deg (Jaky, the seed's angle of repose): 65 mm.
    double janssen_length_mm = 65.0;
    double extra_rate_1_s = 0.52;
    double brush_removal_ref = 0.7; // share of extras the brush removes at the reference ratio
    double brush_ratio_ref = 1.7;
    double brush_exponent = 1.0;
};

struct CellWheelParams {
    CellWheelGeometry geometry;
    CellWheelOperating operating;
    SeedPopulation seeds = ginseng_population();
    CellWheelFillModel fill;
    // Bench: drop height 120 mm; the ejector throws the seed at about the rim speed, tangentially
    // at the bottom of the wheel (horizontal, backward relative to the belt).
    ReleaseParams release{0.12, 0.0, std::nullopt, 1.0, 0.0015, 0.0015, 0.004};

    // What the device-generic code reads (analytic/scene.hpp visit_params).
    int cells() const { return geometry.cells_per_row; }
    // Filled half a turn before the drop point.
    double fill_centre_pitches() const { return 0.5 * cells(); }
    // The class mean mass serves: nothing in the wheel's fill depends on a seed's own mass.
    static constexpr bool draws_seed_mass = false;
    static constexpr std::array<FillCoefficient<CellWheelFillModel>, 2> calibrated_fill{{
        {"entry_rate_1_s", &CellWheelFillModel::entry_rate_1_s},
        {"extra_rate_1_s", &CellWheelFillModel::extra_rate_1_s},
    }};
};

} // namespace sowsim::analytic
