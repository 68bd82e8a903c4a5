// The analytic model of the no-till maize horizontal disc (spec/devices.md §3; its compensation
// is device-generic, simulate.cpp): its per-cell fill, derived kinematics, semantic checks and
// what the level does not model or assumes (one set per device, declared in device_model.hpp).
// The formulas are documented at HorizontalDiscFillModel.
#include "device_model.hpp"
#include "sowsim/analytic/disc_cell_section.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace sowsim::analytic::device_model {
namespace {

// Room for a second seed. The dem_coarse disc (the level its shipped calibration fits) holds two
// seeds in a cell only where both lie below the disc top, since the read-out and the cutoff take
// a seed centred above it as lying on the disc: both flat on the base plate when the cell's
// diagonal room holds them side by side, or the second wedged on the first with its centre
// still under the top. So whether a second seed stays depends on the pair's sizes against the
// cell, a step in cell length that a log-linear rate surface cannot follow (DEM 0 % multiples at
// a 12.5 mm cell, 37-44 % at 13.5-14.5 mm). Seeds are the volume-equivalent spheres of their
// class's shape, in the cell section the DEM builder gives them: width 1.05 x the largest
// diameter (class mean + 3 sd), depth (disc thickness) 0.75 x the mean diameter.
class PairRoom {
public:
    PairRoom(double cell_length_mm, double cell_radius_mm, const SeedPopulation& nominal,
             const SeedPopulation& present);
    // Share of the seeds present that stay beside a seated seed of this diameter.
    double share_that_fits(double d1_mm) const;
    double width_mm() const { return width_mm_; }
    double depth_mm() const { return depth_mm_; }

private:
    bool fits(double d1_mm, double d2_mm) const;
    double half_angle_rad_ = 0.0; // of the cell's sector: its end walls are radial
    double inner_mm_ = 0.0, outer_mm_ = 0.0;
    double width_mm_ = 0.0, depth_mm_ = 0.0;
    std::vector<double> d2_mm_;      // candidate second seeds' diameters, ascending
    std::vector<double> cumulative_; // their cumulative weight (last = 1)
};

// Candidates per class: a fixed stream, so the share is the same function of d1 at every call.
constexpr int kCandidatesPerClass = 64;
constexpr std::uint64_t kCandidateSeed = 0xd15cba1dULL;

PairRoom::PairRoom(double cell_length_mm, double cell_radius_mm, const SeedPopulation& nominal,
                   const SeedPopulation& present)
    : half_angle_rad_(0.5 * cell_length_mm / std::max(cell_radius_mm, 1e-9)) {
    double wsum = 0.0, d_mean = 0.0, d_max = 0.0;
    for (const SeedClass& c : nominal.classes) {
        if (!(c.weight > 0.0) ||
            !(c.length_mm.mean > 0.0 && c.width_mm.mean > 0.0 && c.thickness_mm.mean > 0.0))
            continue;
        const double d = equivalent_sphere_diameter_mm(c.length_mm.mean, c.width_mm.mean,
                                                       c.thickness_mm.mean, c.shape_volume_ratio);
        const double rel = equivalent_diameter_relative_sd(c);
        wsum += c.weight;
        d_mean += c.weight * d;
        d_max = std::max(d_max, d * (1.0 + 3.0 * rel));
    }
    if (wsum > 0.0)
        d_mean /= wsum;
    width_mm_ = k_disc_cell_width_per_largest_size * d_max;
    depth_mm_ = k_disc_sphere_cell_depth_per_mean_diameter * d_mean;
    inner_mm_ = cell_radius_mm - 0.5 * width_mm_;
    outer_mm_ = cell_radius_mm + 0.5 * width_mm_;

    std::vector<std::pair<double, double>> cand; // (diameter, weight)
    double total = 0.0;
    for (const SeedClass& c : present.classes)
        total += std::max(c.weight, 0.0);
    for (std::size_t k = 0; k < present.classes.size() && total > 0.0; ++k) {
        const SeedClass& c = present.classes[k];
        if (!(c.weight > 0.0))
            continue;
        SeedPopulation one{{c}};
        const SeedSampler sampler(one, false);
        RandomStream rng(kCandidateSeed, k);
        NormalSource normal(rng);
        for (int i = 0; i < kCandidatesPerClass; ++i) {
            const SeedSample s = sampler.draw(rng, normal);
            cand.emplace_back(equivalent_sphere_diameter_mm(s.length_mm, s.width_mm, s.thickness_mm,
                                                            c.shape_volume_ratio),
                              c.weight / total / kCandidatesPerClass);
        }
    }
    std::sort(cand.begin(), cand.end());
    double acc = 0.0;
    for (const auto& [d, w] : cand) {
        acc += w;
        d2_mm_.push_back(d);
        cumulative_.push_back(acc);
    }
}

bool PairRoom::fits(double d1_mm, double d2_mm) const {
    const double r1 = 0.5 * d1_mm, r2 = 0.5 * d2_mm, contact = r1 + r2;
    // The two centres' farthest horizontal separation in the annular sector: each against the
    // inner or the outer wall and against its own radial end wall (a centre at radius rho stays
    // asin(r / rho) inside the end wall's angle); the larger seeds' centrifugal side or the
    // diagonal, whichever is farther.
    double s2 = 0.0;
    auto radii = [&](double r) {
        const double in = inner_mm_ + r, out = outer_mm_ - r;
        return in <= out ? std::array<double, 2>{in, out}
                         : std::array<double, 2>{0.5 * (in + out), 0.5 * (in + out)};
    };
    for (double rho1 : radii(r1))
        for (double rho2 : radii(r2)) {
            const double dphi =
                std::max(2.0 * half_angle_rad_ - std::asin(std::min(r1 / rho1, 1.0)) -
                             std::asin(std::min(r2 / rho2, 1.0)),
                         0.0);
            s2 = std::max(s2, rho1 * rho1 + rho2 * rho2 - 2.0 * rho1 * rho2 * std::cos(dphi));
        }
    if (s2 >= contact * contact)
        return r2 < depth_mm_ && r1 < depth_mm_; // side by side on the plate
    // Wedged: the smaller seed on the plate, the other on it.
    const double top_centre = std::min(r1, r2) + std::sqrt(contact * contact - s2);
    return top_centre < depth_mm_;
}

double PairRoom::share_that_fits(double d1_mm) const {
    // A larger second seed sits higher (less room, longer contact), so the candidates that fit
    // are a prefix of the ascending list.
    std::size_t lo = 0, hi = d2_mm_.size();
    while (lo < hi) {
        const std::size_t mid = (lo + hi) / 2;
        if (fits(d1_mm, d2_mm_[mid]))
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo == 0 ? 0.0 : cumulative_[lo - 1];
}

class HorizontalDiscFill final : public DeviceFill {
public:
    HorizontalDiscFill(const HorizontalDiscParams& p, const SeedPopulation& present);
    FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const override;

private:
    const HorizontalDiscParams& p_;
    double opening_m_ = 0.0; // cell length: D_n of the edge-drop limit
    PairRoom room_;
    std::vector<double> shape_ratio_; // per class of the present seeds
};

HorizontalDiscFill::HorizontalDiscFill(const HorizontalDiscParams& p, const SeedPopulation& present)
    : p_(p), room_(p.geometry.cell_length_mm, p.geometry.cell_radius_mm, p.seeds, present) {
    cells = p.geometry.cells;
    fill_angle_rad = p.geometry.fill_zone_deg * deg;
    drop_radius_m = 1e-3 * p.geometry.cell_radius_mm;
    opening_m_ = 1e-3 * p.geometry.cell_length_mm;
    for (const SeedClass& c : present.classes)
        shape_ratio_.push_back(c.shape_volume_ratio);
}

FillProbabilities HorizontalDiscFill::at(const SeedSample& seed, double t_fill,
                                         double omega) const {
    const HorizontalDiscParams& p = p_;
    FillProbabilities r;
    const HorizontalDiscFillModel& f = p.fill;
    const double d0 = 0.5e-3 * (seed.width_mm + seed.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(opening_m_, d0);
    const double t_entry = std::sqrt(d0 / gravity_m_s2);
    const double lambda = f.entry_efficiency * (t_fill / t_entry) *
                          speed_factor(omega * drop_radius_m, v_r, f.speed_exponent);
    r.p_empty = std::exp(-lambda);
    const auto k = static_cast<std::size_t>(std::max(seed.class_index, 0));
    const double ratio = k < shape_ratio_.size() ? shape_ratio_[k] : 1.0;
    const double d1 =
        equivalent_sphere_diameter_mm(seed.length_mm, seed.width_mm, seed.thickness_mm, ratio);
    // Candidates arrive at extra_entry_share of the first seed's rate; only those that fit stay.
    r.p_extra = 1.0 - std::exp(-f.extra_entry_share * lambda * room_.share_that_fits(d1));
    return r;
}

} // namespace

std::unique_ptr<const DeviceFill> make_fill(const HorizontalDiscParams& p,
                                            const SeedPopulation& present) {
    return std::make_unique<HorizontalDiscFill>(p, present);
}

void device_kinematics(KinematicsBuilder& b, const HorizontalDiscParams& p) {
    const HorizontalDiscGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.cells);
    b.operating(ov);
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double radius_m = 1e-3 * g.cell_radius_mm;
    const MeanSizes s = mean_sizes(p.seeds);
    const double d0 = 0.5e-3 * (s.width_mm + s.thickness_mm);
    b.add("boost_speed_2_rpm", 2.0 * ov.meter_speed_rpm);
    b.add("boost_speed_3_rpm", 3.0 * ov.meter_speed_rpm);
    b.add("fill_time_s", fill_time_s(g.fill_zone_deg * deg, omega));
    b.add("rim_speed_m_s", omega * radius_m);
    b.add("limit_rim_speed_m_s", edge_drop_limit_speed_m_s(1e-3 * g.cell_length_mm, d0));
    b.flight(p.release, ov.planter_speed_m_s, omega * radius_m);
}

void check_device(Checker& c, const HorizontalDiscParams& p, const DeviceScene& scene) {
    const std::string b = "/horizontal_disc";
    c.range(b + "/geometry/cells", p.geometry.cells, 1, 200);
    c.positive(b + "/geometry/cell_radius_mm", p.geometry.cell_radius_mm);
    c.positive(b + "/geometry/cell_length_mm", p.geometry.cell_length_mm);
    c.range(b + "/geometry/fill_zone_deg", p.geometry.fill_zone_deg, 1.0, 300.0);
    if (scene.compensation.mode == CompensationMode::self &&
        !fill_zone_clear_of_boost(p.geometry.fill_zone_centre_pitches, p.geometry.fill_zone_deg,
                                  p.geometry.cells))
        c.fail(b + "/geometry/fill_zone_centre_pitches",
               "the fill zone must end at least 3 pitches before the outlet for "
               "self-compensation");
    c.operating(b, p.operating.point, std::max(p.geometry.cells, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
}

bool boost_clear_of_fill(const HorizontalDiscParams&) {
    return true; // checked with its geometry (check_device), where the path names the field
}

void device_not_modelled(NotModelledList& l, const HorizontalDiscParams& p,
                         const DeviceScene& scene) {
    const HorizontalDiscParams& d = published_defaults().horizontal_disc;
    const HorizontalDiscGeometry& g = p.geometry;
    if (scene.compensation.mode != CompensationMode::self)
        l.add("/scene/geometry/fill_zone_centre_pitches",
              "where the fill zone lies matters only while the meter speed changes "
              "(self-compensation); at a steady speed every cell fills alike",
              differs(g.fill_zone_centre_pitches, d.geometry.fill_zone_centre_pitches));
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_assumptions(Assumptions& a, const HorizontalDiscParams& p, const DeviceScene& scene) {
    const HorizontalDiscGeometry& g = p.geometry;
    const HorizontalDiscFillModel& f = p.fill;
    a.add("/scene/geometry/cell_radius_mm", g.cell_radius_mm, "not printed: a common maize disc");
    a.add("/scene/geometry/cell_length_mm", g.cell_length_mm,
          "not printed: holds the largest seeds (mean + 2 sd) with a little play");
    a.add("/scene/geometry/fill_zone_deg", g.fill_zone_deg,
          "not printed: the arc under the seed mass");
    // Where the zone lies sets which cells cross it under a boost (at a steady speed it is
    // listed as not modelled instead).
    if (scene.compensation.mode == CompensationMode::self)
        a.add("/scene/geometry/fill_zone_centre_pitches", g.fill_zone_centre_pitches,
              "not printed: the seed mass half a turn upstream of the outlet");
    a.add("/scene/fill/entry_efficiency", f.entry_efficiency,
          "not printed: seed layer packing 0.6 x one orientation in three that fits the cell");
    a.add("/scene/fill/speed_exponent", f.speed_exponent, "our reading");
    a.add("/scene/fill/extra_entry_share", f.extra_entry_share,
          "not printed: the first seed covers most of the opening");
    a.text("room for a second seed",
           "seeds as volume-equivalent spheres of their class shape in a cell 1.05 x the largest "
           "diameter wide and 0.75 x the mean diameter deep; a second seed stays when it lies "
           "below the disc top",
           "the cell section is not printed: the dem_coarse builder's, which the shipped "
           "calibration is fitted to");
    a.text("Dan Yu 508 sizes", "11.5 x 8.5 x 5.0 mm, sd 0.8 mm",
           "only the 1000-seed mass is printed; sizes of the generic dent maize row");
    a.add("/scene/release/drop_height_m", p.release.drop_height_m,
          "not printed: the no-till unit's seed tube");
    a.add("/scene/release/release_angle_deg", p.release.release_angle_deg, "not printed");
    a.release(p.release, "our reading: the seed leaves at the cell speed");
}

} // namespace sowsim::analytic::device_model
