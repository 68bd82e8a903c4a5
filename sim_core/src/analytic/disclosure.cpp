#include "sowsim/analytic/disclosure.hpp"

#include <cmath>

namespace sowsim::analytic {
namespace {

class NotModelledList {
public:
    // `changed`: the scene's value differs from the device default (the user set it).
    void add(std::string field, std::string reason, bool changed) {
        list_.push_back({std::move(field), std::move(reason), changed});
    }
    std::vector<NotModelled> take() { return std::move(list_); }

private:
    std::vector<NotModelled> list_;
};

bool differs(double a, double b) {
    return !(a == b);
}

// Mass enters only the finger spoon's clamping balance; the other fill models work on sizes.
void seed_mass_not_modelled(NotModelledList& l, const SeedPopulation& seeds,
                            const SeedPopulation& defaults) {
    bool changed = seeds.classes.size() != defaults.classes.size();
    for (std::size_t i = 0; !changed && i < seeds.classes.size(); ++i)
        changed = differs(seeds.classes[i].mass_g.mean, defaults.classes[i].mass_g.mean) ||
                  differs(seeds.classes[i].mass_g.sd, defaults.classes[i].mass_g.sd);
    l.add("/scene/seeds/mixture/*/mass_g",
          "this device's fill model works on the seed sizes; the mass enters no number (only the "
          "finger spoon's clamping balance uses it)",
          changed);
}

void materials_not_modelled(NotModelledList& l) {
    l.add("/scene/seeds/material",
          "the analytic level uses no material values (density, stiffness, restitution, "
          "friction): its fill model stands for them",
          false);
}

class Assumptions {
public:
    void add(std::string name, double value, std::string basis) {
        list_.push_back({std::move(name), value, {}, std::move(basis)});
    }
    void text(std::string name, std::string value, std::string basis) {
        list_.push_back({std::move(name), 0.0, std::move(value), std::move(basis)});
    }
    void release(const ReleaseParams& r, const char* speed_basis) {
        add("/scene/release/release_speed_factor", r.release_speed_factor, speed_basis);
        add("/scene/release/release_jitter_s", r.release_jitter_s,
            "not printed: ejection timing scatter, sets the spacing CV with landing_jitter_m");
        add("/scene/release/landing_jitter_m", r.landing_jitter_m,
            "not printed: bounce and roll on the oiled belt");
        add("/scene/release/multiple_separation_sd_s", r.multiple_separation_sd_s,
            "not printed: how far behind the first seed the extras of a multiple cell leave");
    }
    void compensation(const CompensationParams& c) {
        if (c.mode == CompensationMode::self) {
            const SelfCompensationParams& s = c.self;
            add("/scene/compensation/self/motor_acceleration_rad_s2", s.motor_acceleration_rad_s2,
                "not printed: a 2 N m gear-motor output on about 0.01 kg m^2 of disc and drive");
            add("/scene/compensation/self/response_latency_s", s.response_latency_s,
                "not printed: controller and driver latency");
            add("/scene/compensation/self/response_latency_jitter_s", s.response_latency_jitter_s,
                "not printed");
            add("/scene/compensation/self/boost_landing_scatter_m", s.boost_landing_scatter_m,
                "not printed: calibrated against the study's reseed bands (compensation.md)");
            add("/scene/compensation/self/detection_probability", s.detection_probability,
                "not printed: an ideal sensor");
        } else if (c.mode == CompensationMode::auxiliary) {
            const AuxiliaryCompensationParams& a = c.auxiliary;
            add("/scene/compensation/auxiliary/offset_x_m", a.offset_x_m,
                "not printed: our layout");
            add("/scene/compensation/auxiliary/offset_height_m", a.offset_height_m,
                "not printed: our layout");
            add("/scene/compensation/auxiliary/release_speed_m_s", a.release_speed_m_s,
                "not printed");
            add("/scene/compensation/auxiliary/release_angle_deg", a.release_angle_deg,
                "not printed");
            add("/scene/compensation/auxiliary/response_jitter_s", a.response_jitter_s,
                "not printed: calibrated against the study's bands");
            add("/scene/compensation/auxiliary/landing_jitter_m", a.landing_jitter_m,
                "not printed");
            add("/scene/compensation/auxiliary/empty_probability", a.empty_probability,
                "not printed: the reseeder's own miss rate");
            add("/scene/compensation/auxiliary/double_probability", a.double_probability,
                "not printed: the reseeder's own double rate");
        }
    }
    std::vector<Assumption> take() { return std::move(list_); }

private:
    std::vector<Assumption> list_;
};

// The published defaults every device's entries compare against.
const DeviceScene& published_defaults() {
    static const DeviceScene defaults;
    return defaults;
}

// Each device's own entries, one overload per device (dispatched by visit_params); d is the
// device's published defaults.
void device_not_modelled(NotModelledList& l, const CellWheelParams& p, const DeviceScene&) {
    const CellWheelParams& d = published_defaults().cell_wheel;
    const CellWheelGeometry& g = p.geometry;
    const CellWheelGeometry& dg = d.geometry;
    l.add("/scene/geometry/rows",
          "one row is simulated: rows side by side do not interact in the analytic level",
          g.rows != dg.rows);
    l.add("/scene/geometry/hull_base_diameter_mm",
          "the fill model uses the height ratio xi = h/d only (agitation, the cap friction rule "
          "2h/d > tan phi); d itself only sets the reported hull_sphere_radius_mm",
          differs(g.hull_base_diameter_mm, dg.hull_base_diameter_mm));
    l.add("/scene/geometry/hull_distance_mm",
          "the study gives no closed form for the hulls' distance L_s from the cell: it is not "
          "in the fill model",
          differs(g.hull_distance_mm, dg.hull_distance_mm));
    l.add("/scene/geometry/brush_diameter_mm",
          "the brush acts through its surface-speed ratio only",
          differs(g.brush_diameter_mm, dg.brush_diameter_mm));
    if (g.opening_override_mm)
        l.add("/scene/geometry/guide_slot_angle_deg",
              "the opening D_n is opening_override_mm (the study's 8.1 mm), not B + A1, so the "
              "slot reaches only the reported slot length and storage depth; set "
              "opening_override_mm to null to derive D_n from the slot",
              differs(g.guide_slot_angle_deg, dg.guide_slot_angle_deg));
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_not_modelled(NotModelledList& l, const FingerSpoonParams& p, const DeviceScene&) {
    const FingerSpoonParams& d = published_defaults().finger_spoon;
    const FingerSpoonGeometry& g = p.geometry;
    const FingerSpoonGeometry& dg = d.geometry;
    const char* stages = "only the filling zone sets the fill time and the clamp's entry; the "
                         "brush clearing, guiding and dropping are no stages of the analytic "
                         "level (an extra that entered stays)";
    l.add("/scene/geometry/clearing_zone_deg", stages,
          differs(g.clearing_zone_deg, dg.clearing_zone_deg));
    l.add("/scene/geometry/guiding_zone_deg", stages,
          differs(g.guiding_zone_deg, dg.guiding_zone_deg));
    l.add("/scene/geometry/dropping_zone_deg", stages,
          differs(g.dropping_zone_deg, dg.dropping_zone_deg));
    l.add("/scene/geometry/clamping_width_mm",
          "W enters the design-rule checks only; the fill model uses the depth L and the "
          "opening of the groove",
          differs(g.clamping_width_mm, dg.clamping_width_mm));
    l.add("/scene/geometry/cam_base_radius_mm",
          "the groove's travels (cam_segments) set the opening; the base circle radius does "
          "not change a travel",
          differs(g.cam_base_radius_mm, dg.cam_base_radius_mm));
    const ClampingParams& c = p.clamping;
    const ClampingParams& dc = d.clamping;
    const char* range = "the design speed range of the reported clamping limit; the fill "
                        "uses the clamp at the scene's own omega";
    l.add("/scene/clamping/omega_min_rad_s", range, differs(c.omega_min_rad_s, dc.omega_min_rad_s));
    l.add("/scene/clamping/omega_max_rad_s", range, differs(c.omega_max_rad_s, dc.omega_max_rad_s));
    bool width_changed = p.seeds.classes.size() != d.seeds.classes.size();
    for (std::size_t i = 0; !width_changed && i < p.seeds.classes.size(); ++i)
        width_changed = differs(p.seeds.classes[i].width_mm.mean, d.seeds.classes[i].width_mm.mean);
    l.add("/scene/seeds/mixture/*/width_mm",
          "the seed enters the opening with its thickness and fills the spoon with its "
          "length; its width enters only the design-rule check 1.5 w >= W",
          width_changed);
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

void device_not_modelled(NotModelledList& l, const PickupFingerParams& p, const DeviceScene&) {
    const PickupFingerParams& d = published_defaults().pickup_finger;
    const PickupFingerGeometry& g = p.geometry;
    const PickupFingerGeometry& dg = d.geometry;
    l.add("/scene/geometry/splint_width_mm",
          "the tuber's entry depends on the splint distance and length; the width is in no "
          "formula of the study",
          differs(g.splint_width_mm, dg.splint_width_mm));
    const char* spring = "the leaf spring's compliance is reported (kinematics "
                         "spring_compliance_mm_per_n) but the clamp force enters neither the "
                         "fill nor the clearing model";
    l.add("/scene/geometry/spring_thickness_mm", spring,
          differs(g.spring_thickness_mm, dg.spring_thickness_mm));
    l.add("/scene/geometry/spring_width_mm", spring,
          differs(g.spring_width_mm, dg.spring_width_mm));
    l.add("/scene/geometry/spring_length_mm", spring,
          differs(g.spring_length_mm, dg.spring_length_mm));
    l.add("/scene/geometry/clamp_length_mm", spring,
          differs(g.clamp_length_mm, dg.clamp_length_mm));
    l.add("/scene/geometry/spring_modulus_pa", spring,
          differs(g.spring_modulus_pa, dg.spring_modulus_pa));
    // The gaps live in the scene layer (scene::SplintGaps), which knows whether they were set.
    const char* gaps = "the splint gaps are checked against the tuber sizes; the fill model "
                       "does not use them";
    l.add("/scene/geometry/splint_gap_min_mm", gaps, false);
    l.add("/scene/geometry/splint_gap_fill_mm", gaps, false);
    l.add("/scene/geometry/splint_gap_drop_mm", gaps, false);
    l.add("/scene/seeds/mixture/*/width_mm",
          "the tuber enters with its largest and leaves with its smallest size; the middle "
          "size (our reading W = (largest + smallest) / 2) is in no formula",
          false);
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_assumptions(Assumptions& a, const CellWheelParams& p) {
    const CellWheelFillModel& f = p.fill;
    a.add("/scene/fill/fill_angle_deg", f.fill_angle_deg,
          "not printed: our reading of the hopper opening");
    a.add("/scene/fill/entry_rate_1_s", f.entry_rate_1_s,
          "calibrated to the study's calibration point (29.75 r/min, xi 0.43, layer 53.92 mm)");
    a.add("/scene/fill/speed_exponent", f.speed_exponent,
          "our reading: how sharply entry fails toward the edge-drop limit speed");
    a.add("/scene/fill/xi_sensitivity", f.xi_sensitivity, "not printed");
    a.add("/scene/fill/no_hull_factor", f.no_hull_factor, "not printed");
    a.add("/scene/fill/janssen_length_mm", f.janssen_length_mm,
          "hopper width 60 mm (not printed) / (4 tan 24.6 deg (1 - sin 30.05 deg))");
    a.add("/scene/fill/extra_rate_1_s", f.extra_rate_1_s,
          "calibrated to the study's calibration point (multiple 2.97 %)");
    a.add("/scene/fill/brush_removal_ref", f.brush_removal_ref, "not printed");
    a.add("/scene/fill/brush_exponent", f.brush_exponent, "our reading");
    a.text("seed size spread", "printed maximum = mean + 2 sd; mass sd 10 % of the mean",
           "the study prints mean and maximum only");
    a.release(p.release, "our reading: the ejector throws the seed at about the rim speed");
}

void device_assumptions(Assumptions& a, const FingerSpoonParams& p) {
    const FingerSpoonFillModel& f = p.fill;
    const ClampingParams& c = p.clamping;
    a.add("/scene/fill/capture_rate_1_s", f.capture_rate_1_s,
          "calibrated to the study's round-large point (88.41 %) and mixture (87.11 %)");
    a.add("/scene/fill/gap_per_adjust", f.gap_per_adjust,
          "not printed: how far the arc arm lowers the filling-zone groove per mm");
    a.add("/scene/fill/softness_mm", f.softness_mm, "not printed");
    a.add("/scene/fill/extra_base", f.extra_base, "calibrated with capture_rate_1_s");
    a.add("/scene/fill/room_gain", f.room_gain, "not printed");
    a.add("/scene/fill/gap_gain", f.gap_gain, "not printed");
    a.add("/scene/fill/unstable_loss", f.unstable_loss, "not printed");
    a.add("/scene/clamping/spring_force_n", c.spring_force_n, "not printed");
    a.add("/scene/clamping/friction_coefficient", c.friction_coefficient,
          "not printed: taken so that round large seed gives the study's 33.8 deg at 5.3 "
          "rad/s");
    a.add("/scene/clamping/finger_mass_kg", c.finger_mass_kg, "not printed");
    a.text("spoon opening", "S_close - S(phase) of the groove, the roller's travel 1:1",
           "the study gives the travels, not the linkage (the DEM builder reads it alike)");
    a.text("cam segments", "standard laws placed at the zone boundaries",
           "the study's phases and motion angles disagree");
    a.text("seed mass spread", "sd 10 % of the 1000-seed mass / 1000", "not printed");
    a.release(p.release, "our reading: about the spoon speed");
}

void device_assumptions(Assumptions& a, const HorizontalDiscParams& p) {
    const HorizontalDiscGeometry& g = p.geometry;
    const HorizontalDiscFillModel& f = p.fill;
    a.add("/scene/geometry/cell_radius_mm", g.cell_radius_mm, "not printed: a common maize disc");
    a.add("/scene/geometry/cell_length_mm", g.cell_length_mm,
          "not printed: holds the largest seeds (mean + 2 sd) with a little play");
    a.add("/scene/geometry/fill_zone_deg", g.fill_zone_deg,
          "not printed: the arc under the seed mass");
    a.add("/scene/fill/entry_efficiency", f.entry_efficiency,
          "not printed: seed layer packing 0.6 x one orientation in three that fits the cell");
    a.add("/scene/fill/speed_exponent", f.speed_exponent, "our reading");
    a.add("/scene/fill/extra_entry_share", f.extra_entry_share,
          "not printed: the first seed covers most of the opening");
    a.text("Dan Yu 508 sizes", "11.5 x 8.5 x 5.0 mm, sd 0.8 mm",
           "only the 1000-seed mass is printed; sizes of the generic dent maize row");
    a.add("/scene/release/drop_height_m", p.release.drop_height_m,
          "not printed: the no-till unit's seed tube");
    a.add("/scene/release/release_angle_deg", p.release.release_angle_deg, "not printed");
    a.release(p.release, "our reading: the seed leaves at the cell speed");
}

void device_assumptions(Assumptions& a, const PickupFingerParams& p) {
    const PickupFingerFillModel& f = p.fill;
    a.add("/scene/fill/fill_angle_deg", f.fill_angle_deg, "not printed: our reading");
    a.add("/scene/fill/capture_rate_1_s", f.capture_rate_1_s,
          "calibrated to the study's calibration point (90.3 / 6.1 / 3.6 %)");
    a.add("/scene/fill/speed_exponent", f.speed_exponent, "our reading");
    a.add("/scene/fill/hold_length_per_size", f.hold_length_per_size, "not printed");
    a.add("/scene/fill/hold_softness_mm", f.hold_softness_mm, "not printed");
    a.add("/scene/fill/knock_coeff", f.knock_coeff, "not printed");
    a.add("/scene/fill/extra_entry_share", f.extra_entry_share,
          "calibrated to the study's multiple index 6.1 %");
    a.add("/scene/fill/clear_coeff", f.clear_coeff, "not printed");
    a.add("/scene/geometry/clearing_release_angle_deg", p.geometry.clearing_release_angle_deg,
          "not printed: where the clearing roller throws an extra off");
    a.text("tuber sample", "whole tubers", "the study does not say which sample it measured");
    a.release(p.release, "our reading: about the disc speed");
}

} // namespace

std::vector<NotModelled> analytic_not_modelled(const DeviceScene& scene) {
    NotModelledList l;
    visit_params(scene, [&](const auto& p) { device_not_modelled(l, p, scene); });
    materials_not_modelled(l);
    return l.take();
}

std::vector<Assumption> analytic_assumptions(const DeviceScene& scene) {
    Assumptions a;
    visit_params(scene, [&a](const auto& p) { device_assumptions(a, p); });
    a.compensation(scene.compensation);
    return a.take();
}

} // namespace sowsim::analytic
