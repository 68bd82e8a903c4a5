// sowsim::meters — the angle-of-repose calibration scene (lifted cylinder) and its read-out.
//
// The test the seed studies calibrate their friction against (spec/dem_verification.md, "Angle of
// repose"): seeds fill an open tube standing on a plate, settle, the tube is lifted at a constant
// speed, the seeds run out into a heap, and when the heap is at rest the angle is read from a
// least-squares line fitted to its surface profile in several azimuth sectors, leaving out the
// apex and the foot (2-3 seed diameters each, as the spec asks). The ginseng study publishes the
// angle (30.05 deg, devices.md sec. 1) but not its tube, lift speed or seed count; ours are
// parameters and every run lists them as assumptions.
//
// Seeds are either the level's one-sphere seed (dem_coarse: the volume-equivalent sphere of the
// fitted kidney shape, diameters spread uniformly by +/- size_spread so that equal spheres do
// not crystallise on the plate) or kidney clumps of `spheres_per_seed` spheres from
// fit_seed_clump, in `variants` sizes over the same spread, randomly oriented. The mass of a mean
// seed is the 1000-seed mass; the density follows from the fitted volume as in run_meter.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/contact_model.hpp"
#include "sowsim/dem/material.hpp"
#include "sowsim/dem/types.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace sowsim::meters {

// How the surface is read. The heap stands on the plane z = plate_z about a vertical axis.
struct ReposeFitOptions {
    int azimuth_sectors = 8;       // equal sectors about the axis, each fitted on its own
    double bin_width_d = 1.0;      // radial bin width, in seed diameters
    double apex_exclusion_d = 2.0; // left out beyond the sector's highest point
    double base_exclusion_d = 2.0; // left out inside the sector's foot
    double foot_height_d = 1.5;    // the foot: where the surface falls below this over the plate
    int min_points = 3;            // a sector with fewer surface points in range is not fitted
};

struct ReposeSectorFit {
    double azimuth_deg = 0.0; // sector centre, from +x towards +y
    double angle_deg = 0.0;   // atan of minus the fitted slope dz/dr
    int points = 0;           // surface points the line was fitted to
    double r_from_m = 0.0;    // radial range fitted
    double r_to_m = 0.0;
    double foot_radius_m = 0.0;
    double rms_residual_m = 0.0;
};

// One surface point: the top of the highest sphere of a radial bin, at that sphere's radius.
struct ReposeSurfacePoint {
    int sector = 0;
    double r_m = 0.0;
    double z_m = 0.0; // above the plate
};

struct ReposeFit {
    std::vector<ReposeSectorFit> sectors; // the fitted sectors only
    int sectors_not_fitted = 0;
    // The angle of one least-squares line through the points of every fitted sector (each in
    // its own apex-to-foot range); empty when no sector could be fitted (a heap under
    // foot_height_d: a spread layer, not a heap).
    std::optional<double> angle_deg;
    int pooled_points = 0;
    // Mean and sample standard deviation of the sectors' own angles (the azimuthal spread).
    double sector_mean_angle_deg = 0.0;
    double angle_sd_deg = 0.0;
    double heap_height_m = 0.0; // highest sphere top over the plate
    double foot_radius_m = 0.0; // mean over all sectors (0 where a sector has no heap)
    // atan(heap height / foot radius): a cone's angle when the surface is straight (a check on
    // the fit); empty when no sector has a foot.
    std::optional<double> height_angle_deg;
    std::vector<ReposeSurfacePoint> surface;
    std::string note; // why sectors were not fitted, when some were not
};

// Fits the heap made of the spheres (centres, radii; clump components given one by one) about the
// vertical axis through axis_m (its z is the plate). seed_diameter_m sets the bins and exclusions.
// invalid_value naming the option or input: sizes differ, no spheres, non-finite values,
// options out of range.
Result<ReposeFit> fit_repose_angle(std::span<const dem::Vec3> centres_m,
                                   std::span<const double> radii_m, const dem::Vec3& axis_m,
                                   double seed_diameter_m, const ReposeFitOptions& options = {});

struct ReposeSeed {
    SeedShape shape = SeedShape::kidney;
    SeedSize size{0.0058, 0.0047, 0.0030}; // ginseng mean, devices.md sec. 1
    double mass_kg = 43.24e-6;             // 1000-seed mass 43.24 g
    int spheres_per_seed = 1;              // 1: the volume-equivalent sphere
    double size_spread = 0.05;             // +/- relative, uniform (our figure)
    int variants = 4;                      // clump sizes (spheres draw their own diameter)
    double shear_modulus_pa = 12.8e6;      // materials.json ginseng row, before the scale
    double poisson = 0.37;
};

struct ReposeWall {
    std::string name = "stainless steel (meter housing)";
    double shear_modulus_pa = 70e9;
    double poisson = 0.3;
    dem::PairInteraction with_seed{0.465, 0.414, 0.075, 0.3}; // ginseng-steel, Table 1
};

struct ReposeScene {
    ReposeSeed seed;
    dem::PairInteraction seed_seed{0.431, 0.613, 0.087, 0.3}; // ginseng-ginseng, Table 1
    ReposeWall plate;
    ReposeWall tube;
    dem::RollingModel rolling = dem::RollingModel::cdt; // EDEM's standard model, as the study
    int seed_count = 600;
    double tube_diameter_m = 0.040; // inner diameter (our figure: the study prints none)
    double lift_speed_m_s = 0.05;   // (our figure)
    double settle_s = 0.4;          // in the tube before the lift
    double rest_speed_m_s = 0.005;  // the heap is at rest when no seed moves faster
    // After the lift, at most (then read as it is, with a note). 1000 seeds in the 40 mm tube
    // stop within 1.5 s; 2000 in 50.4 mm need 3-6 s (at 1.5 s they still slid at 3-6 cm/s).
    double max_rest_s = 8.0;
    double shear_modulus_scale = 0.05; // dem_coarse's softening of the seed
    double time_step_fraction = 0.35;  // of the Rayleigh time (the Hertz limit may be lower)
    std::uint64_t random_seed = 1;     // placement jitter, sizes and orientations
    int threads = 1;                   // OpenMP threads (0: all)
    ReposeFitOptions fit;
};

struct ReposeAssumption {
    std::string name;
    double value = 0.0;
    std::string unit;
    std::string basis;
};

struct ReposeResult {
    ReposeFit fit;
    int seeds_inserted = 0;
    int seeds_in_heap = 0; // alive at the read-out (escaped seeds are removed at the domain)
    int spheres_per_seed = 1;
    double seed_diameter_m = 0.0; // volume-equivalent diameter of the mean seed
    double seed_density_kg_m3 = 0.0;
    double dt_s = 0.0;
    double rayleigh_fraction = 0.0; // dt / T_R actually used
    double column_height_m = 0.0;   // settled fill before the lift
    double lift_height_m = 0.0;
    double simulated_s = 0.0;
    std::int64_t steps = 0;
    double cpu_s = 0.0;
    double max_speed_at_readout_m_s = 0.0;
    dem::Vec3 fastest_seed_m = dem::Vec3::Zero(); // where the fastest seed was at the read-out
    bool at_rest = false; // max speed fell below rest_speed_m_s before max_rest_s
    std::vector<ReposeAssumption> assumptions;
};

// Builds and runs the scene. invalid_value naming the scene field (/repose/...) for values out of
// range; the engine's errors (a tripped guard, an unstable step) as they come.
Result<ReposeResult> run_angle_of_repose(const ReposeScene& scene);

} // namespace sowsim::meters
