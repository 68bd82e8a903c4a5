// Time-step stability check (dem.md "Time step and stability").
#include "simulation_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace sowsim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}
double e_eff(const Material& a, const Material& b) {
    return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus_pa() +
                  (1.0 - b.poisson * b.poisson) / b.youngs_modulus_pa());
}
} // namespace

double rayleigh_time_s(double radius_m, const Material& m) {
    return kPi * radius_m * std::sqrt(m.density_kg_m3 / m.shear_modulus_pa) /
           (0.1631 * m.poisson + 0.8766);
}

double hertz_contact_time_s(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_m_s) {
    return 2.868 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_eff_pa * e_eff_pa * speed_m_s), 0.2);
}

namespace {

// The smallest radius per particle material in use (present bodies and inserters) and the
// fastest body or inserted speed.
struct InUse {
    std::map<std::uint32_t, double> rmin;
    double vmax = 0.0;
};

InUse materials_in_use(const Simulation::Impl& im) {
    InUse u;
    auto note = [&](std::uint32_t m, double r) {
        auto it = u.rmin.find(m);
        if (it == u.rmin.end() || r < it->second)
            u.rmin[m] = r;
    };
    for (std::size_t i = 0; i < im.el.size(); ++i) {
        if (im.bodies[im.el.body_id[i]].kind == BodyKind::none)
            continue;
        note(im.el.material[i], im.el.radius[i]);
        u.vmax = std::max(u.vmax, std::sqrt(im.el.vx[i] * im.el.vx[i] + im.el.vy[i] * im.el.vy[i] +
                                            im.el.vz[i] * im.el.vz[i]));
    }
    for (const auto& ins : im.flow.inserters) {
        const auto& c = ins.config;
        const double r = c.clump ? im.templates[c.clump->value].min_radius_m()
                                 : 0.5 * c.diameters.min_diameter_m();
        note(c.material.value, r);
        u.vmax = std::max(u.vmax, c.velocity_m_s.norm() + std::sqrt(3.0) * c.velocity_jitter_m_s);
    }
    return u;
}

// The impact speed the contact time is taken at: the configured one, or the fastest body plus
// a fall across the domain along gravity plus the fastest moving wall point at the domain's
// corners.
double impact_speed(const Simulation::Impl& im, double vmax) {
    const double v = im.config.time_step_limits.max_impact_speed_m_s;
    if (v > 0.0)
        return v;
    const Vec3& g = im.config.gravity_m_s2;
    double fall = 0.0;
    if (g.norm() > 0.0) {
        const Vec3 ext = im.config.domain.max - im.config.domain.min;
        const double height = ext.cwiseProduct(g.cwiseAbs()).sum() / g.norm();
        fall = std::sqrt(2.0 * g.norm() * height);
    }
    double wall_speed = 0.0;
    for (const auto& w : im.walls) {
        if (!w.moving)
            continue;
        const double t = im.time_s();
        for (int k = 0; k < 8; ++k) {
            const Vec3 c((k & 1) ? im.config.domain.max.x() : im.config.domain.min.x(),
                         (k & 2) ? im.config.domain.max.y() : im.config.domain.min.y(),
                         (k & 4) ? im.config.domain.max.z() : im.config.domain.min.z());
            wall_speed = std::max(wall_speed, w.motion.velocity_at(t, c).norm());
        }
    }
    return vmax + fall + wall_speed;
}

// The shortest Hertz contact time at speed v over the smallest spheres of every material pair in
// use and of every material against every wall.
double shortest_contact_time_s(const Simulation::Impl& im,
                               const std::map<std::uint32_t, double>& rmin, double v) {
    double tmin = std::numeric_limits<double>::infinity();
    for (const auto& [ma, ra] : rmin) {
        const Material& a = im.materials.material(MaterialIdx{ma});
        const double mass_a = a.density_kg_m3 * 4.0 / 3.0 * kPi * ra * ra * ra;
        for (const auto& [mb, rb] : rmin) {
            const Material& b = im.materials.material(MaterialIdx{mb});
            const double mass_b = b.density_kg_m3 * 4.0 / 3.0 * kPi * rb * rb * rb;
            const double tc = hertz_contact_time_s(mass_a * mass_b / (mass_a + mass_b),
                                                   ra * rb / (ra + rb), e_eff(a, b), v);
            tmin = std::min(tmin, tc);
        }
        for (const auto& w : im.walls) {
            const Material& b = im.materials.material(MaterialIdx{w.material});
            tmin = std::min(tmin, hertz_contact_time_s(mass_a, ra, e_eff(a, b), v));
        }
    }
    return tmin;
}

} // namespace

TimeStepReport Simulation::time_step_report() const {
    const auto& im = *impl_;
    TimeStepReport rep;
    rep.dt_s = im.config.dt_s;
    const InUse u = materials_in_use(im);
    if (u.rmin.empty())
        return rep;
    rep.rayleigh_time_s = std::numeric_limits<double>::infinity();
    rep.smallest_radius_m = std::numeric_limits<double>::infinity();
    for (const auto& [m, r] : u.rmin) {
        rep.rayleigh_time_s = std::min(rep.rayleigh_time_s,
                                       rayleigh_time_s(r, im.materials.material(MaterialIdx{m})));
        rep.smallest_radius_m = std::min(rep.smallest_radius_m, r);
    }
    rep.rayleigh_fraction = rep.dt_s / rep.rayleigh_time_s;
    const double v = impact_speed(im, u.vmax);
    rep.impact_speed_m_s = v;
    rep.hertz_contact_time_s = std::numeric_limits<double>::infinity();
    if (v > 0.0)
        rep.hertz_contact_time_s = shortest_contact_time_s(im, u.rmin, v);
    rep.steps_per_contact = rep.hertz_contact_time_s / rep.dt_s;
    rep.clump = im.clump_step_limit(v);
    return rep;
}

std::string describe(const ClumpStepLimit& c) {
    if (c.contacts == 0)
        return "no clump limit (no clumps)";
    return "the damped stability limit " + fmt(c.dt_s) + " s of " + std::to_string(c.contacts) +
           " sphere pairs touching at once between " +
           (c.against_wall ? "a clump and a wall" : "two clumps") +
           ", each damped with the bodies' m* (" + fmt(c.mass_ratio) +
           " x the least inertia a contact meets; pairs counted at an overlap of " +
           fmt(c.counted_at_m) + " m, assumed: " +
           (c.counted_at_impact_speed ? "the peak overlap of one contact at the impact speed"
                                      : "the overlap guard's limit of the smaller sphere") +
           ")";
}

Result<void> Simulation::check_time_step() const {
    const TimeStepReport r = time_step_report();
    const auto& lim = impl_->config.time_step_limits;
    if (r.rayleigh_time_s <= 0.0)
        return {};
    std::string problems;
    if (r.rayleigh_fraction > lim.max_rayleigh_fraction)
        problems += "dt is " + fmt(r.rayleigh_fraction) +
                    " of the Rayleigh time T_R = " + fmt(r.rayleigh_time_s) +
                    " s of the smallest sphere (R = " + fmt(r.smallest_radius_m) +
                    " m), above the limit " + fmt(lim.max_rayleigh_fraction) + " T_R";
    if (r.steps_per_contact < lim.min_steps_per_contact) {
        if (!problems.empty())
            problems += "; ";
        problems += "the Hertz contact duration t_c = " + fmt(r.hertz_contact_time_s) +
                    " s at impact speed " + fmt(r.impact_speed_m_s) + " m/s spans only " +
                    fmt(r.steps_per_contact) + " steps (need >= " + fmt(lim.min_steps_per_contact) +
                    ")";
    }
    if (problems.empty())
        return {};
    // Only beside a sphere limit's refusal: on its own the clump limit is reported, not refused.
    if (r.dt_s > r.clump.dt_s)
        problems += "; dt is " + fmt(r.clump.dt_fraction) + " x " + describe(r.clump);
    const double dt_ok =
        std::min({lim.max_rayleigh_fraction * r.rayleigh_time_s,
                  r.hertz_contact_time_s / lim.min_steps_per_contact, r.clump.dt_s});
    return Error::at(ErrorCode::unstable_time_step, "/dt_s",
                     "time step " + fmt(r.dt_s) + " s is unstable: " + problems +
                         ". Use dt <= " + fmt(dt_ok) + " s, or set force_time_step to run anyway");
}

} // namespace sowsim::dem
