// Seeds as multi-sphere clumps fitted in code (no tables of hand-placed spheres).
//
// The analytic shapes (semi-axes a = L/2, b = W/2, c = T/2; frame L along x, W along y, T along z):
//   ellipsoid, tuber_whole  the ellipsoid a x b x c, V = 4/3 pi a b c.
//   kidney                  an ellipsoid with a dent pressed into its +y flank (kidney_clump.hpp,
//                           which also places its clump: a spine and a ring inside the outline).
//   flat_kernel, round_     an ellipsoid whose thickness grows linearly towards the crown (+x):
//   kernel                  |z| <= c_w (1 + beta u) sqrt(1 - u^2 - v^2), u = x/a, v = y/b. The
//                           beta term integrates to zero, so V = 4/3 pi a b c_w, with c_w chosen
//                           so that the thickest section is T: c_w = c / M(beta),
//                           M(beta) = max_u (1 + beta u) sqrt(1 - u^2).
//   tuber_cut               half an ellipsoid lying on its cut face: 0 <= z' <= T sqrt(1-u^2-v^2),
//                           V = 2/3 pi a b T.
//
// The clump: columns of spheres along x (pairs at +/- y, or one row when W ~ T), their radii and
// half-widths taken from the shape's thickness and outline profiles at u = rho t (t in [-1, 1] the
// column's place along the length). rho is the one free parameter: rho = 0 gives equal spheres of
// radius T/2 (the fullest clump), rho -> 1 lets the tips taper like the shape's ends. For each rho
// the nominal semi-axes are iterated until the spheres' bounding box is L x W x T exactly; rho is
// then bisected until the union volume (dem::ClumpTemplate's integral) equals the shape's volume.
// The cut tuber's spheres all touch the plane z = -T/2 from above, so the cut face is their common
// tangent plane. The kidney (6 or more spheres, W > T) is fitted by kidney_clump's own knob the
// same way; fewer spheres, or a draw barely wider than thick, get the columns of the undented
// ellipsoid.
#include "sowsim/meters/seed_shapes.hpp"

#include "kidney_clump.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

namespace sowsim::meters {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Shape constants (our reading of "kidney-shaped", "wedge-like dent", "rounder" kernels: the
// studies print only the three sizes).
constexpr double kFlatWedge = 0.5;   // crown / tip thickness 1.67 at u = +/- 0.5 (dent kernel)
constexpr double kRoundWedge = 0.25; // rounder kernel: crown / tip 1.29 at u = +/- 0.5

constexpr double kVolumeTolerance = 0.03;
constexpr double kExtentTolerance = 0.02;
constexpr double kRhoMax = 0.97;       // tips no thinner than sqrt(1 - 0.97^2) = 0.24 of the middle
constexpr int kSearchResolution = 120; // union-volume grid while bisecting the knob
constexpr double kSearchTolerance = 1e-3; // stop bisecting within this volume error
constexpr int kFinalResolution = 400;     // the reported clump volume
constexpr int kMaxSpheres = 128;
constexpr double kPairedWidthRatio = 1.02; // W / T above which spheres go in pairs across y

struct Profile {
    double wedge = 0.0;    // beta of the thickness (1 + beta u)
    bool cut_face = false; // spheres tangent to the face z = -T/2
};

Profile profile_of(SeedShape shape) {
    switch (shape) {
    case SeedShape::flat_kernel:
        return {kFlatWedge, false};
    case SeedShape::round_kernel:
        return {kRoundWedge, false};
    case SeedShape::tuber_cut:
        return {0.0, true};
    case SeedShape::kidney:
    case SeedShape::ellipsoid:
    case SeedShape::tuber_whole:
        break;
    }
    return {};
}

double wedge_peak(double beta) {
    if (beta <= 0.0)
        return 1.0;
    // d/du [(1 + beta u) sqrt(1 - u^2)] = 0  <=>  2 beta u^2 + u - beta = 0
    const double u = (-1.0 + std::sqrt(1.0 + 8.0 * beta * beta)) / (4.0 * beta);
    return (1.0 + beta * u) * std::sqrt(1.0 - u * u);
}

double shape_volume(SeedShape shape, const SeedSize& s) {
    const double a = s.length_m / 2.0, b = s.width_m / 2.0, c = s.thickness_m / 2.0;
    const Profile p = profile_of(shape);
    switch (shape) {
    case SeedShape::kidney:
        return detail::kidney_volume_m3(s);
    case SeedShape::flat_kernel:
    case SeedShape::round_kernel:
        return 4.0 / 3.0 * kPi * a * b * c / wedge_peak(p.wedge);
    case SeedShape::tuber_cut:
        return 2.0 / 3.0 * kPi * a * b * s.thickness_m;
    case SeedShape::ellipsoid:
    case SeedShape::tuber_whole:
        break;
    }
    return 4.0 / 3.0 * kPi * a * b * c;
}

struct Layout {
    int columns = 0;
    bool paired = false;     // two spheres per column, at +/- y
    bool single_tip = false; // odd count: the -x tip column holds one sphere
    int rows = 0;            // >= 3: a grid of rows across W (thin, wide seeds); else unused
};

Layout layout_of(int spheres, const SeedSize& s) {
    if (s.width_m <= kPairedWidthRatio * s.thickness_m)
        return {spheres, false, false};
    if (spheres % 2 == 0)
        return {spheres / 2, true, false};
    return {(spheres + 1) / 2, true, true};
}

// The layouts tried in turn: the columns of pairs first, then grids of 3, 4, .. rows across W,
// which a seed much wider than thick needs (two rows of spheres no larger than T/2 leave its middle
// empty).
std::vector<Layout> candidate_layouts(int spheres, const SeedSize& s) {
    std::vector<Layout> out = {layout_of(spheres, s)};
    if (s.width_m > kPairedWidthRatio * s.thickness_m)
        for (int rows = 3; 2 * rows <= spheres; ++rows)
            if (spheres % rows == 0)
                out.push_back({spheres / rows, false, false, rows});
    return out;
}

struct Box3 {
    dem::Vec3 lo = dem::Vec3::Constant(1e300);
    dem::Vec3 hi = dem::Vec3::Constant(-1e300);
};

Box3 bounds(const std::vector<dem::ClumpSphere>& spheres) {
    Box3 b;
    for (const auto& s : spheres) {
        b.lo = b.lo.cwiseMin(s.offset_m - dem::Vec3::Constant(s.radius_m));
        b.hi = b.hi.cwiseMax(s.offset_m + dem::Vec3::Constant(s.radius_m));
    }
    return b;
}

// The free parameter of a fit, s in [0, 2]: on [0, 1] the tips taper (rho = s rho_tip, equal
// spacing); on [1, 2] the tips keep rho_tip and the inner columns gather towards the middle
// (spacing exponent 1 .. kSpacingMax), for short, thick seeds whose equal spacing overfills.
// rho_tip = sqrt(1 - c^2/a^2) is the chain whose end sphere is the osculating sphere of an
// ellipse a x c (radius c^2/a), the natural thinnest tip.
struct Knobs {
    double rho = 0.0;
    double spacing = 1.0;
};
constexpr double kSpacingMax = 4.0;

Knobs knobs_at(double s, const SeedSize& size) {
    const double ca = size.thickness_m / size.length_m;
    const double rho_tip = std::min(kRhoMax, std::sqrt(std::max(0.0, 1.0 - ca * ca)));
    if (s <= 1.0)
        return {s * rho_tip, 1.0};
    return {rho_tip, 1.0 + (std::min(s, 2.0) - 1.0) * (kSpacingMax - 1.0)};
}

// Spheres for one set of knobs and nominal semi-axes.
std::vector<dem::ClumpSphere> place(const Layout& layout, const Profile& p, const Knobs& knobs,
                                    const dem::Vec3& nominal) {
    const int n = layout.columns;
    std::vector<double> t(n), h(n), w(n);
    double h_max = 0.0, w_max = 0.0;
    for (int k = 0; k < n; ++k) {
        const double even = n == 1 ? 0.0 : -1.0 + 2.0 * k / (n - 1);
        t[k] = std::copysign(std::pow(std::abs(even), knobs.spacing), even);
        const double u = knobs.rho * t[k];
        w[k] = std::sqrt(std::max(0.0, 1.0 - u * u));
        h[k] = w[k] * (1.0 + p.wedge * u);
        h_max = std::max(h_max, h[k]);
        w_max = std::max(w_max, w[k]);
    }
    std::vector<double> r(n), y(n);
    for (int k = 0; k < n; ++k) {
        const double half_width = nominal.y() * w[k] / w_max;
        r[k] = std::min(nominal.z() * h[k] / h_max, half_width);
        y[k] = layout.paired ? half_width - r[k] : 0.0;
    }
    const double reach = nominal.x() - 0.5 * (r.front() + r.back());
    std::vector<dem::ClumpSphere> out;
    out.reserve(2 * n);
    if (layout.rows >= 3) {
        // Rows across W at v in [-1, 1]; each sphere's radius follows the thickness of the section
        // across W as well (ellipse b x c: rho_y = sqrt(1 - c^2/b^2), the outer rows' spheres the
        // osculating circles), and every row reaches the half-width of its column.
        const int m = layout.rows;
        const double cb = nominal.z() / nominal.y();
        const double rho_y = std::min(kRhoMax, std::sqrt(std::max(0.0, 1.0 - cb * cb)));
        for (int k = 0; k < n; ++k) {
            const double x = reach * t[k];
            const double half_width = nominal.y() * w[k] / w_max;
            for (int j = 0; j < m; ++j) {
                const double v = -1.0 + 2.0 * j / (m - 1);
                const double g = std::sqrt(std::max(0.0, 1.0 - rho_y * rho_y * v * v));
                const double rk = std::min(nominal.z() * h[k] / h_max * g, half_width);
                const double z = p.cut_face ? rk - nominal.z() : 0.0;
                out.push_back({dem::Vec3(x, v * (half_width - rk), z), rk});
            }
        }
        return out;
    }
    for (int k = 0; k < n; ++k) {
        const double x = reach * t[k];
        const double z = p.cut_face ? r[k] - nominal.z() : 0.0;
        if (layout.paired && !(layout.single_tip && k == 0)) {
            out.push_back({dem::Vec3(x, y[k], z), r[k]});
            out.push_back({dem::Vec3(x, -y[k], z), r[k]});
        } else {
            out.push_back({dem::Vec3(x, 0.0, z), r[k]});
        }
    }
    return out;
}

// The spheres for one set of knobs, the bounding box iterated to L x W x T, centred on the origin.
std::vector<dem::ClumpSphere> shaped(const Layout& layout, const Profile& p, const Knobs& knobs,
                                     const SeedSize& s) {
    const dem::Vec3 target(s.length_m / 2.0, s.width_m / 2.0, s.thickness_m / 2.0);
    dem::Vec3 nominal = target;
    std::vector<dem::ClumpSphere> spheres;
    for (int it = 0; it < 200; ++it) {
        spheres = place(layout, p, knobs, nominal);
        const Box3 b = bounds(spheres);
        const dem::Vec3 half = 0.5 * (b.hi - b.lo);
        const dem::Vec3 ratio = target.cwiseQuotient(half);
        nominal = nominal.cwiseProduct(ratio);
        if ((ratio.array() - 1.0).abs().maxCoeff() < 1e-13)
            break;
    }
    spheres = place(layout, p, knobs, nominal);
    const Box3 b = bounds(spheres);
    const dem::Vec3 centre = 0.5 * (b.lo + b.hi);
    for (auto& sp : spheres)
        sp.offset_m -= centre;
    return spheres;
}

bool extents_ok(const std::vector<dem::ClumpSphere>& spheres, const SeedSize& s);

double union_volume(const std::vector<dem::ClumpSphere>& spheres, int resolution) {
    auto t = dem::ClumpTemplate::create(spheres, 1.0, resolution);
    return t.ok() ? t->volume_m3() : 0.0;
}

std::string describe(SeedShape shape, const SeedSize& s) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s seed %.2f x %.2f x %.2f mm", to_string(shape),
                  s.length_m * 1e3, s.width_m * 1e3, s.thickness_m * 1e3);
    return buf;
}

// One way to place a seed's spheres: the clump at a knob in [0, knob_max], its union volume
// falling along the knob (knob 0 the fullest).
struct Candidate {
    std::function<std::vector<dem::ClumpSphere>(double)> at;
    double knob_max = 1.0;
};

// The kidney of 6 or more spheres wider than thick is a spine and a ring inside its outline
// (kidney_clump.hpp) and nothing else, so that its footprint is never its bounding box; other
// shapes, and the kidney with fewer spheres or barely wider than thick, take the columns of
// pairs first, then grids of rows.
std::vector<Candidate> candidates(SeedShape shape, const SeedSize& s, int spheres) {
    if (shape == SeedShape::kidney && spheres >= 6 && s.width_m > kPairedWidthRatio * s.thickness_m)
        return {{[s, spheres](double knob) { return detail::kidney_clump(s, spheres, 1.0 - knob); },
                 1.0}};
    std::vector<Candidate> out;
    const Profile p = profile_of(shape);
    for (const Layout& layout : candidate_layouts(spheres, s))
        if (layout.columns >= 2)
            out.push_back(
                {[layout, p, s](double knob) { return shaped(layout, p, knobs_at(knob, s), s); },
                 2.0});
    return out;
}

// Volume of the fullest clump (knob 0) relative to the shape's, the best over the candidates:
// below 1 the count is too small.
double fullest_ratio(SeedShape shape, const SeedSize& s, int spheres, double volume) {
    double best = 0.0;
    for (const Candidate& c : candidates(shape, s, spheres))
        best = std::max(best, union_volume(c.at(0.0), kSearchResolution) / volume);
    return best;
}

bool extents_ok(const std::vector<dem::ClumpSphere>& spheres, const SeedSize& s) {
    const Box3 b = bounds(spheres);
    const dem::Vec3 e = b.hi - b.lo;
    return std::abs(e.x() / s.length_m - 1.0) <= kExtentTolerance &&
           std::abs(e.y() / s.width_m - 1.0) <= kExtentTolerance &&
           std::abs(e.z() / s.thickness_m - 1.0) <= kExtentTolerance;
}

std::string normalised(std::string_view name) {
    std::string out;
    out.reserve(name.size());
    for (char ch : name)
        out.push_back(ch == ' ' || ch == '-'
                          ? '_'
                          : static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
    return out;
}

Result<void> check_size(const SeedSize& size) {
    const double l = size.length_m, w = size.width_m, t = size.thickness_m;
    if (!(std::isfinite(l) && std::isfinite(w) && std::isfinite(t)) || !(t > 0.0) || !(w >= t) ||
        !(l >= w))
        return Error::at(ErrorCode::invalid_value, "/size",
                         "seed sizes must be positive and ordered L >= W >= T, got " +
                             std::to_string(l) + " x " + std::to_string(w) + " x " +
                             std::to_string(t) + " m");
    return {};
}

} // namespace

const char* to_string(SeedShape shape) {
    switch (shape) {
    case SeedShape::ellipsoid:
        return "ellipsoid";
    case SeedShape::kidney:
        return "kidney";
    case SeedShape::flat_kernel:
        return "flat_kernel";
    case SeedShape::round_kernel:
        return "round_kernel";
    case SeedShape::tuber_whole:
        return "tuber_whole";
    case SeedShape::tuber_cut:
        return "tuber_cut";
    }
    return "ellipsoid";
}

SeedShape shape_of_class(std::string_view class_name) {
    // Both spellings: the scene's wire names (seeds_map.cpp) and the analytic populations' class
    // names (analytic/seeds.cpp), which is what a typed scene carries.
    struct Row {
        const char* name;
        SeedShape shape;
    };
    static constexpr std::array<Row, 18> rows = {{
        {"ginseng_stratified", SeedShape::kidney},
        {"maize_flat_large", SeedShape::flat_kernel},
        {"flat_large", SeedShape::flat_kernel},
        {"maize_flat_small", SeedShape::flat_kernel},
        {"flat_small", SeedShape::flat_kernel},
        {"maize_round_large", SeedShape::round_kernel},
        {"round_large", SeedShape::round_kernel},
        {"maize_round_small", SeedShape::round_kernel},
        {"round_small", SeedShape::round_kernel},
        {"maize_dan_yu_508", SeedShape::flat_kernel}, // a dent hybrid
        {"dan_yu_508", SeedShape::flat_kernel},
        {"potato_whole", SeedShape::tuber_whole},
        {"whole_tuber", SeedShape::tuber_whole},
        {"potato_cut_in_2", SeedShape::tuber_cut},
        {"cut_in_2", SeedShape::tuber_cut},
        {"potato_cut_in_3", SeedShape::tuber_cut},
        {"cut_in_3", SeedShape::tuber_cut},
        {"custom", SeedShape::ellipsoid},
    }};
    const std::string key = normalised(class_name);
    for (const auto& row : rows)
        if (key == row.name)
            return row.shape;
    return SeedShape::ellipsoid;
}

Result<SeedClumpFit> fit_seed_clump(SeedShape shape, const SeedSize& size, int spheres) {
    if (auto ok = check_size(size); !ok)
        return ok.take_error();
    if (spheres < 1 || spheres > kMaxSpheres)
        return Error::at(ErrorCode::invalid_value, "/spheres",
                         "spheres per seed must be 1.." + std::to_string(kMaxSpheres) + ", got " +
                             std::to_string(spheres));

    SeedClumpFit fit;
    fit.shape_volume_m3 = shape_volume(shape, size);
    if (spheres == 1) {
        const double r = std::cbrt(3.0 * fit.shape_volume_m3 / (4.0 * kPi));
        fit.spheres = {{dem::Vec3::Zero(), r}};
        fit.clump_volume_m3 = 4.0 / 3.0 * kPi * r * r * r;
        return fit;
    }

    const double target = fit.shape_volume_m3;
    auto too_few = [&](double ratio) {
        int need = spheres + 1;
        while (need <= kMaxSpheres &&
               fullest_ratio(shape, size, need, target) < 1.0 - 0.5 * kVolumeTolerance)
            ++need;
        char pct[32];
        std::snprintf(pct, sizeof pct, "%.1f", 100.0 * ratio);
        return Error::at(ErrorCode::invalid_value, "/spheres",
                         describe(shape, size) + ": " + std::to_string(spheres) +
                             " spheres no larger than T/2 fill at most " + pct +
                             " % of the shape's volume within its extents; use at least " +
                             std::to_string(need) + " spheres");
    };

    // The first candidate that meets the tolerances wins.
    double best_full = 0.0, overfill = 0.0;
    for (const Candidate& c : candidates(shape, size, spheres)) {
        auto volume_at = [&](double knob) { return union_volume(c.at(knob), kSearchResolution); };
        const double v_full = volume_at(0.0);
        best_full = std::max(best_full, v_full / target);
        if (v_full < target * (1.0 - 0.5 * kVolumeTolerance))
            continue;
        // Bisection along the knob path (the union volume falls along it).
        double knob = 0.0;
        if (v_full > target) {
            double lo = 0.0, hi = c.knob_max;
            if (volume_at(hi) > target) {
                knob = hi; // the thinnest, most gathered clump; the check below decides
            } else {
                for (int it = 0; it < 30; ++it) {
                    knob = 0.5 * (lo + hi);
                    const double v = volume_at(knob);
                    if (std::abs(v / target - 1.0) < kSearchTolerance)
                        break;
                    (v > target ? lo : hi) = knob;
                }
            }
        }
        auto spheres_fit = c.at(knob);
        const double volume = union_volume(spheres_fit, kFinalResolution);
        const double err = volume / target - 1.0;
        if (std::abs(err) <= kVolumeTolerance && extents_ok(spheres_fit, size)) {
            fit.spheres = std::move(spheres_fit);
            fit.clump_volume_m3 = volume;
            return fit;
        }
        if (overfill == 0.0 || std::abs(err) < std::abs(overfill))
            overfill = err;
    }
    if (overfill == 0.0)
        return too_few(best_full);
    char pct[32];
    std::snprintf(pct, sizeof pct, "%+.1f", 100.0 * overfill);
    return Error::at(ErrorCode::invalid_value, "/spheres",
                     describe(shape, size) + ": " + std::to_string(spheres) +
                         " spheres miss the shape's volume by " + pct +
                         " % or its extents even with the thinnest, most gathered tips (spheres "
                         "no larger than T/2 overfill short thick seeds at high counts): use "
                         "fewer spheres (6..12 fit every preset class at its mean size)");
}

Result<SeedClumpFit> fit_thickness_clump(SeedShape shape, const SeedSize& size, int spheres) {
    if (auto ok = check_size(size); !ok)
        return ok.take_error();
    if (spheres < 2 || spheres > 3)
        return Error::at(ErrorCode::invalid_value, "/spheres",
                         "a clump of spheres of the seed's thickness has 2 or 3 spheres, got " +
                             std::to_string(spheres));
    const double r = 0.5 * size.thickness_m;
    const double x = 0.5 * size.length_m - r, y = 0.5 * size.width_m - r;
    SeedClumpFit fit;
    fit.shape_volume_m3 = shape_volume(shape, size);
    fit.spheres = {{dem::Vec3(-x, 0.0, 0.0), r}};
    if (spheres == 2)
        fit.spheres.push_back({dem::Vec3(x, 0.0, 0.0), r});
    else if (y > kExtentTolerance * r)
        fit.spheres.insert(fit.spheres.end(),
                           {{dem::Vec3(x, y, 0.0), r}, {dem::Vec3(x, -y, 0.0), r}});
    else // W is T: across the width there is room for one sphere only
        fit.spheres.insert(fit.spheres.end(),
                           {{dem::Vec3::Zero(), r}, {dem::Vec3(x, 0.0, 0.0), r}});
    // A seed as long as it is thick is one sphere: coincident spheres would double its contacts.
    std::vector<dem::ClumpSphere> distinct;
    for (const auto& sp : fit.spheres) {
        bool seen = false;
        for (const auto& d : distinct)
            seen = seen || (d.offset_m - sp.offset_m).norm() < 1e-3 * r;
        if (!seen)
            distinct.push_back(sp);
    }
    fit.spheres = std::move(distinct);
    fit.clump_volume_m3 = fit.spheres.size() == 1 ? 4.0 / 3.0 * kPi * r * r * r
                                                  : union_volume(fit.spheres, kFinalResolution);
    return fit;
}

Result<SeedClumpFit> fit_seed_clump_near(SeedShape shape, const SeedSize& size, int spheres,
                                         int max_spheres) {
    auto first = fit_seed_clump(shape, size, spheres);
    const bool count_error = !first.ok() && !first.error().fields.empty() &&
                             first.error().fields.front().path == "/spheres";
    const int cap = std::clamp(max_spheres, 2, kMaxSpheres);
    if (first.ok() || spheres < 2 || spheres > cap || !count_error)
        return first;
    // Nearest counts first, more before fewer (a thin seed needs more, a short thick one fewer);
    // counts whose fullest clump cannot hold the volume are skipped without a full fit.
    const double volume = shape_volume(shape, size);
    for (int step = 1; step < cap; ++step) {
        for (int n : {spheres + step, spheres - step}) {
            if (n < 2 || n > cap)
                continue;
            if (n > spheres && fullest_ratio(shape, size, n, volume) < 1.0 - 0.5 * kVolumeTolerance)
                continue;
            auto fit = fit_seed_clump(shape, size, n);
            if (fit.ok())
                return fit;
        }
        if (spheres + step >= cap && spheres - step < 2)
            break;
    }
    return first;
}

double seed_density_kg_m3(const SeedClumpFit& fit, double mass_kg) {
    return fit.clump_volume_m3 > 0.0 ? mass_kg / fit.clump_volume_m3 : 0.0;
}

} // namespace sowsim::meters
