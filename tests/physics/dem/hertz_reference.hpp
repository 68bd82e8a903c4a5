// Closed-form references the DEM physics tests compare the engine against. Each formula carries its
// source (derivations: the project specification, dem_verification.md; cases: tests/data).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::test::ref {

inline double youngs_from_shear(double shear_pa, double poisson) {
    return 2.0 * shear_pa * (1.0 + poisson);
}
inline double shear_from_youngs(double youngs_pa, double poisson) {
    return youngs_pa / (2.0 * (1.0 + poisson));
}

// 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j (LIGGGHTS createYeff, EDEM Hertz-Mindlin page).
inline double effective_youngs(double e_i, double nu_i, double e_j, double nu_j) {
    return 1.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j);
}
// Against a rigid body (E_j -> infinity) only the sphere's term is left.
inline double effective_youngs_rigid(double e_i, double nu_i) {
    return e_i / (1.0 - nu_i * nu_i);
}

// 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j (LIGGGHTS createGeff).
inline double effective_shear(double g_i, double nu_i, double g_j, double nu_j) {
    return 1.0 / ((2.0 - nu_i) / g_i + (2.0 - nu_j) / g_j);
}

// beta = ln e / sqrt(ln^2 e + pi^2) (LIGGGHTS createBetaEff).
inline double damping_beta(double restitution) {
    const double l = std::log(restitution);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

inline double sphere_mass(double radius_m, double density) {
    return 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m * density;
}

// Elastic Hertz impact at approach speed v (dem_verification.md section 1, "Hertz closed forms").
inline double hertz_max_overlap(double m_eff, double r_eff, double e_eff, double v) {
    return std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
}
inline double hertz_force(double r_eff, double e_eff, double overlap) {
    return 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(overlap, 1.5);
}
inline double hertz_contact_duration(double m_eff, double r_eff, double e_eff, double v) {
    return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
}

// Impulse-weighted mean overlap of an elastic Hertz impact, as a fraction of the peak overlap:
// <delta> = integral(F delta dt) / integral(F dt) / delta_max. Universal (the normalised impact
// x'' = -x^1.5 has one shape); integrated here with RK4 (~0.8225 in the half-sine approximation).
inline double hertz_mean_overlap_fraction() {
    double x = 0.0, v = 1.0, t_int_f = 0.0, t_int_fx = 0.0, x_max = 0.0;
    const double h = 1e-4;
    auto acc = [](double xx) { return xx > 0 ? -std::pow(xx, 1.5) : 0.0; };
    do {
        const double k1x = v, k1v = acc(x);
        const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x);
        const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x);
        const double k4x = v + h * k3v, k4v = acc(x + h * k3x);
        x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        if (x > 0) {
            const double f = std::pow(x, 1.5);
            t_int_f += f * h;
            t_int_fx += f * x * h;
            x_max = std::max(x_max, x);
        }
    } while (x > 0);
    return t_int_fx / t_int_f / x_max;
}

// The engine (as LIGGGHTS) applies tangential forces with the contact-radius lever arm
// c = R - delta/2, not R. In gross sliding |F_t| = mu F_n(t) throughout, so
//   I dw = mu int F_n (R - delta/2) dt = mu R int F_n dt (1 - <delta>/(2R)),
// <delta> = int(F_n delta dt)/int(F_n dt) the impulse-weighted overlap (hertz_mean_overlap_fraction
// times the elastic peak overlap; damping at e = 0.98 / e = 1 neglected): the spin is the
// rigid-body value times this factor. The centre velocity does not depend on the lever.
inline double sliding_spin_lever_factor(double m_eff, double r_eff, double e_eff, double v_normal,
                                        double radius_m) {
    return 1.0 - hertz_mean_overlap_fraction() * hertz_max_overlap(m_eff, r_eff, e_eff, v_normal) /
                     (2.0 * radius_m);
}

// Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (EDEM, dem.md "Time step").
inline double rayleigh_time(double radius_m, double density, double shear_pa, double poisson) {
    return std::numbers::pi * radius_m * std::sqrt(density / shear_pa) /
           (0.1631 * poisson + 0.8766);
}

// Chung & Ooi test 4, rigid-body gross sliding (tan theta > 3.5 mu (1+e)).
inline double t4_tangential_restitution(double mu, double e, double theta_rad) {
    return 1.0 - mu * (1.0 + e) / std::tan(theta_rad);
}
inline double t4_spin_out(double mu, double e, double speed, double theta_rad, double radius_m) {
    return 5.0 * mu * (1.0 + e) * speed * std::cos(theta_rad) / (2.0 * radius_m);
}
inline double t4_rebound_angle_rad(double mu, double e, double theta_rad) {
    return std::atan((std::tan(theta_rad) - 3.5 * mu * (1.0 + e)) / e);
}

// MFiX DEM02: apex height after k bounces h_k = (h0 - r) e^(2k) + r.
inline double bounce_height(double h0_m, double radius_m, double e, int k) {
    return (h0_m - radius_m) * std::pow(e, 2 * k) + radius_m;
}

// MFiX DEM04: sliding sphere on a rough plane, no rolling resistance.
inline double slip_end_time(double u0, double mu, double g) {
    return 2.0 * u0 / (7.0 * mu * g);
}
inline double rolling_speed_after_slip(double u0) {
    return 5.0 / 7.0 * u0;
}

// Sliding phase with a CDT rolling torque mu_r F_n R opposing the spin (own rigid-body derivation,
// dem_verification.md section 3): slip ends at t1 = v0 / (g (3.5 mu - 2.5 mu_r)), then the sphere
// rolls with deceleration (5/7) mu_r g.
inline double cdt_slip_end_time(double v0, double mu, double mu_r, double g) {
    return v0 / (g * (3.5 * mu - 2.5 * mu_r));
}
inline double cdt_rolling_deceleration(double mu_r, double g) {
    return 5.0 / 7.0 * mu_r * g;
}

} // namespace sowsim::test::ref
