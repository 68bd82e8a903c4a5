#include "finger_spoon_report.hpp"

#include "sowsim/common/number_text.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::meters::detail::spoon {
namespace {

// The fewest spheres per seed whose clump fits every weighted class's mean seed within the fit's
// tolerances (seed_shapes.hpp): its thickness is the seed's T, so it enters the filling slot
// edge-on wherever T is narrower than the slot. 0 when no count up to 16 fits every class.
int fewest_clump_spheres(const analytic::SeedPopulation& seeds) {
    for (int n = 2; n <= 16; ++n) {
        bool all = true;
        for (const analytic::SeedClass& c : seeds.classes) {
            if (!(c.weight > 0.0))
                continue;
            double m[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
            std::sort(m, m + 3, [](double a, double b) { return a > b; });
            if (!fit_seed_clump(shape_of_class(c.name), {1e-3 * m[0], 1e-3 * m[1], 1e-3 * m[2]},
                                n)) {
                all = false;
                break;
            }
        }
        if (all)
            return n;
    }
    return 0;
}

std::vector<std::string> left_out(const SpoonLayout& l) {
    return {
        "cam groove and rollers: no seed touches them; the groove acts through each finger's "
        "SpringFollower (travel from cam_segments, arc arm)",
        "arc arm linkage: only its effect on the filling-zone groove is modelled",
        "drive shaft, bearings, frame: carry no seed",
        "seed hopper above the chamber: the seed mass is kept by insertion (seed_source)",
        "single bristles: the pig-bristle brush is one comb with a spoon-sized window that gives "
        "way as a whole along the spoons' path (" +
            num4(kBrushPreloadN) + " N + " + num4(kBrushStiffnessNm) + " N/m, up to " +
            num4(1e3 * l.brush_give_m) + " mm)",
        "seed tube below the outlet: the fall to the belt is the free-flight stage",
        "gravity and centrifugal load on the finger follower (the engine's follower feels only "
        "the spring, the groove and the seeds)"};
}

// The filling slot and the largest one-sphere seed (kOneSphereRule) of the population.
struct SlotFigures {
    double slot_end_mm = 0.0, slot_centre_mm = 0.0, top_entry_mm = 0.0;
    double d_eq_max_mm = 0.0, t_of_max_mm = 0.0;
    std::string class_of_max;
    int clump_spheres = 0;
};

// The filling slot. With the flat face (one sphere per seed) the cup's ends lie on the face's
// closed line, so between them and the opened face the slot is the filling opening wide; at the
// cup's deepest point W / 2 more. With the face that follows the cup it is a crescent as wide
// (along the opening v) as the filling opening plus the closed gap, from end to end. The design
// rule 1.5 w >= W >= 1.2 t sizes it to the seed's thickness: a flat seed drops into it edge-on
// through the spoon's inner end (which faces up at the bottom of the plate). The open top of the
// spoon faces along the horizontal axis; the sloping chamber floor feeds the seed mass onto it,
// and a seed lying on it enters where it fits the opened pocket's outline (the cup's length by
// the slot at its deepest point). The spoon's height (one seed width) does not bound the entry: a
// seed standing out of the pocket is still clamped while its centre lies below the finger's top
// edge (every class: half a seed below one seed width).
SlotFigures slot_figures(const SpoonLayout& l) {
    SlotFigures f;
    f.slot_end_mm = l.groove.filling_opening_mm + 1e3 * l.closed_gap;
    f.slot_centre_mm = f.slot_end_mm + (l.face_follows_cup ? 0.0 : 1e3 * l.cup_depth);
    f.top_entry_mm = std::min(f.slot_centre_mm, 1e3 * 2.0 * l.half_len);
    // Every class must fit: a mixture whose large classes cannot enter would fill with its
    // small seeds only and report their fill as the mixture's.
    for (const analytic::SeedClass& c : l.params->seeds.classes) {
        if (!(c.weight > 0.0))
            continue;
        double m[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
        std::sort(m, m + 3, [](double a, double b) { return a > b; });
        const double d = 1e3 * one_sphere_diameter_m(kOneSphereRule, shape_of_class(c.name),
                                                     {1e-3 * m[0], 1e-3 * m[1], 1e-3 * m[2]});
        if (d > f.d_eq_max_mm) {
            f.d_eq_max_mm = d;
            f.t_of_max_mm = c.thickness_mm.mean;
            f.class_of_max = c.name;
        }
    }
    f.clump_spheres = fewest_clump_spheres(l.params->seeds);
    return f;
}

// Empty where the one-sphere seed fits the slot or the open top.
std::string one_sphere_refusal(const SlotFigures& f, const SpoonLayout& l) {
    if (!(f.d_eq_max_mm > f.slot_end_mm && f.d_eq_max_mm > f.top_entry_mm))
        return {};
    const std::string remedy =
        f.clump_spheres > 0
            ? "set dem.spheres_per_seed >= " + std::to_string(f.clump_spheres) +
                  " in the job (the fewest spheres whose clump fits every class's mean "
                  "seed with its length, width and thickness: a clump T thick enters the "
                  "slot edge-on), or use dem_fine"
            : "use dem_fine (multi-sphere seeds fitted to length, width and thickness)";
    return "one sphere per seed cannot represent the finger-spoon clamp: the filling slot "
           "between the spoon's ends and the opened finger is " +
           num4(f.slot_end_mm) + " mm wide (" + num4(f.slot_centre_mm) +
           " mm at the cup's deepest point, W / 2 = " + num4(1e3 * l.cup_depth) +
           " mm more), sized to the seed's thickness (class " + f.class_of_max + ": mean " +
           num4(f.t_of_max_mm) + " mm, a flat seed enters edge-on), while its one-sphere seed (" +
           describe(kOneSphereRule) + ", " + num4(f.d_eq_max_mm) +
           " mm) does not fit it, nor the spoon's open top (" + num4(f.top_entry_mm) +
           " mm: the opened pocket's narrowest side), so its seeds would fill no spoon; " + remedy;
}

std::vector<std::string> assumptions(const SpoonLayout& l, const SlotFigures& f,
                                     const GeometryOptions& options, double pile_top,
                                     const MeterGeometry& out) {
    std::vector<std::string> list = {
        "finger-spoon brush: the comb gives way along the spoons' path against " +
            num4(kBrushPreloadN) + " N preload + " + num4(kBrushStiffnessNm) + " N/m, mass " +
            num4(1e3 * kBrushMassKg) + " g, damping " + num4(kBrushDampingNsM) + " N s/m, up to " +
            num4(1e3 * l.brush_give_m) +
            " mm (not published: the preload strips a free seed, a seed pinched by a spoon "
            "pushes it aside)",
        "finger-spoon spoon height: the spoons and fingers stand " + num4(1e3 * l.spoon_height) +
            " mm out of the plate (not published: one seed width, the mean width of the four "
            "graded maize classes; the seed lies with its length along the cup and its "
            "thickness across it, so a taller spoon holds a second seed over the clamped one)",
        "finger-spoon seed chamber: the floor beyond the spoon tops slopes " +
            num4(kFloorSlopeDeg) +
            " deg down to the plate (not published: steeper than maize slides on steel, so the "
            "seed mass reaches the spoons' open tops)",
        "finger-spoon seed mass: " + std::to_string(out.seeds_to_keep) +
            " seeds kept in the lower half of the meter, what fills the chamber at rest up to " +
            num4(-1e3 * pile_top) +
            " mm below the axis, one seed length below the chamber end wall's window (not "
            "published: the study's seed level is not given)"};
    list.push_back(
        l.face_follows_cup
            ? "finger-spoon moving spoon: its face follows the fixed cup's arc, closed " +
                  num4(1e3 * kClosedGapM) +
                  " mm in front of it, and the groove's travel moves it 1:1 along the cup's "
                  "opening (not published: the study gives the travels, not the follower "
                  "linkage), so the spring clamps a seed of any thickness; an end plate on the "
                  "plate closes the pair's outer end out to the moving spoon's corner at the "
                  "filling opening, and the housing stands " +
                  num4(1e3 * (l.r_housing - l.r_end_plate)) +
                  " mm outside it (not published: half the thinnest clump sphere's radius, so "
                  "no seed is wedged between a moving edge and the housing)"
            : "finger-spoon moving spoon (one sphere per seed): its face is flat on the cup's "
              "major axis, " +
                  num4(1e3 * l.cup_depth) +
                  " mm from the cup's deepest point when closed, thinner than every one-sphere "
                  "seed (a face that follows the cup leaves a " +
                  num4(f.slot_end_mm + 1e3 * kClosedGapM) +
                  " mm crescent, which the larger classes' spheres cannot enter as the real seed "
                  "does edge-on); with clump seeds the face follows the cup");
    if (out.one_sphere_rule == OneSphereRule::thickness_clump)
        list.push_back(
            "finger-spoon " + std::to_string(options.spheres_per_seed) +
            "-sphere seed (one_sphere_rule thickness_clump): " +
            describe(OneSphereRule::thickness_clump) +
            "; not a clump fitted to the seed's volume, which with so few spheres no larger than "
            "T / 2 must be thicker than the seed and so could not enter the " +
            num4(f.slot_end_mm) + " mm gap between the spoons edge-on as the real seed does");
    if (options.spheres_per_seed == 1)
        list.push_back(
            std::string("finger-spoon one-sphere seed (one_sphere_rule ") +
            to_string(kOneSphereRule) + "): " + describe(kOneSphereRule) +
            ", not the volume-equivalent sphere of fidelity.md (largest class mean " +
            num4(f.d_eq_max_mm) +
            " mm): a flat kernel fills the pocket edge-on with its length and width, which "
            "the seed's mean extent represents better than its volume; the density is what "
            "keeps the 1000-seed mass");
    return list;
}

std::vector<std::pair<std::string, double>> dimensions(const SpoonLayout& l, const SlotFigures& f,
                                                       double pile_top) {
    const double to_deg = 1.0 / kDeg;
    return {
        {"filling_slot_end_mm", f.slot_end_mm},
        {"filling_slot_centre_mm", f.slot_centre_mm},
        {"open_top_entry_mm", f.top_entry_mm},
        {"seed_thickness_of_largest_sphere_mm", f.t_of_max_mm},
        {"one_sphere_seed_diameter_max_mm", f.d_eq_max_mm},
        {"fewest_clump_spheres_per_seed", static_cast<double>(f.clump_spheres)},
        {"spoon_pitch_deg", l.pitch * to_deg},
        {"spoon_pair_span_deg", l.footprint * to_deg},
        {"spoon_height_mm", 1e3 * l.spoon_height},
        {"cup_depth_mm", 1e3 * l.cup_depth},
        {"spoon_inner_radius_mm", 1e3 * l.r_in},
        {"spoon_outer_radius_mm", 1e3 * l.r_out},
        {"hub_radius_mm", 1e3 * l.r_hub},
        {"housing_radius_mm", 1e3 * l.r_housing},
        {"pair_end_plate_radius_mm", l.face_follows_cup ? 1e3 * l.r_end_plate : 0.0},
        {"chamber_outer_radius_mm", 1e3 * l.r_chamber},
        {"plate_radius_mm", 1e3 * l.r_plate},
        {"cover_gap_mm", 1e3 * l.cover_gap},
        {"chamber_floor_radius_at_cover_mm", 1e3 * l.r_floor_cover},
        {"chamber_floor_slope_deg", kFloorSlopeDeg},
        {"brush_give_mm", 1e3 * l.brush_give_m},
        {"brush_angle_deg", wrap_pi(l.brush_angle) * to_deg},
        {"brush_window_mm", 1e3 * (l.window_hi - l.window_lo)},
        {"brush_window_top_mm", 1e3 * l.brush_window_top},
        {"arc_arm_groove_shift_mm", l.groove.shift_mm},
        {"groove_closed_travel_mm", l.groove.closed_travel_mm},
        {"groove_outer_radius_mm", 1e3 * l.groove_outer_m},
        {"finger_filling_opening_mm", l.groove.filling_opening_mm},
        {"finger_max_opening_mm", 1e3 * l.max_opening},
        {"finger_closed_gap_mm", 1e3 * l.closed_gap},
        {"finger_face_follows_cup", l.face_follows_cup ? 1.0 : 0.0},
        {"finger_follower_mass_g", 1e3 * l.follower_mass},
        {"spring_preload_n", l.params->clamping.spring_force_n},
        {"spring_stiffness_n_m", l.stiffness},
        {"pocket_capture_radius_mm", 1e3 * l.capture_radius},
        {"seed_pile_top_z_mm", 1e3 * pile_top},
        {"meter_omega_rad_s", l.omega},
    };
}

} // namespace

void describe_finger_spoon(const SpoonLayout& l, const GeometryOptions& options, double pile_top_m,
                           MeterGeometry& out) {
    out.left_out = left_out(l);
    out.one_sphere_rule = thickness_clump_spheres(options.spheres_per_seed)
                              ? OneSphereRule::thickness_clump
                              : kOneSphereRule;
    const SlotFigures f = slot_figures(l);
    out.one_sphere_refusal = one_sphere_refusal(f, l);
    out.assumptions = assumptions(l, f, options, pile_top_m, out);
    out.dimensions = dimensions(l, f, pile_top_m);
}

} // namespace sowsim::meters::detail::spoon
