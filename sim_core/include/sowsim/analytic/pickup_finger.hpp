// sowsim::analytic — pickup-finger (clamping splint) meter for seed potatoes (spec/devices.md §4).
//
// Fill limit v_g = (D/2 - d/4) sqrt(3 g / d), planter limit v_m = S Z v_g / (2 pi R). Reading that
// reproduces both printed values (v_g = 1.6 m/s, v_m = 7.4 km/h at S = 200 mm): D = the arc
// distance between adjacent splints 2 pi R / Z = 157.1 mm and d = the whole tuber's mean largest
// size 49.5 mm (v_g = 1.613 m/s, v_m = 7.39 km/h); see kinematics.cpp.
#pragma once

#include "sowsim/analytic/fill_coefficient.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/analytic/seeds.hpp"

#include <array>
#include <optional>

namespace sowsim::analytic {

struct PickupFingerGeometry {
    double disc_diameter_mm = 500.0;          // R = 250
    int clamps = 10;                          // Z
    std::optional<double> splint_distance_mm; // D; unset = 2 pi R / Z
    double splint_width_mm = 35.0;
    double splint_length_mm = 72.0; // 50..90, optimum 72
    double clearing_shift_mm = 9.5; // 2.3..15.7, optimum 9.5
    double guard_top_x_mm = -130.0; // A, origin at the disc centre
    double guard_top_y_mm = 110.0;
    // theta of the middle clearing roller (unpublished): the middle, rounded, of the window at the
    // optimum 6 km/h in which a thrown extra clears the clamp behind (theta_behind 33.8 deg for a
    // 49.5 mm tuber let go at the splint's outer end) and passes below the guard top A (59.2 deg).
    double clearing_release_angle_deg = 46.0;
    // Leaf spring 65Mn 0.5 x 32 x 80 (l2), clamp length b = 200; k = l2 / b (our reading). With
    // E = 206 GPa the formula gives z / F = 30.4 mm/N, so the printed 2.0..3.6 N maps to 61..110 mm
    // rather than the printed 49..89 mm: the study's k or E must differ; kept as parameters.
    double spring_thickness_mm = 0.5;
    double spring_width_mm = 32.0;
    double spring_length_mm = 80.0;
    double clamp_length_mm = 200.0;
    double spring_modulus_pa = 206e9; // 65Mn, handbook value
};

// The three clearing rollers stand at clearing_release_angle_deg and this far either side
// (unpublished): 36/46/56 deg at the default, all inside the window [33.8, 59.2] deg above.
inline constexpr double pickup_clearing_roller_spacing_deg = 10.0;
// The three rollers' angles (deg), first to last: the analytic guard-top test and the DEM
// geometry read the same figures.
inline std::array<double, 3> clearing_roller_angles_deg(const PickupFingerGeometry& g) {
    return {g.clearing_release_angle_deg - pickup_clearing_roller_spacing_deg,
            g.clearing_release_angle_deg,
            g.clearing_release_angle_deg + pickup_clearing_roller_spacing_deg};
}
inline double first_clearing_roller_deg(const PickupFingerGeometry& g) {
    return clearing_roller_angles_deg(g).front();
}

struct PickupFingerOperating {
    OperatingPoint point{6.0, std::nullopt, 0.20};
};

// Per-clamp fill: P(0) = 1 - (1 - exp(-Lambda)) * hold * (1 - knock),
//   Lambda = capture_rate * T * exp(-(v / v_g(d))^m), T = fill_angle / omega, v = omega R;
//   hold = 1 / (1 + exp(-(splint_length - hold_length_per_size * d) / hold_softness_mm)) (a short
//   splint does not grip a large tuber); knock = knock_coeff * (shift / 9.5)^2 (a large clearing
//   shift knocks the single tuber off too).
// Extra: a second tuber enters the clamp like the first, into the room the first leaves:
//   P(extra enters) = 1 - exp(-extra_entry_share * Lambda * lodge), lodge = clamp((splint_length -
//   d) / d_small, 0, 1) (d the tuber's largest, d_small its smallest size): a long splint and a
//   small tuber hold two, and a fast disc (smaller Lambda) takes fewer extras as well as fewer
//   firsts; the clearing shift knocks an extra off with 1 - exp(-clear_coeff * shift / 9.5), and
//   an extra thrown off returns into the carrying channel (stays a multiple) when the clearing
//   trajectory does not pass below the guard top A.
struct PickupFingerFillModel {
    double fill_angle_deg = 60.0; // not printed; our reading
    double capture_rate_1_s = 28.8;
    double speed_exponent = 4.0;
    double hold_length_per_size = 1.0;
    double hold_softness_mm = 4.0;
    double knock_coeff = 0.01;
    double extra_entry_share = 0.086; // not printed; calibrated with clear_coeff (below)
    double clear_coeff = 1.0;
};

// Calibration (20 x 250 spacings, whole tubers): qualified 90.60 %, multiple 6.04 %, miss 3.36 %
// (study 90.3 / 6.1 / 3.6). The study does not say which tuber sample; we take whole tubers.
struct PickupFingerParams {
    PickupFingerGeometry geometry;
    PickupFingerOperating operating;
    SeedPopulation seeds = potato_population(PotatoCut::whole);
    PickupFingerFillModel fill;
    // Drop from the opened clamp near the bottom of the disc into the furrow (about 0.15 m).
    ReleaseParams release{0.15, 0.0, std::nullopt, 1.0, 0.006, 0.012, 0.004};

    // What the device-generic code reads (analytic/scene.hpp visit_params).
    int cells() const { return geometry.clamps; }
    // Filled half a turn before the drop point.
    double fill_centre_pitches() const { return 0.5 * cells(); }
    static constexpr bool draws_seed_mass = false;
    // The clearing rate too: the extras a clamp keeps are entry against clearing, and the DEM's
    // multiples (up to ~80 % with long splints) lie beyond what entry alone can reach under the
    // shipped clearing rate.
    static constexpr std::array<FillCoefficient<PickupFingerFillModel>, 3> calibrated_fill{{
        {"capture_rate_1_s", &PickupFingerFillModel::capture_rate_1_s},
        {"extra_entry_share", &PickupFingerFillModel::extra_entry_share},
        {"clear_coeff", &PickupFingerFillModel::clear_coeff},
    }};
};

} // namespace sowsim::analytic
