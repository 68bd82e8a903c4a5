// Horizontal disc meter (devices.md §3, no-till maize): a horizontal disc with `cells` through
// cells on the cell radius turns over a stationary base plate; the seed mass sits in a hopper over
// the fill zone (the disc is the hopper bottom there); a cutoff at the downstream end of the fill
// zone strips the seeds that ride on top of a filled cell; at the outlet the base plate has a
// hole under the cell path, the seed drops through it into the start of the seed tube.
//
// Frame: disc axis = world z through the origin, disc bottom face at z = 0 on the base plate,
// top face at z = h. The disc turns at +omega about +z. The fill zone is centred on -x (angle pi),
// so the outlet is at pi + fill_zone_centre_pitches pitches and the axis-aligned insertion box
// sits inside the hopper for any geometry.
//
// The study prints only the cell count, so the cross-section is ours and reported in
// `dimensions` (a reading, for the coarse level's one volume-equivalent sphere of diameter d, the
// class shape's volume): the cell length along the rim is the scene's; the cell width (radial) is
// 1.05 x the largest d that occurs (d at mean + 3 sd), so every seed drops in (a cell of 1.1 d
// kept the large seeds out: they rode on the cells, and with seed 42 only 17 % of the cells held
// one seed); the disc thickness (cell depth) is 0.75 d. Why so shallow: in a 13.5 mm cell a second
// seed wedged between the first and the cell's leading edge sits with its centre ~6 mm up (DEM, d ~
// 7 mm); the cutoff edge must meet it BELOW its centre, so the push lifts it back out of the cell,
// and only a cutoff edge below that height does. A seed alone in a cell then stands a quarter of
// its size proud and lifts the sprung cutoff as it passes (it meets the edge above its centre); the
// second seed, in the leading part of the cell, reaches the cutoff first and is struck off before
// the first lifts it. The cutoff: a vertical plate across the ring band at the end of the fill
// zone, lower edge 0.03 d above the disc, 45 deg off radial in plan (the held-back seeds slide
// inwards along it), sprung upward (preload 1 N, 2000 N/m, lift <= 0.3 d; a preload of 3 N crushed
// a seed past the overlap guard at G x 0.05). Guard rings at the hopper radii run all the way
// round, so a struck-off seed that left the hopper stays on the disc until it reaches a cell or the
// hopper again; at dem_coarse the inner one is, over the fill arc and the cutoff, a floor sloping
// 45 deg up and inward from its foot (k_funnel_slope_deg: a vertical ring there propped seed
// arches over the cells). A knockout over the outlet pushes what the cell holds down through the
// hole (two softened seeds squeezed end to end into a cell otherwise ride round for ever, held by
// friction on the end walls).
// A multi-sphere level (GeometryOptions::spheres_per_seed > 1, dem_fine) sizes the cell for the
// clump's real dimensions: the seed stands on edge in the cell (L along the scene's cell length, T
// across), so the width is 1.05 x the largest T (mean + 3 sd) and the depth the mean W (an
// edge-drop plate: the mean kernel on edge lies flush with the disc top); the cutoff clears 0.03 W
// and lifts far enough for the widest W, on a softer spring (0.3 N + 300 N/m: the clump's ~1 mm
// tip spheres reach the overlap guard at a tenth of the sphere's force), giving way 45 deg off
// vertical downstream (a kernel its cell drives into the face opens it).
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include "sowsim/analytic/disc_cell_section.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/analytic/seeds.hpp"
#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace sowsim::meters {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_step_rad = 3.0 * pi / 180.0; // mesh angular resolution
// The fastest operating point of the study (devices.md §3: v_m 3..7 km/h, L 15..25 cm), for which
// the outlet hole is sized.
constexpr double k_fastest_planter_kmh = 7.0;
constexpr double k_shortest_spacing_m = 0.15;
using Soup = std::vector<std::array<Vec3, 3>>;

Vec3 polar(double r, double phi, double z) {
    return {r * std::cos(phi), r * std::sin(phi), z};
}

void quad(Soup& s, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    s.push_back({a, b, c});
    s.push_back({a, c, d});
}

// Angles from a to b (b > a) in equal steps no longer than max_step_rad; a included, b not.
void subdivide(std::vector<double>& out, double a, double b, int min_parts = 1) {
    const int n = std::max(min_parts, static_cast<int>(std::ceil((b - a) / max_step_rad)));
    for (int k = 0; k < n; ++k)
        out.push_back(a + (b - a) * k / n);
}

// An angular interval of a polar grid and whether it lies inside an opening.
struct Span {
    double a0, a1;
    bool open;
};

// One turn split at the openings [c_k - half, c_k + half]; spans in increasing angle.
std::vector<Span> polar_spans(const std::vector<double>& centres, double half,
                              bool flat_gaps = false) {
    std::vector<double> c = centres;
    std::sort(c.begin(), c.end());
    std::vector<Span> spans;
    const std::size_t n = c.size();
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<double> in, gap;
        subdivide(in, c[i] - half, c[i] + half, 2);
        in.push_back(c[i] + half);
        for (std::size_t k = 0; k + 1 < in.size(); ++k)
            spans.push_back({in[k], in[k + 1], true});
        const double next = (i + 1 < n ? c[i + 1] : c[0] + 2.0 * pi) - half;
        if (flat_gaps)
            gap.push_back(c[i] + half);
        else
            subdivide(gap, c[i] + half, next);
        gap.push_back(next);
        for (std::size_t k = 0; k + 1 < gap.size(); ++k)
            spans.push_back({gap[k], gap[k + 1], false});
    }
    return spans;
}

// Annular plate at height z over radial band edges r[0..3]; band 1 is left open where the span is.
void plate(Soup& s, const std::vector<Span>& spans, const std::array<double, 4>& r, double z) {
    for (const Span& sp : spans)
        for (int b = 0; b < 3; ++b) {
            if (b == 1 && sp.open)
                continue;
            quad(s, polar(r[b], sp.a0, z), polar(r[b + 1], sp.a0, z), polar(r[b + 1], sp.a1, z),
                 polar(r[b], sp.a1, z));
        }
}

void arc_wall(Soup& s, double r, double a0, double a1, double z0, double z1) {
    std::vector<double> a;
    subdivide(a, a0, a1);
    a.push_back(a1);
    for (std::size_t k = 0; k + 1 < a.size(); ++k)
        quad(s, polar(r, a[k], z0), polar(r, a[k + 1], z0), polar(r, a[k + 1], z1),
             polar(r, a[k], z1));
}

// A conical band between radius r_top at z_top and r_bottom at z_bottom over [a0, a1].
void slanted_band(Soup& s, double r_top, double r_bottom, double a0, double a1, double z_top,
                  double z_bottom) {
    std::vector<double> a;
    subdivide(a, a0, a1);
    a.push_back(a1);
    for (std::size_t k = 0; k + 1 < a.size(); ++k)
        quad(s, polar(r_bottom, a[k], z_bottom), polar(r_bottom, a[k + 1], z_bottom),
             polar(r_top, a[k + 1], z_top), polar(r_top, a[k], z_top));
}

void radial_wall(Soup& s, double phi, double r0, double r1, double z0, double z1) {
    quad(s, polar(r0, phi, z0), polar(r1, phi, z0), polar(r1, phi, z1), polar(r0, phi, z1));
}

Result<geometry::TriangleMesh> mesh_of(const Soup& soup, const char* what) {
    auto m = geometry::TriangleMesh::build_from_soup(soup);
    if (!m)
        return Error{ErrorCode::internal,
                     std::string("horizontal disc ") + what + " mesh: " + m.error().message,
                     {}};
    return m;
}

double angle_mod(double a) {
    a = std::fmod(a, 2.0 * pi);
    return a < 0.0 ? a + 2.0 * pi : a;
}

// The population's size figures the cross-section is drawn from.
struct SeedFigures {
    double d_eq = 0.0;     // weighted mean volume-equivalent diameter (class shape's volume)
    double v_seed = 0.0;   // weighted mean shape volume
    double max_len = 0.0;  // largest length (mean + 3 sd)
    double d_eq_max = 0.0; // largest d_eq that occurs (mean + 3 sd)
    double w_mean = 0.0, w_max = 0.0, t_max = 0.0, l_max = 0.0; // the clump seed's own sizes
};

// Weighted mean volume-equivalent diameter, the largest d_eq that occurs (mean + 3 sd; d_eq ~
// cbrt(L W T), relative sd sqrt(sum (sd_i/mean_i)^2)/3), largest length, and the clump's W, T, L.
Result<SeedFigures> seed_figures(const analytic::SeedPopulation& seeds) {
    SeedFigures f;
    double wsum = 0.0;
    for (const auto& c : seeds.classes) {
        const double l = c.length_mm.mean * 1e-3, w = c.width_mm.mean * 1e-3,
                     t = c.thickness_mm.mean * 1e-3;
        if (!(l > 0.0 && w > 0.0 && t > 0.0))
            continue;
        // The class's shape volume (kidney, wedge, ellipsoid: seed_shapes), as the coarse
        // level's one sphere has it: d_eq = cbrt(6 V / pi).
        double sz[3] = {l, w, t};
        std::sort(sz, sz + 3, [](double a, double b) { return a > b; });
        // The sizes with their sds, largest first (L >= W >= T as seed_shapes has them).
        std::array<std::pair<double, double>, 3> ms{{{c.length_mm.mean, c.length_mm.sd},
                                                     {c.width_mm.mean, c.width_mm.sd},
                                                     {c.thickness_mm.mean, c.thickness_mm.sd}}};
        std::sort(ms.begin(), ms.end(), [](auto a, auto b) { return a.first > b.first; });
        f.w_max = std::max(f.w_max, (ms[1].first + 3.0 * ms[1].second) * 1e-3);
        f.l_max = std::max(f.l_max, (ms[0].first + 3.0 * ms[0].second) * 1e-3);
        f.t_max = std::max(f.t_max, (ms[2].first + 3.0 * ms[2].second) * 1e-3);
        f.w_mean += c.weight * ms[1].first * 1e-3;
        auto fit = fit_seed_clump(shape_of_class(c.name), SeedSize{sz[0], sz[1], sz[2]}, 1);
        if (!fit)
            return Error{fit.error().code, "seed class " + c.name + ": " + fit.error().message,
                         fit.error().fields};
        const double vol = fit.value().shape_volume_m3;
        const double d = std::cbrt(6.0 * vol / pi);
        const double rel = analytic::equivalent_diameter_relative_sd(c);
        wsum += c.weight;
        f.d_eq += c.weight * d;
        f.v_seed += c.weight * vol;
        f.max_len = std::max(f.max_len, (c.length_mm.mean + 3.0 * c.length_mm.sd) * 1e-3);
        f.d_eq_max = std::max(f.d_eq_max, d * (1.0 + 3.0 * rel));
    }
    if (!(wsum > 0.0) || !(f.d_eq > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds", "no seed class with a size");
    f.d_eq /= wsum;
    f.v_seed /= wsum;
    f.w_mean /= wsum;
    return f;
}

// Every dimension and angle the part builders share.
struct DiscLayout {
    SeedFigures seed;
    bool clump = false; // a multi-sphere level: the cell is sized for the clump on edge
    int n = 0;          // cells
    double rc = 0.0, len = 0.0, pitch = 0.0, cell_half = 0.0;
    double width = 0.0, depth_basis = 0.0, h = 0.0, chamfer = 0.0;
    double cutoff_gap = 0.0, tallest = 0.0, cutoff_lift = 0.0;
    double cutoff_preload_n = 0.0, cutoff_stiffness_n_m = 0.0;
    double layer = 0.0, hop_h = 0.0;
    bool funnel = false; // the hopper's inner side is a sloped floor, not a vertical ring
    double rci = 0.0, rco = 0.0, r0 = 0.0, r1 = 0.0, rhi = 0.0, rho = 0.0;
    double fill = 0.0, release = 0.0, fill_start = 0.0, fill_end = 0.0, sweep = 0.0;
    double hole_half = 0.0, hole_ahead = 0.0, readout_ahead = 0.0;
    double omega = 0.0, meter_speed_rpm = 0.0, design_rpm = 0.0, fall_travel = 0.0;
    double hri = 0.0, hro = 0.0, tube_top = 0.0, tube_len = 0.0;
    std::vector<double> cell_angles;
};

// The cutoff plate spans the ring band within [fill_end, fill_end + sweep], this far off
// radial with its outer end upstream, so the seeds it holds back slide inward along it.
constexpr double cutoff_plan_deg = 45.0;

// The one-sphere level's hopper: the seed mass does not stand in a vertical-walled channel over
// the cells but slides down a sloped floor onto them from the inside, as a plate hopper's floor
// leads it onto the cell ring (devices.md section 3 puts the cells under the seed mass; the slope
// is not published: 45 deg, steeper than the seed's friction angle on the steel, 24 deg at the pair
// table's mu_s 0.45, so the mass slides). Why:
// between two vertical rings 21.6 mm (2.8 d) apart a third seed wedged above the cells on the two
// rows lying beside the track, the inner ring the arch's abutment, and the bed stood still on the
// disc while runs of up to 16 cells passed empty (12.5 mm, 4 km/h; sowsim_probe_meters
// disc-frames, issue 7). A sloped floor gives no sideways hold: its push on the inner row has an
// outward and downward part, so the row slides onto the track instead of propping an arch.
constexpr double k_funnel_slope_deg = 45.0;

// The cell's cross-section and the disc thickness (see the file comment).
Result<void> cell_section(DiscLayout& L, const std::string& at) {
    const SeedFigures& f = L.seed;
    // The cross-section for the seed as the level simulates it. One sphere: width from the
    // largest d, depth from the mean d. A clump has the seed's real dimensions: it stands on edge
    // in the cell (L along the cell length, which the scene gives; T across; W up), so the width
    // is 1.05 x the largest T (mean + 3 sd). Its depth is the mean W, not the sphere's 0.75: the
    // 0.75 rule is for a second sphere wedged beside the first (the cutoff must meet it below its
    // centre), and the on-edge slot holds no second kernel beside or behind the first (2 T_mean >
    // width, L + T > the cell length). In a cell 0.75 W deep a kernel on edge stood 2.1 mm proud
    // and one on end (W along the cell, L up) 5.1 mm: the seed mass dragged over them and the
    // cutoff levered them back out (disc-cells probe, 5 km/h, 20 cm, full head: 13 of 13 cells
    // took a kernel in the fill zone, 6 lost it before the read-out, 5 of those on end). (A cell
    // for the seed lying flat, 1.05 W_max wide and 0.75 T deep, takes a kernel only within ~13
    // deg of the cell's axis in plan: Dan Yu 508 at G x 0.2, seed 42, 10 spacings, left 22 of 34
    // cells empty.)
    L.width = analytic::k_disc_cell_width_per_largest_size * (L.clump ? f.t_max : f.d_eq_max);
    L.depth_basis = L.clump ? f.w_mean : f.d_eq; // what the disc thickness scales with
    L.pitch = 2.0 * pi / L.n;
    if (!(L.rc > L.width) || !(L.len > 0.0))
        return Error::at(ErrorCode::invalid_value, at + "cell_radius_mm",
                         "the cell radius must exceed the cell width");
    if (L.n * (L.len + 1e-3) > 2.0 * pi * (L.rc - 0.5 * L.width))
        return Error::at(ErrorCode::invalid_value, at + "cell_length_mm",
                         "cells x (cell length + 1 mm) must fit on the inner cell circle");

    L.h = L.clump ? L.depth_basis // disc thickness = cell depth
                  : analytic::k_disc_sphere_cell_depth_per_mean_diameter * L.depth_basis;
    // The on-edge cell's entry is chamfered at 45 deg along its long sides, the mouth as wide as
    // the widest kernel lying flat (W_max): a kernel lying flat over the slot then rests in the
    // chamfer's V below its centre and tips onto its edge into the cell, as on a real edge-drop
    // plate, instead of bridging the slot on its two sharp edges (a flat kernel, W 8.5 mm, is
    // wider than the 7.8 mm slot, so without the chamfer only a kernel already standing on edge
    // and aligned with the slot drops in). The one-sphere cell is wider than its seed every way
    // and needs no tipping: no chamfer there.
    L.chamfer = L.clump ? std::clamp(0.5 * (f.w_max - L.width), 0.0, 0.5 * L.h) : 0.0;
    L.rci = L.rc - 0.5 * L.width;
    L.rco = L.rc + 0.5 * L.width;
    L.r0 = std::max(L.rci - 12e-3, 0.25 * L.rci);
    L.r1 = L.rco + 12e-3;
    return {};
}

// The sprung cutoff's clearance, lift and spring; the seed layer and hopper height; the rings.
void cutoff_and_hopper(DiscLayout& L) {
    const SeedFigures& f = L.seed;
    L.cutoff_gap = 0.03 * L.depth_basis; // clearance of the cutoff edge above the disc
    // A clump seated in the cell stands at most its largest size tall: on end (W along the cell,
    // L up; the 13.5 mm cell takes W 8.5 mm lengthwise), which the probe shows as often as on edge.
    L.tallest = L.clump ? std::max(f.w_max, f.l_max) : f.d_eq_max;
    // Lift of the sprung cutoff: a single seed passes under it, however it sits in the cell (the
    // tallest stands tallest - h proud and meets the edge above its centre); the sphere keeps the
    // lift its tests were tuned with.
    L.cutoff_lift = L.clump ? std::max(0.3 * f.w_mean, L.tallest - L.h) : 0.3 * f.d_eq;
    // Its spring. A clump's tip spheres (~1 mm against the one sphere's ~3.8 mm) reach the 0.25 r
    // overlap guard at about a tenth of the force (1.3 N seed on seed at G x 0.05): 1 N + 2000
    // N/m over the clump's larger lift (up to 8 N) crushed seeds between the cutoff and a filled
    // cell; 0.3 N + 300 N/m (<= 1.4 N at full lift, still ~80 seed weights) strikes a riding seed
    // off without that.
    L.cutoff_preload_n = L.clump ? 0.3 : 1.0;
    L.cutoff_stiffness_n_m = L.clump ? 300.0 : 2000.0;
    L.layer = 2.5 * f.d_eq; // seed layer kept in the hopper
    L.hop_h = L.layer + 3.5 * f.d_eq;
    // Hopper ring and guard rings. A clump's insertion sphere is half its length across: a 6 mm
    // margin round the narrow on-edge cell left an insertion box 2.8 mm wide for Dan Yu 508, so
    // the top-up placed a few seeds per chunk and the layer never built; 0.65 L_max gives it room.
    const double margin = L.clump ? std::max(6e-3, 0.65 * f.max_len) : 6e-3;
    L.rhi = L.rci - margin;
    L.rho = L.rco + margin;
    L.funnel = !L.clump;
}

// The fill zone, the cutoff's sweep, the outlet hole and the disc speed; refuses a fill zone that
// reaches the outlet.
Result<void> angles_and_outlet(DiscLayout& L, const analytic::HorizontalDiscParams& p,
                               const std::string& at) {
    const analytic::HorizontalDiscGeometry& g = p.geometry;
    L.fill = g.fill_zone_deg * pi / 180.0;
    const double centre = pi;
    L.release = centre + g.fill_zone_centre_pitches * L.pitch;
    L.fill_start = centre - 0.5 * L.fill;
    L.fill_end = centre + 0.5 * L.fill;
    L.sweep = ((L.rho - L.rhi) * std::tan(cutoff_plan_deg * pi / 180.0) + 2e-3) / L.rhi;
    L.hole_half = (0.5 * L.len + 2e-3) / L.rc; // upstream edge, from the release angle
    // Omega from the operating point (n = 1000 v_m / (60 z L) in general).
    const analytic::OperatingValues ov = analytic::operating_values(p.operating.point, L.n);
    if (!ov.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", ov.message);
    L.meter_speed_rpm = ov.meter_speed_rpm;
    L.omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    // The hole's downstream edge. A seed leaves its through cell only by falling out of it (or
    // being pushed by the knockout); until its top is below the base plate the cell's trailing
    // wall carries it on, so a seed that reaches the far edge half fallen is caught between the
    // wall and the edge (dem_fine at 7 km/h, 15 cm: a 10.9 mm tall kernel on edge needs 47 ms,
    // 17 mm of travel, and the 17.5 mm hole jammed it past the overlap guard). So the far edge
    // lies the cell's travel during the tallest seed's free fall through its own height beyond
    // the cell's end, at the fastest disc speed of the study (7 km/h at 15 cm, devices.md §3) or
    // the scene's if faster: one hole for every operating point, as on the real plate.
    L.design_rpm = std::max(ov.meter_speed_rpm,
                            1000.0 * k_fastest_planter_kmh / (60.0 * L.n * k_shortest_spacing_m));
    L.fall_travel = 2.0 * pi * L.design_rpm / 60.0 * L.rc * std::sqrt(2.0 * L.tallest / 9.81);
    L.hole_ahead = (0.5 * L.len + 2e-3 + L.fall_travel) / L.rc; // downstream edge
    L.readout_ahead = std::min(2.0 * L.pitch, 0.5 * (L.release - L.fill_end));
    if (!(L.release - L.fill_end - L.sweep > L.pitch))
        return Error::at(ErrorCode::invalid_value, at + "fill_zone_centre_pitches",
                         "the fill zone and its cutoff must end at least one pitch before "
                         "the outlet");
    if (!(L.fill_start + 2.0 * pi - L.release > L.hole_ahead + 0.5 * L.pitch))
        return Error::at(ErrorCode::invalid_value, at + "fill_zone_deg",
                         "the fill zone reaches the outlet (fill zone and the pitches upstream "
                         "overlap the outlet hole)");
    for (int i = 0; i < L.n; ++i)
        L.cell_angles.push_back(L.release - (i + 0.5) * L.pitch);
    L.cell_half = 0.5 * L.len / L.rc;
    L.hri = L.rci - 1.5e-3;
    L.hro = L.rco + 1.5e-3;
    L.tube_top = 0.5 * L.seed.max_len + 2e-3; // outlet plane depth below the base plate
    L.tube_len = L.tube_top + 20e-3;
    return {};
}

Result<DiscLayout> disc_layout(const analytic::HorizontalDiscParams& p,
                               const GeometryOptions& options) {
    const std::string at = "/scene/geometry/";
    DiscLayout L;
    L.n = p.geometry.cells;
    if (L.n < 2)
        return Error::at(ErrorCode::invalid_value, at + "cells", "a disc needs at least 2 cells");
    L.rc = p.geometry.cell_radius_mm * 1e-3;
    L.len = p.geometry.cell_length_mm * 1e-3;
    auto seed = seed_figures(p.seeds);
    if (!seed)
        return seed.take_error();
    L.seed = seed.value();
    L.clump = options.spheres_per_seed > 1;
    if (auto ok = cell_section(L, at); !ok)
        return ok.take_error();
    cutoff_and_hopper(L);
    if (auto ok = angles_and_outlet(L, p, at); !ok)
        return ok.take_error();
    return L;
}

constexpr const char* k_steel = "steel (carbon, Q235/45#/65Mn)";

// Meshes `s` and appends it as a part.
Result<void> add_part(MeterGeometry& out, const char* what, MeterPart part, const Soup& s) {
    auto mesh = mesh_of(s, what);
    if (!mesh)
        return mesh.take_error();
    part.mesh = std::move(mesh.value());
    out.parts.push_back(std::move(part));
    return {};
}

MeterPart stationary_steel(const char* name) {
    MeterPart p;
    p.name = name;
    p.role = PartRole::stationary;
    p.material = k_steel;
    return p;
}

// The disc: plate with through cells.
Result<void> add_disc(MeterGeometry& out, const DiscLayout& L, const GeometryOptions& options) {
    // Only what a seed can touch: the top face (seeds stay inside the hopper ring, so no rim,
    // hub or bottom face) and the cell walls. The flat gaps between cells need no angular
    // subdivision; a moving mesh costs a transform per triangle and step.
    Soup s;
    const auto spans = polar_spans(L.cell_angles, L.cell_half, true);
    const std::array<double, 4> r{L.r0, L.rci - L.chamfer, L.rco + L.chamfer, L.r1};
    plate(s, spans, r, L.h);
    const double z_edge = L.h - L.chamfer; // where the chamfer meets the cell's straight walls
    for (const Span& sp : spans) {
        if (sp.open) {
            arc_wall(s, L.rci, sp.a0, sp.a1, 0.0, z_edge);
            arc_wall(s, L.rco, sp.a0, sp.a1, 0.0, z_edge);
            if (L.chamfer > 0.0) {
                slanted_band(s, L.rci - L.chamfer, L.rci, sp.a0, sp.a1, L.h, z_edge);
                slanted_band(s, L.rco + L.chamfer, L.rco, sp.a0, sp.a1, L.h, z_edge);
            }
        }
    }
    for (double c : L.cell_angles)
        for (double phi : {c - L.cell_half, c + L.cell_half}) {
            radial_wall(s, phi, L.rci, L.rco, 0.0, z_edge);
            if (L.chamfer > 0.0) // the end wall across the chamfered mouth
                quad(s, polar(L.rci, phi, z_edge), polar(L.rco, phi, z_edge),
                     polar(L.rco + L.chamfer, phi, L.h), polar(L.rci - L.chamfer, phi, L.h));
        }
    if (options.every_part) {
        // The closed plate: the bottom face (cells open through it) on the base plate, and
        // the hub and rim edges. Each triangle of a moving mesh is transformed every step,
        // which is the cost the minimal scene saves.
        plate(s, spans, {L.r0, L.rci, L.rco, L.r1}, 0.0);
        arc_wall(s, L.r0, 0.0, 2.0 * pi, 0.0, L.h);
        arc_wall(s, L.r1, 0.0, 2.0 * pi, 0.0, L.h);
    }
    auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), L.omega);
    if (!motion)
        return motion.take_error();
    MeterPart disc;
    disc.name = "disc";
    disc.role = PartRole::rotor;
    disc.motion = std::move(motion.value());
    disc.material = "PMMA (acrylic, plexiglass)";
    out.rotor_part = static_cast<int>(out.parts.size());
    return add_part(out, "disc", std::move(disc), s);
}

// The base plate with the outlet hole, and the seed tube start (the outlet zone below it).
Result<void> add_base_plate_and_tube(MeterGeometry& out, const DiscLayout& L) {
    {
        Soup s;
        const double hole_mid = L.release + 0.5 * (L.hole_ahead - L.hole_half);
        plate(s, polar_spans({angle_mod(hole_mid)}, 0.5 * (L.hole_ahead + L.hole_half)),
              {L.r0 - 5e-3, L.hri, L.hro, L.r1 + 5e-3}, 0.0);
        if (auto ok = add_part(out, "base plate", stationary_steel("base_plate"), s); !ok)
            return ok;
    }
    Soup s;
    const double a0 = L.release - L.hole_half, a1 = L.release + L.hole_ahead;
    // Walls along the hole's arcs (chords across a hole several degrees long would cut into
    // the cell band), its ends radial.
    arc_wall(s, L.hri, a0, a1, -L.tube_len, 0.0);
    arc_wall(s, L.hro, a0, a1, -L.tube_len, 0.0);
    radial_wall(s, a0, L.hri, L.hro, -L.tube_len, 0.0);
    radial_wall(s, a1, L.hri, L.hro, -L.tube_len, 0.0);
    if (auto ok = add_part(out, "seed tube", stationary_steel("seed_tube"), s); !ok)
        return ok;
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (int k = 0; k <= 32; ++k)
        for (double r : {L.hri, L.hro}) {
            const Vec3 q = polar(r, a0 + (a1 - a0) * k / 32.0, 0.0);
            lo = lo.cwiseMin(q);
            hi = hi.cwiseMax(q);
        }
    out.outlet.min = Vec3(lo.x() - 1e-3, lo.y() - 1e-3, -L.tube_len - 5e-3);
    out.outlet.max = Vec3(hi.x() + 1e-3, hi.y() + 1e-3, -L.tube_top);
    out.drop_point_m = polar(L.rc, L.release, 0.0);
    return {};
}

// The funnel floor's radius at the hopper's top (it rises inward from the inner ring's foot).
double funnel_top_radius(const DiscLayout& L) {
    return L.rhi - L.hop_h / std::tan(k_funnel_slope_deg * pi / 180.0);
}

// The hopper over the fill zone and the guard rings round the rest (and the lid with every_part).
Result<void> add_hopper(MeterGeometry& out, const DiscLayout& L, const GeometryOptions& options) {
    Soup s;
    const double h = L.h, hop_h = L.hop_h;
    // The rings run the whole turn: outside the hopper they keep whatever rides on the disc
    // top (a struck-off seed, a second seed on a filled cell) on the disc.
    if (L.funnel) {
        // Over the hopper (fill arc and cutoff) the inner side is the funnel's sloped floor,
        // closed at both ends; the guard ring runs round the rest.
        arc_wall(s, L.rho, L.fill_start, L.fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
        const double a_end = L.fill_end + L.sweep, r_top = funnel_top_radius(L);
        slanted_band(s, r_top, L.rhi, L.fill_start, a_end, h + hop_h, h + 0.5e-3);
        radial_wall(s, L.fill_start, r_top, L.rhi, h, h + hop_h);
        radial_wall(s, a_end, r_top, L.rhi, h, h + hop_h);
        arc_wall(s, L.rhi, a_end, L.fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
    } else { // (the triangles in the order dem_fine's figures were measured with)
        arc_wall(s, L.rhi, L.fill_start, L.fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
        arc_wall(s, L.rho, L.fill_start, L.fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
    }
    // Upstream wall 1.2 seed diameters above the disc: a seed lying on the disc top that came
    // round passes under it back into the hopper; the disc drags the hopper's seeds away
    // from this wall.
    radial_wall(s, L.fill_start, L.rhi, L.rho, h + 1.2 * L.seed.d_eq, h + hop_h);
    if (options.every_part) {
        // The lid over the fill zone and its cutoff, on the rings' tops (the insertion box
        // stays 2 mm under it).
        std::vector<double> a;
        subdivide(a, L.fill_start, L.fill_end + L.sweep);
        a.push_back(L.fill_end + L.sweep);
        const double r_in = L.funnel ? funnel_top_radius(L) : L.rhi;
        for (std::size_t k = 0; k + 1 < a.size(); ++k)
            quad(s, polar(r_in, a[k], h + hop_h), polar(L.rho, a[k], h + hop_h),
                 polar(L.rho, a[k + 1], h + hop_h), polar(r_in, a[k + 1], h + hop_h));
    }
    return add_part(out, "hopper", stationary_steel("hopper"), s);
}

// The angle off vertical at which the sprung cutoff gives way (downstream). The one-sphere seed
// stands 0.25 d proud and meets the plate's lower edge below its centre, lifting a plate sprung
// straight up; the clump seated on end does not.
double cutoff_give_rad(const DiscLayout& L) {
    return L.clump ? 45.0 * pi / 180.0 : 0.0;
}

// The cutoff: a straight plate through the ring band's middle at fill_end + sweep / 2, sprung
// upward.
Result<void> add_cutoff(MeterGeometry& out, const DiscLayout& L) {
    Soup s;
    // cutoff_plan_deg off that radial, 1 mm past each ring so no seed slips round its ends.
    const double a_mid = L.fill_end + 0.5 * L.sweep;
    const Vec3 mid = polar(0.5 * (L.rhi + L.rho), a_mid, L.h + L.cutoff_gap);
    const Vec3 u(std::cos(a_mid), std::sin(a_mid), 0.0), t(-std::sin(a_mid), std::cos(a_mid), 0.0);
    const double plan = cutoff_plan_deg * pi / 180.0;
    const Vec3 e = std::cos(plan) * u - std::sin(plan) * t; // outward and upstream
    const double half_len = 0.5 * (L.rho - L.rhi) / std::cos(plan) + 1e-3;
    const Vec3 a0 = mid + half_len * e, a1 = mid - half_len * e;
    const Vec3 up(0.0, 0.0, L.hop_h - L.cutoff_gap);
    quad(s, a0, a1, a1 + up, a0 + up);
    // It gives way up and downstream (along its face's normal in plan), as a trailing pawl
    // pivoted upstream above its edge does: a clump seated on end meets the face above its
    // centre, where the face's push is horizontal and a plate sliding only upward does not rise.
    const double give = cutoff_give_rad(L);
    const Vec3 n_down = std::sin(plan) * u + std::cos(plan) * t;
    SpringFollower spring;
    spring.direction = std::cos(give) * Vec3::UnitZ() + std::sin(give) * n_down;
    spring.mass_kg = 0.005;
    spring.preload_n = L.cutoff_preload_n;
    spring.stiffness_n_m = L.cutoff_stiffness_n_m;
    spring.max_opening_m = L.cutoff_lift / std::cos(give);
    MeterPart cutoff = stationary_steel("cutoff");
    cutoff.role = PartRole::sprung;
    cutoff.spring = spring;
    return add_part(out, "cutoff", std::move(cutoff), s);
}

// Knockout over the outlet (real plate meters have one): a ceiling over the cell path that
// descends along the travel, from above the seeds' tops to 1 mm above the base plate, while the
// cell is over the hole. Two softened seeds can squeeze end to end into the cell (d1 + d2 a little
// over the cell length) and then hold by friction against its end walls; the knockout pushes them
// down through the hole. Only the middle 0.6 of the cell width, so it never meets the hole's
// edges.
// The knockout ceiling's top above the base plate: above the tallest seated seed.
double knockout_top(const DiscLayout& L) {
    return L.clump ? std::max(L.h + 0.6 * L.seed.d_eq, L.tallest + 1e-3) : L.h + 0.6 * L.seed.d_eq;
}

// How far the sprung knockout can rise: its lowest point (1 mm over the base plate) up to its
// top, so that raised it clears whatever the cell carries.
double knockout_lift(const DiscLayout& L) {
    return knockout_top(L) - 1e-3;
}

Result<void> add_knockout(MeterGeometry& out, const DiscLayout& L) {
    Soup s;
    // A clump stands up to `tallest` (on end) and rests on the base plate until the whole
    // cell is over the hole: the ceiling starts above it and only once the cell's upstream
    // end has passed the hole's edge (descending from the hole's start pressed such a seed
    // onto the plate edge past the overlap guard: Dan Yu 508, G x 0.2, seed 42, 2.35 s).
    const double a0 = L.clump ? L.release - L.hole_half + L.cell_half : L.release - L.hole_half;
    // It reaches the plate where the cell's leading end meets the hole's far edge.
    const double a1 = L.release + L.hole_ahead - L.cell_half;
    const double z_hi = knockout_top(L);
    const double z_lo = 1e-3;
    const double ri = L.rc - 0.3 * L.width, ro = L.rc + 0.3 * L.width;
    std::vector<double> a;
    subdivide(a, a0, a1, 4);
    a.push_back(a1);
    for (std::size_t k = 0; k + 1 < a.size(); ++k) {
        const double z0 = z_hi + (z_lo - z_hi) * (a[k] - a0) / (a1 - a0);
        const double z1 = z_hi + (z_lo - z_hi) * (a[k + 1] - a0) / (a1 - a0);
        quad(s, polar(ri, a[k], z0), polar(ro, a[k], z0), polar(ro, a[k + 1], z1),
             polar(ri, a[k + 1], z1));
    }
    // Sprung upward on the cutoff's spring, as a plate meter's knockout pawl is: it pushes a
    // seed that its cell holds by friction down through the hole, and rides up over one that
    // cannot pass (a kernel lying across the cell's mouth, wider than the cell), which a rigid
    // ceiling pressed into the disc past the overlap guard (dem_fine, 7 km/h, 15 cm, seed 7: 2 of
    // 7 crushed seeds, at 1.4 and 4.1 deg past the release). It can rise clear of the cell path.
    SpringFollower spring;
    spring.direction = Vec3::UnitZ();
    spring.mass_kg = 0.005;
    spring.preload_n = L.cutoff_preload_n;
    spring.stiffness_n_m = L.cutoff_stiffness_n_m;
    spring.max_opening_m = knockout_lift(L);
    MeterPart knockout = stationary_steel("knockout");
    knockout.role = PartRole::sprung;
    knockout.spring = spring;
    return add_part(out, "knockout", std::move(knockout), s);
}

// The seed source is the hopper's annulus over the whole fill arc, above the layer: the seed
// column stands over the fill zone, so the layer is fed wherever the disc draws it down. Seed
// centres are drawn in the ring sector that keeps the largest seed `clear` off both hopper rings,
// the upstream wall and the cutoff's radial (meters::MeterGeometry::SourceSector); seed_source is
// its bounding box. (One rectangle at the arc's middle, 7.7 x 50.2 mm of centres for the default
// dem_fine seed, fed a third of the 120 deg arc: the seeds it dropped had to spread along the
// annulus from there, and the layer of 195 seeds took ~3.5 s of a 4.3 s run to build.)
void place_seed_source(MeterGeometry& out, const DiscLayout& L) {
    const double room = 0.5 * (L.clump ? L.seed.max_len : L.seed.d_eq_max);
    const double clear = 0.5e-3;
    MeterGeometry::SourceSector s;
    s.r_min_m = L.rhi + room + clear;
    s.r_max_m = L.rho - room - clear;
    const double end_gap = std::asin(std::min(1.0, (room + clear) / s.r_min_m));
    s.a_min_rad = L.fill_start + end_gap;
    s.a_max_rad = L.fill_end - end_gap;
    out.seed_source_sector = s;
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (int k = 0; k <= 48; ++k) {
        const double a = s.a_min_rad + (s.a_max_rad - s.a_min_rad) * k / 48.0;
        for (double r : {s.r_min_m, s.r_max_m}) {
            lo = lo.cwiseMin(polar(r, a, 0.0));
            hi = hi.cwiseMax(polar(r, a, 0.0));
        }
    }
    // The ring's extreme at the angle pi (the arc's middle) lies between the samples' x.
    if (s.a_min_rad < pi && pi < s.a_max_rad)
        lo.x() = -s.r_max_m;
    out.seed_source.min = Vec3(lo.x() - room, lo.y() - room, L.h + L.layer + 2e-3);
    out.seed_source.max = Vec3(hi.x() + room, hi.y() + room, L.h + L.hop_h - 2e-3);
}

// The cells as pockets, the zones and angles, the seed region, the insertion box, the layer's
// seed count and the domain.
void add_pockets_and_zones(MeterGeometry& out, const DiscLayout& L) {
    for (int i = 0; i < L.n; ++i) {
        Pocket k;
        k.index = i;
        k.part = out.rotor_part;
        k.phase0_rad = angle_mod(L.cell_angles[static_cast<std::size_t>(i)]);
        // Mid-depth of the cell; the read-out also asks for the seed centre below the disc top
        // (a seed lying on the disc over the cell is not in it).
        k.centre_m = polar(L.rc, k.phase0_rad, 0.5 * L.h);
        k.capture_radius_m = 0.5 * std::sqrt(L.len * L.len + L.width * L.width);
        k.max_height_m = 0.5 * L.h; // the disc top: a seed centred above it lies on the disc
        out.pockets.push_back(k);
    }
    out.fill_start_rad = angle_mod(L.fill_start);
    out.fill_end_rad = angle_mod(L.fill_end);
    out.release_rad = angle_mod(L.release);
    out.readout_rad = angle_mod(L.release - L.readout_ahead);
    // Tangent of the cell path at the outlet is +omega x r; the seed leaves backward.
    out.travel_dir = -Vec3(-std::sin(L.release), std::cos(L.release), 0.0);
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (int k = 0; k <= 48; ++k) {
        const double a = L.fill_start + L.fill * k / 48.0;
        for (double r : {L.rhi, L.rho}) {
            lo = lo.cwiseMin(polar(r, a, 0.0));
            hi = hi.cwiseMax(polar(r, a, 0.0));
        }
    }
    out.seed_region.min = Vec3(lo.x(), lo.y(), L.h + 1e-4);
    out.seed_region.max = Vec3(hi.x(), hi.y(), L.h + L.hop_h);
    place_seed_source(out, L);
    const double sector_area = 0.5 * L.fill * (L.rho * L.rho - L.rhi * L.rhi);
    out.seeds_to_keep =
        std::max(1, static_cast<int>(std::lround(0.55 * sector_area * L.layer / L.seed.v_seed)));
    out.domain.min = Vec3(-L.r1 - 20e-3, -L.r1 - 20e-3, -L.tube_len - 20e-3);
    out.domain.max = Vec3(L.r1 + 20e-3, L.r1 + 20e-3, L.h + L.hop_h + 30e-3);
}

void state_left_out(MeterGeometry& out, const DiscLayout& L, const GeometryOptions& options) {
    out.left_out = {
        options.every_part ? "hopper above the seed layer: seeds are inserted at rest over the "
                             "whole fill arc to keep the layer (its lid is built over the fill "
                             "zone)"
                           : "hopper above the seed layer and its lid: seeds are inserted at rest "
                             "over the whole fill arc to keep the layer",
        options.every_part ? "" // the rim, hub and bottom face are built
                           : "disc rim, hub and bottom face: no seed reaches them (the hopper "
                             "and guard rings confine the seeds to the cell band)",
        L.clump ? "cell cross-section for a seed lying flat (W wide, T deep): the cell is sized "
                  "for the clump standing on edge (1.05 T_max wide, W_mean deep)"
                : "cell cross-section for the clump's own W and T: the cell is sized for the "
                  "volume-equivalent sphere the level simulates (1.05 d_max wide, 0.75 d deep)",
        "frame, drive shaft and gearbox: carry no seed (the shaft drive is the disc's motion)",
        "seed tube below its start and the furrow opener: the flight to the belt is the "
        "free-flight stage",
    };
    std::erase(out.left_out, std::string());
}

// The unpublished hopper figures that decide whether the cells fill.
void state_assumptions(MeterGeometry& out, const DiscLayout& L) {
    if (L.funnel)
        out.assumptions.push_back(
            "hopper: rings 6 mm inside and outside the cell band, the inner one over the fill arc "
            "and the cutoff a floor sloping 45 deg up and inward from its foot (not published: "
            "a plate hopper's floor leading the seed mass onto the cell ring; a vertical inner "
            "ring there propped seed arches over the cells and the bed stood still)");
}

void state_dimensions(MeterGeometry& out, const DiscLayout& L) {
    out.dimensions = {
        {"cell_width_mm", L.width * 1e3},
        {"cell_entry_chamfer_mm", L.chamfer * 1e3},
        {"disc_thickness_mm", L.h * 1e3},
        {"disc_inner_radius_mm", L.r0 * 1e3},
        {"disc_outer_radius_mm", L.r1 * 1e3},
        {"cutoff_clearance_mm", L.cutoff_gap * 1e3},
        {"cutoff_plan_angle_deg", cutoff_plan_deg},
        {"cutoff_spring_preload_n", L.cutoff_preload_n},
        {"cutoff_spring_stiffness_n_m", L.cutoff_stiffness_n_m},
        {"cutoff_max_lift_mm", L.cutoff_lift * 1e3},
        {"cutoff_give_angle_deg", cutoff_give_rad(L) * 180.0 / pi},
        {"knockout_width_mm", 0.6 * L.width * 1e3},
        {"knockout_spring_preload_n", L.cutoff_preload_n},
        {"knockout_spring_stiffness_n_m", L.cutoff_stiffness_n_m},
        {"knockout_max_lift_mm", knockout_lift(L) * 1e3},
        {"seed_d_eq_mean_mm", L.seed.d_eq * 1e3},
        {"seed_d_eq_max_mm", L.seed.d_eq_max * 1e3},
        {"cell_sized_for_clump", L.clump ? 1.0 : 0.0},
        {"seed_width_mean_mm", L.seed.w_mean * 1e3},
        {"seed_width_max_mm", L.seed.w_max * 1e3},
        {"seed_tallest_seated_mm", L.tallest * 1e3},
        {"seed_thickness_max_mm", L.seed.t_max * 1e3},
        {"hopper_inner_radius_mm", L.rhi * 1e3},
        {"hopper_outer_radius_mm", L.rho * 1e3},
        {"hopper_inner_wall_slope_deg", L.funnel ? k_funnel_slope_deg : 90.0},
        {"seed_layer_mm", L.layer * 1e3},
        {"outlet_hole_length_mm", (L.hole_half + L.hole_ahead) * L.rc * 1e3},
        {"outlet_hole_beyond_release_mm", L.hole_ahead * L.rc * 1e3},
        {"outlet_fall_travel_mm", L.fall_travel * 1e3},
        {"outlet_design_rpm", L.design_rpm},
        {"outlet_plane_depth_mm", L.tube_top * 1e3},
        {"meter_speed_rpm", L.meter_speed_rpm},
    };
}

} // namespace

Result<MeterGeometry> build_horizontal_disc_geometry(const scene::Scene& scene,
                                                     const GeometryOptions& options) {
    auto layout = disc_layout(scene.analytic.horizontal_disc, options);
    if (!layout)
        return layout.take_error();
    const DiscLayout& L = layout.value();
    MeterGeometry out;
    out.rotor.point_m = Vec3::Zero();
    out.rotor.dir = Vec3::UnitZ();
    out.rotor.angle_reference_dir = Vec3::UnitX();
    out.rotor.omega_rad_s = L.omega;
    if (auto ok = add_disc(out, L, options); !ok)
        return ok.take_error();
    if (auto ok = add_base_plate_and_tube(out, L); !ok)
        return ok.take_error();
    if (auto ok = add_hopper(out, L, options); !ok)
        return ok.take_error();
    if (auto ok = add_cutoff(out, L); !ok)
        return ok.take_error();
    if (auto ok = add_knockout(out, L); !ok)
        return ok.take_error();
    add_pockets_and_zones(out, L);
    state_left_out(out, L, options);
    state_assumptions(out, L);
    state_dimensions(out, L);
    return out;
}

} // namespace sowsim::meters
