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
// hopper again. A knockout over the outlet pushes what the cell holds down through the hole (two
// softened seeds squeezed end to end into a cell otherwise ride round for ever, held by friction on
// the end walls).
// A multi-sphere level (GeometryOptions::spheres_per_seed > 1, dem_fine) sizes the cell for the
// clump's real dimensions: the seed stands on edge in the cell (L along the scene's cell length, T
// across), so the width is 1.05 x the largest T (mean + 3 sd) and the depth the mean W (an
// edge-drop plate: the mean kernel on edge lies flush with the disc top); the cutoff clears 0.03 W
// and lifts far enough for the widest W, on a softer spring (0.3 N + 300 N/m: the clump's ~1 mm
// tip spheres reach the overlap guard at a tenth of the sphere's force).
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

} // namespace

Result<MeterGeometry> build_horizontal_disc_geometry(const scene::Scene& scene,
                                                     const GeometryOptions& options) {
    const analytic::HorizontalDiscParams& p = scene.analytic.horizontal_disc;
    const analytic::HorizontalDiscGeometry& g = p.geometry;
    const std::string at = "/scene/geometry/";
    const int n = g.cells;
    if (n < 2)
        return Error::at(ErrorCode::invalid_value, at + "cells", "a disc needs at least 2 cells");
    const double rc = g.cell_radius_mm * 1e-3;
    const double len = g.cell_length_mm * 1e-3;

    // Seed size figures of the population: weighted mean volume-equivalent diameter, the largest
    // d_eq that occurs (mean + 3 sd; d_eq ~ cbrt(L W T), relative sd sqrt(sum (sd_i/mean_i)^2)/3),
    // largest length.
    double wsum = 0.0, d_eq = 0.0, v_seed = 0.0, max_len = 0.0, d_eq_max = 0.0;
    double w_mean = 0.0, w_max = 0.0, t_max = 0.0, l_max = 0.0; // the clump seed's own sizes
    for (const auto& c : p.seeds.classes) {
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
        w_max = std::max(w_max, (ms[1].first + 3.0 * ms[1].second) * 1e-3);
        l_max = std::max(l_max, (ms[0].first + 3.0 * ms[0].second) * 1e-3);
        t_max = std::max(t_max, (ms[2].first + 3.0 * ms[2].second) * 1e-3);
        w_mean += c.weight * ms[1].first * 1e-3;
        auto fit = fit_seed_clump(shape_of_class(c.name), SeedSize{sz[0], sz[1], sz[2]}, 1);
        if (!fit)
            return Error{fit.error().code, "seed class " + c.name + ": " + fit.error().message,
                         fit.error().fields};
        const double vol = fit.value().shape_volume_m3;
        const double d = std::cbrt(6.0 * vol / pi);
        const double rel = analytic::equivalent_diameter_relative_sd(c);
        wsum += c.weight;
        d_eq += c.weight * d;
        v_seed += c.weight * vol;
        max_len = std::max(max_len, (c.length_mm.mean + 3.0 * c.length_mm.sd) * 1e-3);
        d_eq_max = std::max(d_eq_max, d * (1.0 + 3.0 * rel));
    }
    if (!(wsum > 0.0) || !(d_eq > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds", "no seed class with a size");
    d_eq /= wsum;
    v_seed /= wsum;
    w_mean /= wsum;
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
    const bool clump = options.spheres_per_seed > 1;
    const double width = analytic::k_disc_cell_width_per_largest_size * (clump ? t_max : d_eq_max);
    const double depth_basis = clump ? w_mean : d_eq; // what the disc thickness scales with
    const double pitch = 2.0 * pi / n;
    if (!(rc > width) || !(len > 0.0))
        return Error::at(ErrorCode::invalid_value, at + "cell_radius_mm",
                         "the cell radius must exceed the cell width");
    if (n * (len + 1e-3) > 2.0 * pi * (rc - 0.5 * width))
        return Error::at(ErrorCode::invalid_value, at + "cell_length_mm",
                         "cells x (cell length + 1 mm) must fit on the inner cell circle");

    const double h = clump ? depth_basis // disc thickness = cell depth
                           : analytic::k_disc_sphere_cell_depth_per_mean_diameter * depth_basis;
    // The on-edge cell's entry is chamfered at 45 deg along its long sides, the mouth as wide as
    // the widest kernel lying flat (W_max): a kernel lying flat over the slot then rests in the
    // chamfer's V below its centre and tips onto its edge into the cell, as on a real edge-drop
    // plate, instead of bridging the slot on its two sharp edges (a flat kernel, W 8.5 mm, is
    // wider than the 7.8 mm slot, so without the chamfer only a kernel already standing on edge
    // and aligned with the slot drops in). The one-sphere cell is wider than its seed every way
    // and needs no tipping: no chamfer there.
    const double chamfer = clump ? std::clamp(0.5 * (w_max - width), 0.0, 0.5 * h) : 0.0;
    const double cutoff_gap = 0.03 * depth_basis; // clearance of the cutoff edge above the disc
    // A clump seated in the cell stands at most its largest size tall: on end (W along the cell,
    // L up; the 13.5 mm cell takes W 8.5 mm lengthwise), which the probe shows as often as on edge.
    const double tallest = clump ? std::max(w_max, l_max) : d_eq_max;
    // Lift of the sprung cutoff: a single seed passes under it, however it sits in the cell (the
    // tallest stands tallest - h proud and meets the edge above its centre); the sphere keeps the
    // lift its tests were tuned with.
    const double cutoff_lift = clump ? std::max(0.3 * w_mean, tallest - h) : 0.3 * d_eq;
    // Its spring. A clump's tip spheres (~1 mm against the one sphere's ~3.8 mm) reach the 0.25 r
    // overlap guard at about a tenth of the force (1.3 N seed on seed at G x 0.05): 1 N + 2000
    // N/m over the clump's larger lift (up to 8 N) crushed seeds between the cutoff and a filled
    // cell; 0.3 N + 300 N/m (<= 1.4 N at full lift, still ~80 seed weights) strikes a riding seed
    // off without that.
    const double cutoff_preload_n = clump ? 0.3 : 1.0;
    const double cutoff_stiffness_n_m = clump ? 300.0 : 2000.0;
    const double layer = 2.5 * d_eq; // seed layer kept in the hopper
    const double hop_h = layer + 3.5 * d_eq;
    const double rci = rc - 0.5 * width, rco = rc + 0.5 * width;
    const double r0 = std::max(rci - 12e-3, 0.25 * rci), r1 = rco + 12e-3;
    // Hopper ring and guard rings. A clump's insertion sphere is half its length across: a 6 mm
    // margin round the narrow on-edge cell left an insertion box 2.8 mm wide for Dan Yu 508, so
    // the top-up placed a few seeds per chunk and the layer never built; 0.65 L_max gives it room.
    const double margin = clump ? std::max(6e-3, 0.65 * max_len) : 6e-3;
    const double rhi = rci - margin, rho = rco + margin;
    const double fill = g.fill_zone_deg * pi / 180.0;
    const double centre = pi;
    const double release = centre + g.fill_zone_centre_pitches * pitch;
    const double fill_start = centre - 0.5 * fill, fill_end = centre + 0.5 * fill;
    // The cutoff plate spans the ring band within [fill_end, fill_end + sweep], 30 deg off
    // radial with its outer end upstream, so the seeds it holds back slide inward along it.
    constexpr double cutoff_plan_deg = 45.0;
    const double sweep = ((rho - rhi) * std::tan(cutoff_plan_deg * pi / 180.0) + 2e-3) / rhi;
    const double hole_half = (0.5 * len + 2e-3) / rc; // upstream edge, from the release angle
    // Omega from the operating point (n = 1000 v_m / (60 z L) in general).
    const analytic::OperatingValues ov = analytic::operating_values(p.operating.point, n);
    if (!ov.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", ov.message);
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    // The hole's downstream edge. A seed leaves its through cell only by falling out of it (or
    // being pushed by the knockout); until its top is below the base plate the cell's trailing
    // wall carries it on, so a seed that reaches the far edge half fallen is caught between the
    // wall and the edge (dem_fine at 7 km/h, 15 cm: a 10.9 mm tall kernel on edge needs 47 ms,
    // 17 mm of travel, and the 17.5 mm hole jammed it past the overlap guard). So the far edge
    // lies the cell's travel during the tallest seed's free fall through its own height beyond
    // the cell's end, at the fastest disc speed of the study (7 km/h at 15 cm, devices.md §3) or
    // the scene's if faster: one hole for every operating point, as on the real plate.
    const double design_rpm = std::max(ov.meter_speed_rpm, 1000.0 * k_fastest_planter_kmh /
                                                               (60.0 * n * k_shortest_spacing_m));
    const double fall_travel = 2.0 * pi * design_rpm / 60.0 * rc * std::sqrt(2.0 * tallest / 9.81);
    const double hole_ahead = (0.5 * len + 2e-3 + fall_travel) / rc; // downstream edge
    const double readout_ahead = std::min(2.0 * pitch, 0.5 * (release - fill_end));
    if (!(release - fill_end - sweep > pitch))
        return Error::at(ErrorCode::invalid_value, at + "fill_zone_centre_pitches",
                         "the fill zone and its cutoff must end at least one pitch before "
                         "the outlet");
    if (!(fill_start + 2.0 * pi - release > hole_ahead + 0.5 * pitch))
        return Error::at(ErrorCode::invalid_value, at + "fill_zone_deg",
                         "the fill zone reaches the outlet (fill zone and the pitches upstream "
                         "overlap the outlet hole)");

    MeterGeometry out;
    out.rotor.point_m = Vec3::Zero();
    out.rotor.dir = Vec3::UnitZ();
    out.rotor.angle_reference_dir = Vec3::UnitX();
    out.rotor.omega_rad_s = omega;

    // --- disc: plate with through cells -------------------------------------------------------
    std::vector<double> cell_angles;
    for (int i = 0; i < n; ++i)
        cell_angles.push_back(release - (i + 0.5) * pitch);
    const double cell_half = 0.5 * len / rc;
    {
        // Only what a seed can touch: the top face (seeds stay inside the hopper ring, so no rim,
        // hub or bottom face) and the cell walls. The flat gaps between cells need no angular
        // subdivision; a moving mesh costs a transform per triangle and step.
        Soup s;
        const auto spans = polar_spans(cell_angles, cell_half, true);
        const std::array<double, 4> r{r0, rci - chamfer, rco + chamfer, r1};
        plate(s, spans, r, h);
        const double z_edge = h - chamfer; // where the chamfer meets the cell's straight walls
        for (const Span& sp : spans) {
            if (sp.open) {
                arc_wall(s, rci, sp.a0, sp.a1, 0.0, z_edge);
                arc_wall(s, rco, sp.a0, sp.a1, 0.0, z_edge);
                if (chamfer > 0.0) {
                    slanted_band(s, rci - chamfer, rci, sp.a0, sp.a1, h, z_edge);
                    slanted_band(s, rco + chamfer, rco, sp.a0, sp.a1, h, z_edge);
                }
            }
        }
        for (double c : cell_angles)
            for (double phi : {c - cell_half, c + cell_half}) {
                radial_wall(s, phi, rci, rco, 0.0, z_edge);
                if (chamfer > 0.0) // the end wall across the chamfered mouth
                    quad(s, polar(rci, phi, z_edge), polar(rco, phi, z_edge),
                         polar(rco + chamfer, phi, h), polar(rci - chamfer, phi, h));
            }
        if (options.every_part) {
            // The closed plate: the bottom face (cells open through it) on the base plate, and
            // the hub and rim edges. Each triangle of a moving mesh is transformed every step,
            // which is the cost the minimal scene saves.
            plate(s, spans, {r0, rci, rco, r1}, 0.0);
            arc_wall(s, r0, 0.0, 2.0 * pi, 0.0, h);
            arc_wall(s, r1, 0.0, 2.0 * pi, 0.0, h);
        }
        auto mesh = mesh_of(s, "disc");
        if (!mesh)
            return mesh.take_error();
        auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), omega);
        if (!motion)
            return motion.take_error();
        out.parts.push_back({"disc",
                             PartRole::rotor,
                             std::move(mesh.value()),
                             std::move(motion.value()),
                             "PMMA (acrylic, plexiglass)",
                             {}});
        out.rotor_part = 0;
    }
    // --- base plate with the outlet hole, and the seed tube start ------------------------------
    const double hri = rci - 1.5e-3, hro = rco + 1.5e-3;
    const double tube_top = 0.5 * max_len + 2e-3; // outlet plane depth below the base plate
    const double tube_len = tube_top + 20e-3;
    {
        Soup s;
        const double hole_mid = release + 0.5 * (hole_ahead - hole_half);
        plate(s, polar_spans({angle_mod(hole_mid)}, 0.5 * (hole_ahead + hole_half)),
              {r0 - 5e-3, hri, hro, r1 + 5e-3}, 0.0);
        auto mesh = mesh_of(s, "base plate");
        if (!mesh)
            return mesh.take_error();
        out.parts.push_back({"base_plate",
                             PartRole::stationary,
                             std::move(mesh.value()),
                             {},
                             "steel (carbon, Q235/45#/65Mn)",
                             {}});
    }
    {
        Soup s;
        const double a0 = release - hole_half, a1 = release + hole_ahead;
        // Walls along the hole's arcs (chords across a hole several degrees long would cut into
        // the cell band), its ends radial.
        arc_wall(s, hri, a0, a1, -tube_len, 0.0);
        arc_wall(s, hro, a0, a1, -tube_len, 0.0);
        radial_wall(s, a0, hri, hro, -tube_len, 0.0);
        radial_wall(s, a1, hri, hro, -tube_len, 0.0);
        auto mesh = mesh_of(s, "seed tube");
        if (!mesh)
            return mesh.take_error();
        out.parts.push_back({"seed_tube",
                             PartRole::stationary,
                             std::move(mesh.value()),
                             {},
                             "steel (carbon, Q235/45#/65Mn)",
                             {}});
        Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
        for (int k = 0; k <= 32; ++k)
            for (double r : {hri, hro}) {
                const Vec3 q = polar(r, a0 + (a1 - a0) * k / 32.0, 0.0);
                lo = lo.cwiseMin(q);
                hi = hi.cwiseMax(q);
            }
        out.outlet.min = Vec3(lo.x() - 1e-3, lo.y() - 1e-3, -tube_len - 5e-3);
        out.outlet.max = Vec3(hi.x() + 1e-3, hi.y() + 1e-3, -tube_top);
        out.drop_point_m = polar(rc, release, 0.0);
    }
    // --- hopper over the fill zone, guard rings round the rest, cutoff ---------------------------
    {
        Soup s;
        // The rings run the whole turn: outside the hopper they keep whatever rides on the disc
        // top (a struck-off seed, a second seed on a filled cell) on the disc.
        arc_wall(s, rhi, fill_start, fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
        arc_wall(s, rho, fill_start, fill_start + 2.0 * pi, h + 0.5e-3, h + hop_h);
        // Upstream wall 1.2 seed diameters above the disc: a seed lying on the disc top that came
        // round passes under it back into the hopper; the disc drags the hopper's seeds away
        // from this wall.
        radial_wall(s, fill_start, rhi, rho, h + 1.2 * d_eq, h + hop_h);
        if (options.every_part) {
            // The lid over the fill zone and its cutoff, on the rings' tops (the insertion box
            // stays 2 mm under it).
            std::vector<double> a;
            subdivide(a, fill_start, fill_end + sweep);
            a.push_back(fill_end + sweep);
            for (std::size_t k = 0; k + 1 < a.size(); ++k)
                quad(s, polar(rhi, a[k], h + hop_h), polar(rho, a[k], h + hop_h),
                     polar(rho, a[k + 1], h + hop_h), polar(rhi, a[k + 1], h + hop_h));
        }
        auto mesh = mesh_of(s, "hopper");
        if (!mesh)
            return mesh.take_error();
        out.parts.push_back({"hopper",
                             PartRole::stationary,
                             std::move(mesh.value()),
                             {},
                             "steel (carbon, Q235/45#/65Mn)",
                             {}});
    }
    {
        Soup s;
        // Straight plate through the ring band's middle at fill_end + sweep / 2, 30 deg off that
        // radial, 1 mm past each ring so no seed slips round its ends.
        const double a_mid = fill_end + 0.5 * sweep;
        const Vec3 mid = polar(0.5 * (rhi + rho), a_mid, h + cutoff_gap);
        const Vec3 u(std::cos(a_mid), std::sin(a_mid), 0.0),
            t(-std::sin(a_mid), std::cos(a_mid), 0.0);
        const double plan = cutoff_plan_deg * pi / 180.0;
        const Vec3 e = std::cos(plan) * u - std::sin(plan) * t; // outward and upstream
        const double half_len = 0.5 * (rho - rhi) / std::cos(plan) + 1e-3;
        const Vec3 a0 = mid + half_len * e, a1 = mid - half_len * e;
        const Vec3 up(0.0, 0.0, hop_h - cutoff_gap);
        quad(s, a0, a1, a1 + up, a0 + up);
        auto mesh = mesh_of(s, "cutoff");
        if (!mesh)
            return mesh.take_error();
        SpringFollower spring;
        spring.direction = Vec3::UnitZ();
        spring.mass_kg = 0.005;
        spring.preload_n = cutoff_preload_n;
        spring.stiffness_n_m = cutoff_stiffness_n_m;
        spring.max_opening_m = cutoff_lift;
        out.parts.push_back({"cutoff",
                             PartRole::sprung,
                             std::move(mesh.value()),
                             {},
                             "steel (carbon, Q235/45#/65Mn)",
                             spring});
    }

    {
        // Knockout over the outlet (real plate meters have one): a ceiling over the cell path that
        // descends along the travel, from above the seeds' tops to 1 mm above the base plate,
        // while the cell is over the hole. Two softened seeds can squeeze end to end into the
        // cell (d1 + d2 a little over the cell length) and then hold by friction against its end
        // walls; the knockout pushes them down through the hole. Only the middle 0.6 of the cell
        // width, so it never meets the hole's edges.
        Soup s;
        // A clump stands up to `tallest` (on end) and rests on the base plate until the whole
        // cell is over the hole: the ceiling starts above it and only once the cell's upstream
        // end has passed the hole's edge (descending from the hole's start pressed such a seed
        // onto the plate edge past the overlap guard: Dan Yu 508, G x 0.2, seed 42, 2.35 s).
        const double a0 = clump ? release - hole_half + cell_half : release - hole_half;
        // It reaches the plate where the cell's leading end meets the hole's far edge.
        const double a1 = release + hole_ahead - cell_half;
        const double z_hi = clump ? std::max(h + 0.6 * d_eq, tallest + 1e-3) : h + 0.6 * d_eq;
        const double z_lo = 1e-3;
        const double ri = rc - 0.3 * width, ro = rc + 0.3 * width;
        std::vector<double> a;
        subdivide(a, a0, a1, 4);
        a.push_back(a1);
        for (std::size_t k = 0; k + 1 < a.size(); ++k) {
            const double z0 = z_hi + (z_lo - z_hi) * (a[k] - a0) / (a1 - a0);
            const double z1 = z_hi + (z_lo - z_hi) * (a[k + 1] - a0) / (a1 - a0);
            quad(s, polar(ri, a[k], z0), polar(ro, a[k], z0), polar(ro, a[k + 1], z1),
                 polar(ri, a[k + 1], z1));
        }
        auto mesh = mesh_of(s, "knockout");
        if (!mesh)
            return mesh.take_error();
        out.parts.push_back({"knockout",
                             PartRole::stationary,
                             std::move(mesh.value()),
                             {},
                             "steel (carbon, Q235/45#/65Mn)",
                             {}});
    }

    // --- pockets, zones, regions ---------------------------------------------------------------
    for (int i = 0; i < n; ++i) {
        Pocket k;
        k.index = i;
        k.part = out.rotor_part;
        k.phase0_rad = angle_mod(cell_angles[static_cast<std::size_t>(i)]);
        // Mid-depth of the cell; the read-out also asks for the seed centre below the disc top
        // (a seed lying on the disc over the cell is not in it).
        k.centre_m = polar(rc, k.phase0_rad, 0.5 * h);
        k.capture_radius_m = 0.5 * std::sqrt(len * len + width * width);
        k.max_height_m = 0.5 * h; // the disc top: a seed centred above it lies on the disc
        out.pockets.push_back(k);
    }
    out.fill_start_rad = angle_mod(fill_start);
    out.fill_end_rad = angle_mod(fill_end);
    out.release_rad = angle_mod(release);
    out.readout_rad = angle_mod(release - readout_ahead);
    // Tangent of the cell path at the outlet is +omega x r; the seed leaves backward.
    out.travel_dir = -Vec3(-std::sin(release), std::cos(release), 0.0);

    {
        Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
        for (int k = 0; k <= 48; ++k) {
            const double a = fill_start + fill * k / 48.0;
            for (double r : {rhi, rho}) {
                lo = lo.cwiseMin(polar(r, a, 0.0));
                hi = hi.cwiseMax(polar(r, a, 0.0));
            }
        }
        out.seed_region.min = Vec3(lo.x(), lo.y(), h + 1e-4);
        out.seed_region.max = Vec3(hi.x(), hi.y(), h + hop_h);
    }
    {
        const double hx = 0.5 * (rho - rhi) - 1.5e-3;
        const double hy =
            std::min(std::sqrt(std::max(rho * rho - (rc + hx) * (rc + hx), 0.0)) - 1e-3,
                     0.8 * rc * std::sin(0.5 * fill));
        out.seed_source.min = Vec3(-rc - hx, -hy, h + layer + 2e-3);
        out.seed_source.max = Vec3(-rc + hx, hy, h + hop_h - 2e-3);
    }
    const double sector_area = 0.5 * fill * (rho * rho - rhi * rhi);
    out.seeds_to_keep =
        std::max(1, static_cast<int>(std::lround(0.55 * sector_area * layer / v_seed)));
    out.domain.min = Vec3(-r1 - 20e-3, -r1 - 20e-3, -tube_len - 20e-3);
    out.domain.max = Vec3(r1 + 20e-3, r1 + 20e-3, h + hop_h + 30e-3);

    out.left_out = {
        options.every_part ? "hopper above the seed layer: seeds are inserted to keep the layer "
                             "(its lid is built over the fill zone)"
                           : "hopper above the seed layer and its lid: seeds are inserted to keep "
                             "the layer",
        options.every_part ? "" // the rim, hub and bottom face are built
                           : "disc rim, hub and bottom face: no seed reaches them (the hopper "
                             "and guard rings confine the seeds to the cell band)",
        clump ? "cell cross-section for a seed lying flat (W wide, T deep): the cell is sized "
                "for the clump standing on edge (1.05 T_max wide, W_mean deep)"
              : "cell cross-section for the clump's own W and T: the cell is sized for the "
                "volume-equivalent sphere the level simulates (1.05 d_max wide, 0.75 d deep)",
        "frame, drive shaft and gearbox: carry no seed (the shaft drive is the disc's motion)",
        "seed tube below its start and the furrow opener: the flight to the belt is the "
        "free-flight stage",
    };
    std::erase(out.left_out, std::string());
    out.dimensions = {
        {"cell_width_mm", width * 1e3},
        {"cell_entry_chamfer_mm", chamfer * 1e3},
        {"disc_thickness_mm", h * 1e3},
        {"disc_inner_radius_mm", r0 * 1e3},
        {"disc_outer_radius_mm", r1 * 1e3},
        {"cutoff_clearance_mm", cutoff_gap * 1e3},
        {"cutoff_plan_angle_deg", cutoff_plan_deg},
        {"cutoff_spring_preload_n", cutoff_preload_n},
        {"cutoff_spring_stiffness_n_m", cutoff_stiffness_n_m},
        {"cutoff_max_lift_mm", cutoff_lift * 1e3},
        {"knockout_width_mm", 0.6 * width * 1e3},
        {"seed_d_eq_mean_mm", d_eq * 1e3},
        {"seed_d_eq_max_mm", d_eq_max * 1e3},
        {"cell_sized_for_clump", clump ? 1.0 : 0.0},
        {"seed_width_mean_mm", w_mean * 1e3},
        {"seed_width_max_mm", w_max * 1e3},
        {"seed_tallest_seated_mm", tallest * 1e3},
        {"seed_thickness_max_mm", t_max * 1e3},
        {"hopper_inner_radius_mm", rhi * 1e3},
        {"hopper_outer_radius_mm", rho * 1e3},
        {"seed_layer_mm", layer * 1e3},
        {"outlet_hole_length_mm", (hole_half + hole_ahead) * rc * 1e3},
        {"outlet_hole_beyond_release_mm", hole_ahead * rc * 1e3},
        {"outlet_fall_travel_mm", fall_travel * 1e3},
        {"outlet_design_rpm", design_rpm},
        {"outlet_plane_depth_mm", tube_top * 1e3},
        {"meter_speed_rpm", ov.meter_speed_rpm},
    };
    return out;
}

} // namespace sowsim::meters
