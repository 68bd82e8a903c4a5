// Chung & Ooi (2011) benchmark tests 1-8 against the closed forms and reference values of
// tests/data/dem_verification_cases.json (inputs, expected values and tolerances from the file).
#include "dem_test_support.hpp"
#include "hertz_reference.hpp"
#include "verification_cases.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <string>

namespace sowsim::test {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

struct Sphere {
    double radius_m, density, youngs_pa, poisson;
    double mass() const { return ref::sphere_mass(radius_m, density); }
};

Sphere sphere_inputs(const nlohmann::json& c) {
    return {number(c, "inputs/radius_m"), number(c, "inputs/density"), number(c, "inputs/E_Pa"),
            number(c, "inputs/poisson")};
}

// ---- Test 1: two identical spheres, elastic normal impact ----------------------------------
void run_test1(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double v = number(c, "inputs/velocity_each_m_s");
    dem::MaterialTable mats;
    const auto m = mats.add(material_from_youngs("sphere", s.density, s.youngs_pa, s.poisson));
    mats.set_pair(m, m, {number(c, "inputs/restitution"), number(c, "inputs/friction"), 0.0});
    const double e_eff = ref::effective_youngs(s.youngs_pa, s.poisson, s.youngs_pa, s.poisson);
    const double tc = ref::hertz_contact_duration(s.mass() / 2, s.radius_m / 2, e_eff, 2 * v);
    auto sim = make_simulation(quiet_config(tc / 1000.0, 0.2), mats);
    const double gap = 2 * v * 10 * sim.config().dt_s;
    const auto a = add_sphere(sim, s.radius_m, m, Vec3(-s.radius_m - gap / 2, 0, 0), Vec3(v, 0, 0));
    const auto b = add_sphere(sim, s.radius_m, m, Vec3(s.radius_m + gap / 2, 0, 0), Vec3(-v, 0, 0));
    const double ke0 = sim.energies().kinetic_j();
    const auto rec = step_through_impact(sim, 5000);
    ASSERT_TRUE(rec.separated);
    EXPECT_NEAR(rec.max_overlap_m, number(c, "expected/max_overlap_m"),
                number(c, "tolerance/max_overlap_rel") * number(c, "expected/max_overlap_m"));
    EXPECT_NEAR(rec.max_normal_force_n, number(c, "expected/max_normal_force_N"),
                number(c, "tolerance/max_normal_force_rel") *
                    number(c, "expected/max_normal_force_N"));
    EXPECT_NEAR(rec.contact_duration_s, number(c, "expected/contact_duration_s"),
                number(c, "tolerance/contact_duration_rel") *
                    number(c, "expected/contact_duration_s"));
    EXPECT_NEAR(rec.time_of_max_force_s, number(c, "expected/time_of_max_force_s"),
                number(c, "tolerance/contact_duration_rel") *
                    number(c, "expected/time_of_max_force_s"));
    const double rebound = number(c, "expected/rebound_speed_each_m_s");
    const double tol = number(c, "tolerance/rebound_speed_rel") * rebound;
    EXPECT_NEAR(sim.velocity(a).x(), -rebound, tol);
    EXPECT_NEAR(sim.velocity(b).x(), rebound, tol);
    EXPECT_NEAR(sim.energies().kinetic_j() / ke0, 1.0, number(c, "tolerance/energy_rel"));
}

TEST(ChungOoi, Test1TwoSpheresElasticGlass) {
    run_test1("chung_ooi_T1_two_spheres_elastic_glass");
}
TEST(ChungOoi, Test1TwoSpheresElasticLimestone) {
    run_test1("chung_ooi_T1_two_spheres_elastic_limestone");
}

// A sphere of the case's material falling onto a 1000x stiffer plane at z = 0.
struct PlaneImpact {
    dem::MaterialTable mats;
    dem::MaterialIdx sphere_mat, wall_mat;
};

PlaneImpact plane_materials(const Sphere& s, const dem::PairInteraction& pair) {
    PlaneImpact p;
    const auto mat = material_from_youngs("sphere", s.density, s.youngs_pa, s.poisson);
    p.sphere_mat = p.mats.add(mat);
    p.wall_mat = p.mats.add(rigid_wall_like(mat));
    p.mats.set_pair(p.sphere_mat, p.sphere_mat, pair);
    p.mats.set_pair(p.sphere_mat, p.wall_mat, pair);
    p.mats.set_pair(p.wall_mat, p.wall_mat, pair);
    return p;
}

double wall_effective_youngs(const Sphere& s) {
    return ref::effective_youngs(s.youngs_pa, s.poisson, 1000.0 * s.youngs_pa, s.poisson);
}

struct ObliqueResult {
    Vec3 v, w;
    double e_normal;       // realised v_n' / v_n
    Vec3 contact_velocity; // of the lowest point of the sphere after the impact
};

// Sphere approaching the plane z = 0 with velocity v0 and spin w0; steps through the impact.
ObliqueResult plane_impact(const Sphere& s, const dem::PairInteraction& pair,
                           const dem::ContactOptions& options, const Vec3& v0, const Vec3& w0,
                           double steps_per_contact = 1000.0) {
    auto p = plane_materials(s, pair);
    const double tc =
        ref::hertz_contact_duration(s.mass(), s.radius_m, wall_effective_youngs(s), -v0.z());
    auto cfg = quiet_config(tc / steps_per_contact, 1.0);
    cfg.contact = options;
    cfg.skin_m = 0.25 * s.radius_m;
    cfg.domain = {Vec3(-1, -1, -1) * 1e3 * s.radius_m, Vec3(1, 1, 1) * 1e3 * s.radius_m};
    auto sim = make_simulation(cfg, p.mats);
    add_floor(sim, p.wall_mat);
    const double gap = -v0.z() * 10 * cfg.dt_s;
    const auto id = add_sphere(sim, s.radius_m, p.sphere_mat, Vec3(0, 0, s.radius_m + gap), v0, w0);
    const auto rec = step_through_impact(sim, static_cast<std::int64_t>(20 * steps_per_contact));
    EXPECT_TRUE(rec.separated);
    ObliqueResult r;
    r.v = sim.velocity(id);
    r.w = sim.angular_velocity(id);
    r.e_normal = r.v.z() / -v0.z();
    r.contact_velocity = r.v + r.w.cross(Vec3(0, 0, -s.radius_m));
    return r;
}

// ---- Test 2: elastic impact on a rigid plane ------------------------------------------------
void run_test2(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double v = number(c, "inputs/normal_velocity_m_s");
    auto p =
        plane_materials(s, {number(c, "inputs/restitution"), number(c, "inputs/friction"), 0.0});
    const double tc =
        ref::hertz_contact_duration(s.mass(), s.radius_m, wall_effective_youngs(s), v);
    auto sim = make_simulation(quiet_config(tc / 1000.0, 2.0), p.mats);
    const auto wall = add_floor(sim, p.wall_mat);
    const auto id = add_sphere(sim, s.radius_m, p.sphere_mat,
                               Vec3(0, 0, s.radius_m + 10 * v * sim.config().dt_s), Vec3(0, 0, -v));
    double max_wall_force = 0.0;
    ImpactRecord rec;
    bool touched = false;
    for (int k = 0; k < 5000; ++k) {
        ASSERT_TRUE(run_ok(sim, 1));
        // the wall feels the sphere's push: -z force on the wall, same magnitude
        max_wall_force = std::max(max_wall_force, -sim.wall_load(wall).force_n.z());
        const auto cs = sim.contacts();
        for (const auto& ci : cs)
            rec.max_overlap_m = std::max(rec.max_overlap_m, ci.overlap_m);
        if (!cs.empty()) {
            touched = true;
            rec.contact_duration_s += sim.config().dt_s;
        } else if (touched) {
            break;
        }
    }
    const auto& x = c.at("expected").at("with_wall_E_1000x");
    const double d_exp = x.at("max_overlap_m").get<double>(),
                 f_exp = x.at("max_normal_force_N").get<double>();
    EXPECT_NEAR(rec.max_overlap_m, d_exp, number(c, "tolerance/max_overlap_rel") * d_exp);
    EXPECT_NEAR(max_wall_force, f_exp, number(c, "tolerance/max_normal_force_rel") * f_exp);
    EXPECT_NEAR(rec.contact_duration_s, number(c, "expected/contact_duration_s"),
                number(c, "tolerance/contact_duration_rel") *
                    number(c, "expected/contact_duration_s"));
    for (int k = 0; k < 20; ++k)
        ASSERT_TRUE(run_ok(sim, 1));
    const double vr = number(c, "expected/rebound_speed_m_s");
    EXPECT_NEAR(sim.velocity(id).z(), vr, number(c, "tolerance/rebound_speed_rel") * vr);
}

TEST(ChungOoi, Test2RigidPlaneAlAlloy) {
    run_test2("chung_ooi_T2_sphere_rigid_plane_elastic_Al_alloy");
}
TEST(ChungOoi, Test2RigidPlaneMgAlloy) {
    run_test2("chung_ooi_T2_sphere_rigid_plane_elastic_Mg_alloy");
}

// ---- Test 3: restitution sweep (tension allowed: e_out = e_in; clipped: the table) ----------
double table_value(const nlohmann::json& table, double e) {
    for (const auto& [key, value] : table.items())
        if (std::abs(std::stod(key) - e) < 1e-9)
            return value.get<double>();
    throw std::runtime_error("no table entry for e = " + std::to_string(e));
}

void run_test3(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double v = number(c, "inputs/normal_velocity_m_s"),
                 tol = number(c, "tolerance/rebound_ratio_abs");
    const auto& clipped = c.at("expected").at("rebound_ratio_if_normal_force_clipped_at_zero");
    for (const auto& e_json : c.at("inputs").at("restitution_in")) {
        const double e = e_json.get<double>();
        dem::ContactOptions opt;
        opt.rolling = dem::RollingModel::none;
        const dem::PairInteraction pair{e, number(c, "inputs/friction"), 0.0};
        const auto tension = plane_impact(s, pair, opt, Vec3(0, 0, -v), Vec3::Zero());
        EXPECT_NEAR(tension.e_normal, e, tol) << "tension allowed, e_in " << e;
        opt.clip_tensile_normal = true;
        const auto clip = plane_impact(s, pair, opt, Vec3(0, 0, -v), Vec3::Zero());
        EXPECT_NEAR(clip.e_normal, table_value(clipped, e), tol) << "clipped, e_in " << e;
    }
}

TEST(ChungOoi, Test3RestitutionAlOxide) {
    run_test3("chung_ooi_T3_restitution_sweep_Al_oxide");
}
TEST(ChungOoi, Test3RestitutionCastIron) {
    run_test3("chung_ooi_T3_restitution_sweep_cast_iron");
}

// The reference integration of the cases file caps the total tangential force and clips F_n >= 0.
dem::ContactOptions reference_integration_options() {
    dem::ContactOptions opt;
    opt.rolling = dem::RollingModel::none;
    opt.coulomb = dem::CoulombLimit::total_force;
    opt.clip_tensile_normal = true;
    return opt;
}

// ---- Test 4: oblique impact, constant speed, incident angle 5..85 deg ----------------------
void run_test4(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double speed = number(c, "inputs/speed_m_s"), mu = number(c, "inputs/friction");
    const double threshold = number(c, "expected/gross_sliding_threshold_deg");
    const double rel_slide = number(c, "tolerance/sliding_regime_rel");
    const double rel_sub = number(c, "tolerance/sub_threshold_vs_reference_integration_rel");
    const double abs_deg = number(c, "tolerance/sub_threshold_rebound_abs_deg");
    const dem::PairInteraction pair{number(c, "inputs/restitution"), mu, 0.0};
    for (const auto& row : c.at("expected").at("reference_integration_all_angles")) {
        const double th_deg = row.at("incident_deg").get<double>(), th = th_deg * deg;
        SCOPED_TRACE("incident " + std::to_string(th_deg) + " deg");
        // Below the threshold the starred reference values have no closed form to correct for the
        // engine's default lever arm c = R - delta/2 (LIGGGHTS), and the stick-regime spin is
        // sensitive to it: at 5 deg a re-run of the spec's reference integration
        // (reference_integration_t4.py) gives 12.26 rad/s with c = R and 12.88 with c = R -
        // delta/2, and it reproduces every starred T4 value (both materials) to 3-4 digits only
        // with c = R. So that comparison runs with the reference's lever c = R; the sliding regime
        // keeps the engine default and corrects the closed form for it (sliding_spin_lever_factor).
        auto options = reference_integration_options();
        if (th_deg < threshold)
            options.lever = dem::TangentialLever::sphere_radius;
        const auto r = plane_impact(
            s, pair, options, Vec3(speed * std::sin(th), 0, -speed * std::cos(th)), Vec3::Zero());
        const double et = r.v.x() / (speed * std::sin(th));
        const double w_abs = std::abs(r.w.y());
        const double rebound_deg = std::atan2(r.contact_velocity.x(), r.v.z()) / deg;
        if (th_deg > threshold + 2.0) {
            // rigid-body gross sliding with the realised normal restitution, the spin reduced by
            // the engine's lever arm R - delta/2 (sliding_spin_lever_factor; 0.1-0.2 % here)
            const double e = r.e_normal;
            const double lever = ref::sliding_spin_lever_factor(
                s.mass(), s.radius_m, wall_effective_youngs(s), speed * std::cos(th), s.radius_m);
            const double et_ref = ref::t4_tangential_restitution(mu, e, th);
            const double w_ref = ref::t4_spin_out(mu, e, speed, th, s.radius_m) * lever;
            const double reb_ref = std::atan2(speed * std::sin(th) * et_ref - s.radius_m * w_ref,
                                              e * speed * std::cos(th)) /
                                   deg;
            EXPECT_NEAR(et, et_ref, rel_slide * et_ref);
            EXPECT_NEAR(w_abs, w_ref, rel_slide * w_ref);
            EXPECT_NEAR(rebound_deg, reb_ref, rel_slide * std::abs(reb_ref));
        } else if (th_deg < threshold - 2.0) {
            const double et_ref = row.at("et").get<double>(),
                         w_ref = row.at("omega_out_abs").get<double>();
            EXPECT_NEAR(et, et_ref, rel_sub * et_ref);
            EXPECT_NEAR(w_abs, w_ref, rel_sub * w_ref);
            EXPECT_NEAR(rebound_deg, row.at("rebound_contact_deg").get<double>(), abs_deg);
        }
    }
}

TEST(ChungOoi, Test4ObliqueAlOxide) {
    run_test4("chung_ooi_T4_oblique_constant_speed_Al_oxide");
}
TEST(ChungOoi, Test4ObliqueAlAlloy) {
    run_test4("chung_ooi_T4_oblique_constant_speed_Al_alloy");
}

// ---- Test 5: constant normal speed, varying tangential speed (Maw's normalised curves) ------
void run_test5(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double vn = number(c, "inputs/normal_velocity_m_s"), mu = number(c, "inputs/friction");
    const dem::PairInteraction pair{number(c, "inputs/restitution"), mu, 0.0};
    for (const auto& row : c.at("expected").at("reference_integration")) {
        const double psi1 = row.at("psi1").get<double>();
        SCOPED_TRACE("psi1 " + std::to_string(psi1));
        const auto r = plane_impact(s, pair, reference_integration_options(),
                                    Vec3(psi1 * mu * vn, 0, -vn), Vec3::Zero());
        const double psi2 = r.contact_velocity.x() / (mu * r.v.z());
        // spin part of the contact-point velocity, normalised: negative when it opposes the slip
        const double omega = r.w.cross(Vec3(0, 0, -s.radius_m)).x() / (mu * vn);
        double psi2_ref = row.at("psi2").get<double>(),
               omega_ref = row.at("r_omega_over_mu_vn").get<double>();
        double tol = number(c, "tolerance/transition_vs_reference_abs");
        if (psi1 >= 7.0) {
            // gross sliding: the rigid-body plateau with the engine's lever arm R - delta/2
            // (polyethylene overlaps 2.7 % of R at 5 m/s, which moves Omega by 0.055). With the
            // spin reduced by the factor 1 - k (sliding_spin_lever_factor) and the centre velocity
            // unchanged (the force is mu F_n either way), Omega = Omega_ref (1 - k) and, since
            // psi2 = v_t'/(mu v_n') + Omega v_n/v_n' (v_n' = v_n at e = 1),
            // psi2 = psi2_ref - k Omega_ref.
            const double k =
                1.0 - ref::sliding_spin_lever_factor(s.mass(), s.radius_m, wall_effective_youngs(s),
                                                     vn, s.radius_m);
            psi2_ref -= omega_ref * k;
            omega_ref *= 1.0 - k;
            tol = number(c, "tolerance/sliding_regime_abs");
        }
        EXPECT_NEAR(psi2, psi2_ref, tol);
        EXPECT_NEAR(omega, omega_ref, tol);
    }
}

TEST(ChungOoi, Test5ObliqueSteel) {
    run_test5("chung_ooi_T5_oblique_constant_normal_steel");
}
TEST(ChungOoi, Test5ObliquePolyethylene) {
    run_test5("chung_ooi_T5_oblique_constant_normal_polyethylene");
}

// ---- Test 6: spinning sphere dropped on a plane ---------------------------------------------
void run_test6(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double vn = number(c, "inputs/normal_velocity_m_s"), mu = number(c, "inputs/friction");
    const dem::PairInteraction pair{number(c, "inputs/restitution"), mu, 0.0};
    for (const auto& row : c.at("expected").at("reference_integration")) {
        const double w0 = row.at("omega_in").get<double>();
        SCOPED_TRACE("omega_in " + std::to_string(w0));
        const Vec3 spin(0, w0, 0);
        const double vt0 = spin.cross(Vec3(0, 0, -s.radius_m)).x(); // contact-point slip before
        const auto r =
            plane_impact(s, pair, reference_integration_options(), Vec3(0, 0, -vn), spin);
        const double beta = -r.contact_velocity.x() / vt0;
        const auto& capped = row.at("capped_nontensile");
        EXPECT_NEAR(r.e_normal, capped.at("e_real").get<double>(), 2e-3);
        const double q = 3.5 * mu * (1.0 + r.e_normal) * vn / std::abs(vt0);
        if (q < 0.95) {
            EXPECT_NEAR(beta, q - 1.0, number(c, "tolerance/sliding_regime_abs")) << "q " << q;
        } else {
            EXPECT_NEAR(beta, capped.at("beta").get<double>(),
                        number(c, "tolerance/stick_regime_vs_reference_abs"))
                << "q " << q;
        }
    }
}

TEST(ChungOoi, Test6SpinningSphereAlAlloy) {
    run_test6("chung_ooi_T6_spinning_sphere_on_plane_Al_alloy");
}
TEST(ChungOoi, Test6SpinningSphereNylon) {
    run_test6("chung_ooi_T6_spinning_sphere_on_plane_nylon");
}

// ---- Test 7: two spheres with opposite spins: equal surface velocities, no slip -------------
void run_test7(const std::string& name) {
    SCOPED_TRACE(name);
    const auto& c = verification_case(name);
    const Sphere s = sphere_inputs(c);
    const double v = number(c, "inputs/normal_velocity_each_m_s"),
                 e = number(c, "inputs/restitution");
    dem::MaterialTable mats;
    const auto m = mats.add(material_from_youngs("sphere", s.density, s.youngs_pa, s.poisson));
    mats.set_pair(m, m, {e, number(c, "inputs/friction"), 0.0});
    const double e_eff = ref::effective_youngs(s.youngs_pa, s.poisson, s.youngs_pa, s.poisson);
    const double tc = ref::hertz_contact_duration(s.mass() / 2, s.radius_m / 2, e_eff, 2 * v);
    for (const double th_deg : {5.0, 30.0, 60.0, 85.0}) {
        const double w = (v / s.radius_m) * std::tan(th_deg * deg); // omega = (0.2/0.1) tan(theta)
        SCOPED_TRACE("omega " + std::to_string(w));
        auto sim = make_simulation(quiet_config(tc / 1000.0, 2.0), mats);
        const double gap = 2 * v * 10 * sim.config().dt_s;
        const auto a = add_sphere(sim, s.radius_m, m, Vec3(-s.radius_m - gap / 2, 0, 0),
                                  Vec3(v, 0, 0), Vec3(0, w, 0));
        const auto b = add_sphere(sim, s.radius_m, m, Vec3(s.radius_m + gap / 2, 0, 0),
                                  Vec3(-v, 0, 0), Vec3(0, -w, 0));
        ASSERT_TRUE(step_through_impact(sim, 20000).separated);
        EXPECT_NEAR(sim.angular_velocity(a).y(), w, number(c, "tolerance/omega_rel") * w);
        EXPECT_NEAR(sim.angular_velocity(b).y(), -w, number(c, "tolerance/omega_rel") * w);
        EXPECT_NEAR(sim.velocity(a).z(), 0.0, number(c, "tolerance/tangential_velocity_abs"));
        EXPECT_NEAR(sim.velocity(b).z(), 0.0, number(c, "tolerance/tangential_velocity_abs"));
        // tension allowed (default): the normal rebound is e v each, to the 1 % restitution gate
        EXPECT_NEAR(sim.velocity(a).x(), -e * v, 0.01 * e * v);
        EXPECT_NEAR(sim.velocity(b).x(), e * v, 0.01 * e * v);
    }
}

TEST(ChungOoi, Test7TwoSpinningSpheresAlAlloy) {
    run_test7("chung_ooi_T7_two_spheres_spin_Al_alloy");
}
TEST(ChungOoi, Test7TwoSpinningSpheresCopper) {
    run_test7("chung_ooi_T7_two_spheres_spin_copper");
}

// ---- Test 8: small spinning sphere on a quasi-infinite large sphere (case B, normal G) -------
TEST(ChungOoi, Test8SmallSphereOnLargeSphereSliding) {
    const auto& c = verification_case("chung_ooi_T8_small_sphere_on_large_sphere_spin");
    // "materials as in Test 6": Al alloy from that case
    const Sphere s =
        sphere_inputs(verification_case("chung_ooi_T6_spinning_sphere_on_plane_Al_alloy"));
    const double r_large = number(c, "inputs/large_radius_m");
    const double density_factor =
        std::stod(c.at("inputs").at("large_density").get<std::string>()); // "1000x small"
    const double vn = number(c, "inputs/normal_velocity_m_s"), mu = number(c, "inputs/friction");
    dem::MaterialTable mats;
    const auto small = mats.add(material_from_youngs("small", s.density, s.youngs_pa, s.poisson));
    const auto large =
        mats.add(material_from_youngs("large", density_factor * s.density, s.youngs_pa, s.poisson));
    const dem::PairInteraction pair{number(c, "inputs/restitution"), mu, 0.0};
    mats.set_pair(small, small, pair);
    mats.set_pair(small, large, pair);
    mats.set_pair(large, large, pair);
    const double e_eff = ref::effective_youngs(s.youngs_pa, s.poisson, s.youngs_pa, s.poisson);
    const double r_eff = s.radius_m * r_large / (s.radius_m + r_large);
    const double tc = ref::hertz_contact_duration(s.mass(), r_eff, e_eff, vn);
    int sliding_cases = 0;
    for (const double th_deg : {70.0, 75.0, 80.0, 85.0}) {
        const double w0 = (vn / s.radius_m) * std::tan(th_deg * deg);
        SCOPED_TRACE("incident " + std::to_string(th_deg));
        auto cfg = quiet_config(tc / 1000.0, 3.0);
        cfg.contact = reference_integration_options();
        auto sim = make_simulation(cfg, mats);
        const double gap = vn * 10 * cfg.dt_s;
        const auto big = add_sphere(sim, r_large, large, Vec3(0, 0, -r_large));
        const Vec3 spin(0, w0, 0);
        const auto id =
            add_sphere(sim, s.radius_m, small, Vec3(0, 0, s.radius_m + gap), Vec3(0, 0, -vn), spin);
        ASSERT_TRUE(step_through_impact(sim, 20000).separated);
        // velocities relative to the (barely moving) large sphere
        const Vec3 dv = sim.velocity(id) - sim.velocity(big);
        const double e_real = dv.z() / vn;
        const double vt0 = spin.cross(Vec3(0, 0, -s.radius_m)).x();
        const double vt1 = (dv + sim.angular_velocity(id).cross(Vec3(0, 0, -s.radius_m))).x();
        const double q = 3.5 * mu * (1 + e_real) * vn / std::abs(vt0);
        if (q >= 0.95)
            continue;
        ++sliding_cases;
        EXPECT_NEAR(-vt1 / vt0, q - 1.0, number(c, "tolerance/sliding_regime_abs")) << "q " << q;
    }
    EXPECT_GE(sliding_cases, 3);
}

} // namespace
} // namespace sowsim::test
