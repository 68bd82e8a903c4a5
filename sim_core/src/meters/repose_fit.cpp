// The angle-of-repose read-out: the heap's surface profile per azimuth sector and a least-squares
// line through it.
//
// The surface point of a radial bin is the top (z + radius) of its highest sphere, placed at that
// sphere's own radius rather than at the bin centre, so a surface whose spheres sit on a straight
// generatrix gives collinear points and the fit returns its slope exactly. The foot is where,
// walking out from the sector's highest point, the surface first falls below foot_height_d
// diameters (one layer of seeds lying on the plate stands ~1 d; stray seeds that rolled away are
// not a heap). Apex and foot are left out as dem_verification.md asks, since the apex is rounded
// by the last seeds that slid off and the foot by those that rolled out. The angle is the line
// through the fitted points of all sectors together; the sectors' own lines give its spread.
#include "sowsim/meters/angle_of_repose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace sowsim::meters {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

Result<void> check(std::span<const dem::Vec3> centres, std::span<const double> radii,
                   const dem::Vec3& axis, double d, const ReposeFitOptions& o) {
    auto bad = [](const char* path, std::string msg) -> Result<void> {
        return Error::at(ErrorCode::invalid_value, path, std::move(msg));
    };
    if (centres.size() != radii.size())
        return bad("/fit/radii", "fit_repose_angle: " + std::to_string(centres.size()) +
                                     " centres but " + std::to_string(radii.size()) + " radii");
    if (centres.empty())
        return bad("/fit/centres", "fit_repose_angle: no spheres to read a heap from");
    if (!axis.allFinite())
        return bad("/fit/axis_m", "fit_repose_angle: the heap axis must be finite");
    if (!(d > 0.0) || !std::isfinite(d))
        return bad("/fit/seed_diameter_m", "fit_repose_angle: seed_diameter_m must be positive");
    if (o.azimuth_sectors < 1 || o.azimuth_sectors > 360)
        return bad("/fit/azimuth_sectors", "azimuth_sectors must be in 1..360");
    if (!(o.bin_width_d > 0.0) || !std::isfinite(o.bin_width_d))
        return bad("/fit/bin_width_d", "bin_width_d must be positive");
    if (!(o.apex_exclusion_d >= 0.0) || !(o.base_exclusion_d >= 0.0) ||
        !std::isfinite(o.apex_exclusion_d) || !std::isfinite(o.base_exclusion_d))
        return bad("/fit/apex_exclusion_d", "apex_exclusion_d and base_exclusion_d must be >= 0");
    if (!(o.foot_height_d >= 0.0) || !std::isfinite(o.foot_height_d))
        return bad("/fit/foot_height_d", "foot_height_d must be >= 0");
    if (o.min_points < 2)
        return bad("/fit/min_points", "min_points must be >= 2 (a line needs two points)");
    for (std::size_t i = 0; i < centres.size(); ++i)
        if (!centres[i].allFinite() || !(radii[i] > 0.0) || !std::isfinite(radii[i]))
            return bad("/fit/centres", "fit_repose_angle: sphere " + std::to_string(i) +
                                           " has a non-finite centre or a radius <= 0");
    return {};
}

struct Bin {
    bool filled = false;
    double r = 0.0;
    double top = 0.0;
};

} // namespace

Result<ReposeFit> fit_repose_angle(std::span<const dem::Vec3> centres_m,
                                   std::span<const double> radii_m, const dem::Vec3& axis_m,
                                   double seed_diameter_m, const ReposeFitOptions& o) {
    if (auto ok = check(centres_m, radii_m, axis_m, seed_diameter_m, o); !ok)
        return ok.take_error();
    const double d = seed_diameter_m;
    const double w = o.bin_width_d * d;
    const int sectors = o.azimuth_sectors;
    const double sector_rad = 2.0 * std::numbers::pi / sectors;

    std::vector<std::vector<Bin>> bins(static_cast<std::size_t>(sectors));
    ReposeFit fit;
    for (std::size_t i = 0; i < centres_m.size(); ++i) {
        const dem::Vec3 p = centres_m[i] - axis_m;
        const double r = std::hypot(p.x(), p.y());
        double az = std::atan2(p.y(), p.x());
        if (az < 0.0)
            az += 2.0 * std::numbers::pi;
        const int s = std::min(sectors - 1, static_cast<int>(az / sector_rad));
        const auto k = static_cast<std::size_t>(r / w);
        auto& row = bins[static_cast<std::size_t>(s)];
        if (row.size() <= k)
            row.resize(k + 1);
        const double top = p.z() + radii_m[i];
        fit.heap_height_m = std::max(fit.heap_height_m, top);
        if (!row[k].filled || top > row[k].top)
            row[k] = {true, r, top};
    }

    double foot_sum = 0.0, angle_sum = 0.0;
    std::vector<double> angles;
    std::vector<std::pair<double, double>> pooled; // every fitted sector's points (r, z)
    for (int s = 0; s < sectors; ++s) {
        const auto& row = bins[static_cast<std::size_t>(s)];
        for (const Bin& b : row)
            if (b.filled)
                fit.surface.push_back({s, b.r, b.top});
        std::size_t apex = row.size();
        for (std::size_t k = 0; k < row.size(); ++k)
            if (row[k].filled && (apex == row.size() || row[k].top > row[apex].top))
                apex = k;
        const double az_deg = (s + 0.5) * sector_rad * kDegPerRad;
        auto skip = [&](const std::string& why) {
            ++fit.sectors_not_fitted;
            fit.note += (fit.note.empty() ? "" : "; ") + std::string("sector at ") +
                        std::to_string(static_cast<int>(std::lround(az_deg))) + " deg: " + why;
        };
        if (apex == row.size() || row[apex].top < o.foot_height_d * d) {
            skip("no heap (surface under " + std::to_string(o.foot_height_d) + " d)");
            continue;
        }
        // Empty bins are stepped over: near the axis a sector's bins are narrower than a seed.
        std::size_t last = apex;
        for (std::size_t k = apex + 1; k < row.size(); ++k) {
            if (!row[k].filled)
                continue;
            if (row[k].top < o.foot_height_d * d)
                break;
            last = k;
        }
        const double foot = static_cast<double>(last + 1) * w;
        foot_sum += foot;
        const double r_from = row[apex].r + o.apex_exclusion_d * d;
        const double r_to = foot - o.base_exclusion_d * d;
        double sr = 0.0, sz = 0.0;
        int n = 0;
        for (std::size_t k = apex; k <= last; ++k)
            if (row[k].filled && row[k].r >= r_from && row[k].r <= r_to) {
                sr += row[k].r;
                sz += row[k].top;
                ++n;
            }
        if (n < o.min_points) {
            skip(std::to_string(n) + " surface points between the apex and foot exclusions (" +
                 std::to_string(o.min_points) + " needed)");
            continue;
        }
        const double rm = sr / n, zm = sz / n;
        double srr = 0.0, srz = 0.0;
        for (std::size_t k = apex; k <= last; ++k)
            if (row[k].filled && row[k].r >= r_from && row[k].r <= r_to) {
                srr += (row[k].r - rm) * (row[k].r - rm);
                srz += (row[k].r - rm) * (row[k].top - zm);
            }
        if (!(srr > 0.0)) {
            skip("surface points all at one radius");
            continue;
        }
        const double slope = srz / srr;
        double ss = 0.0;
        for (std::size_t k = apex; k <= last; ++k)
            if (row[k].filled && row[k].r >= r_from && row[k].r <= r_to) {
                const double e = row[k].top - (zm + slope * (row[k].r - rm));
                ss += e * e;
                pooled.emplace_back(row[k].r, row[k].top);
            }
        ReposeSectorFit f;
        f.azimuth_deg = az_deg;
        f.angle_deg = std::atan(-slope) * kDegPerRad;
        f.points = n;
        f.r_from_m = r_from;
        f.r_to_m = r_to;
        f.foot_radius_m = foot;
        f.rms_residual_m = std::sqrt(ss / n);
        fit.sectors.push_back(f);
        angles.push_back(f.angle_deg);
        angle_sum += f.angle_deg;
    }
    fit.foot_radius_m = foot_sum / sectors;
    if (fit.foot_radius_m > 0.0)
        fit.height_angle_deg = std::atan(fit.heap_height_m / fit.foot_radius_m) * kDegPerRad;
    if (!angles.empty()) {
        const double mean = angle_sum / static_cast<double>(angles.size());
        fit.sector_mean_angle_deg = mean;
        double v = 0.0;
        for (double a : angles)
            v += (a - mean) * (a - mean);
        fit.angle_sd_deg =
            angles.size() > 1 ? std::sqrt(v / static_cast<double>(angles.size() - 1)) : 0.0;
        // One line through the points of every fitted sector: a sector holds a handful of points
        // on a surface rough by a seed radius, so its own slope scatters by several degrees
        // (the sector spread above); the pooled line averages that roughness out.
        double pr = 0.0, pz = 0.0;
        for (const auto& [r, z] : pooled) {
            pr += r;
            pz += z;
        }
        pr /= static_cast<double>(pooled.size());
        pz /= static_cast<double>(pooled.size());
        double prr = 0.0, prz = 0.0;
        for (const auto& [r, z] : pooled) {
            prr += (r - pr) * (r - pr);
            prz += (r - pr) * (z - pz);
        }
        fit.angle_deg = std::atan(-prz / prr) * kDegPerRad;
        fit.pooled_points = static_cast<int>(pooled.size());
    }
    return fit;
}

} // namespace sowsim::meters
