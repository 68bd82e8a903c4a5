// Clump contact inertia and simultaneous sphere-pair counts for the time-step rule.
#include "sowsim/dem/clump_contact.hpp"

#include "pair_params.hpp"
#include "sowsim/dem/simulation.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace sowsim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

// 6 principal axes then a golden-angle spiral: a fixed, even cover of the unit sphere.
std::vector<Vec3> approach_directions() {
    std::vector<Vec3> d{Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                        -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
    constexpr int spiral = 122;
    for (int k = 0; k < spiral; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / spiral;
        const double rho = std::sqrt(1.0 - z * z);
        const double phi = k * kPi * (3.0 - std::sqrt(5.0));
        d.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
    }
    return d;
}

// The 24 rotations that map the axes onto the axes, then 24 spread ones (fixed quaternions from
// a 4-D golden-ratio sequence), so that results never depend on a random generator.
std::vector<Eigen::Matrix3d> relative_orientations() {
    std::vector<Eigen::Matrix3d> r;
    const std::array<std::array<int, 3>, 6> perms{
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    for (const auto& p : perms)
        for (int signs = 0; signs < 8; ++signs) {
            Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
            for (int row = 0; row < 3; ++row)
                m(row, p[row]) = (signs >> row & 1) ? -1.0 : 1.0;
            if (m.determinant() > 0.0)
                r.push_back(m);
        }
    const double g[4] = {0.8566748838545, 0.7338918566271, 0.6287067210378, 0.5385972572236};
    for (int k = 1; k <= 24; ++k) {
        double u[4];
        for (int c = 0; c < 4; ++c)
            u[c] = std::fmod(0.5 + k * g[c], 1.0);
        // Shoemake's uniform quaternion from three uniforms
        const double a = std::sqrt(1.0 - u[0]), b = std::sqrt(u[0]);
        const Quat q(a * std::sin(2.0 * kPi * u[1]), a * std::cos(2.0 * kPi * u[1]),
                     b * std::sin(2.0 * kPi * u[2]), b * std::cos(2.0 * kPi * u[2]));
        r.push_back(q.normalized().toRotationMatrix());
    }
    return r;
}

// Sphere pairs overlapping when b (rotated by rot) comes in from far along n until its deepest
// pair overlaps `overlap`: each pair's first separation s at which it overlaps that much, the
// largest of them places b; then every pair overlapping there is counted.
int contacts_along(const ClumpTemplate& a, const std::vector<Vec3>& b_offsets,
                   const std::vector<double>& b_radii, const Vec3& n, double overlap) {
    double s_place = -1e300;
    for (const auto& sa : a.spheres())
        for (std::size_t j = 0; j < b_offsets.size(); ++j) {
            const Vec3 p = sa.offset_m - b_offsets[j];
            const double len = sa.radius_m + b_radii[j] - overlap;
            const double pn = p.dot(n);
            const double disc = pn * pn - p.squaredNorm() + len * len;
            if (disc >= 0.0)
                s_place = std::max(s_place, pn + std::sqrt(disc));
        }
    int touching = 0;
    for (const auto& sa : a.spheres())
        for (std::size_t j = 0; j < b_offsets.size(); ++j) {
            const Vec3 d = sa.offset_m - (s_place * n + b_offsets[j]);
            const double reach = sa.radius_m + b_radii[j];
            touching += d.squaredNorm() < reach * reach ? 1 : 0;
        }
    return touching;
}
// The largest (p x u).I^-1 (p x u) over unit u = u.(px^T I^-1 px) u: the top eigenvalue.
double top_lever_eigenvalue(const Vec3& p, const Eigen::Matrix3d& inv_i) {
    Eigen::Matrix3d px;
    px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    const Eigen::Matrix3d q = px.transpose() * inv_i * px;
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(q).eigenvalues()(2);
}
} // namespace

double contact_mass_fraction(const ClumpTemplate& clump) {
    const Vec3& inertia = clump.principal_inertia_kg_m2();
    const double m = clump.mass_kg();
    if (!(m > 0.0) || !(inertia.minCoeff() > 0.0))
        return 1.0;
    const Eigen::Matrix3d inv_i = inertia.cwiseInverse().asDiagonal();
    double fraction = 1.0;
    for (const auto& s : clump.spheres())
        fraction = std::min(fraction, 1.0 / (1.0 + m * top_lever_eigenvalue(s.offset_m, inv_i)));
    return fraction;
}

int plane_contacts(const ClumpTemplate& clump, double overlap_m) {
    int most = clump.spheres().empty() ? 0 : 1;
    for (const Vec3& n : approach_directions()) {
        double support = -1e300;
        for (const auto& s : clump.spheres())
            support = std::max(support, s.offset_m.dot(n) + s.radius_m);
        int touching = 0;
        for (const auto& s : clump.spheres())
            touching += s.offset_m.dot(n) + s.radius_m > support - overlap_m ? 1 : 0;
        most = std::max(most, touching);
    }
    return most;
}

int pair_contacts(const ClumpTemplate& a, const ClumpTemplate& b, double overlap_m) {
    if (a.spheres().empty() || b.spheres().empty())
        return 0;
    const auto dirs = approach_directions();
    std::vector<Vec3> offsets(b.spheres().size());
    std::vector<double> radii(b.spheres().size());
    for (std::size_t j = 0; j < radii.size(); ++j)
        radii[j] = b.spheres()[j].radius_m;
    int most = 1;
    for (const Eigen::Matrix3d& rot : relative_orientations()) {
        for (std::size_t j = 0; j < radii.size(); ++j)
            offsets[j] = rot * b.spheres()[j].offset_m;
        for (const Vec3& n : dirs)
            most = std::max(most, contacts_along(a, offsets, radii, n, overlap_m));
    }
    return most;
}

double hertz_peak_overlap_m(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_m_s) {
    return std::pow(
        15.0 * m_eff_kg * speed_m_s * speed_m_s / (16.0 * e_eff_pa * std::sqrt(r_eff_m)), 0.4);
}

double damped_contacts_dt_s(double contact_time_s, double restitution, int contacts,
                            double mass_ratio) {
    double damp = 0.0; // c / sqrt(S m*) = 2 sqrt(5/6) |beta|, as mix_pair
    if (restitution < 1.0) {
        const double le = std::log(restitution);
        damp = 2.0 * std::sqrt(5.0 / 6.0) * std::abs(le) / std::sqrt(le * le + kPi * kPi);
    }
    // Hertz: t_c = 2.943 delta_max / v and S(delta_max) / m = 1.875 v^2 / delta_max^2
    const double w_tc = std::sqrt(1.875) * 2.868 / std::pow(15.0 / 16.0, 0.4);
    const double n = std::max(1, contacts);
    const double b = damp * std::sqrt(std::max(1.0, mass_ratio));
    // N x^2 + 2 N b x - 4 = 0, x = w dt
    const double x = -b + std::sqrt(b * b + 4.0 / n);
    return x * contact_time_s / w_tc;
}

namespace {
double e_eff_of(const Material& a, const Material& b, double restitution) {
    PairInteraction p;
    p.restitution = restitution;
    return detail::mix_pair(a, b, p).e_eff;
}
} // namespace

ClumpContactPair clump_contact_pair(const ClumpTemplate& a, double mass_a, const Material& ma,
                                    const ClumpTemplate& b, double mass_b, const Material& mb,
                                    double restitution) {
    const double mca = contact_mass_fraction(a) * mass_a;
    const double mcb = contact_mass_fraction(b) * mass_b;
    const double ra = a.min_radius_m();
    const double rb = b.min_radius_m();
    return {mass_a * mass_b / (mass_a + mass_b), mca * mcb / (mca + mcb), ra * rb / (ra + rb),
            e_eff_of(ma, mb, restitution), restitution};
}

ClumpContactPair clump_wall_pair(const ClumpTemplate& a, double mass_a, const Material& ma,
                                 const Material& wall, double restitution) {
    return {mass_a, contact_mass_fraction(a) * mass_a, a.min_radius_m(),
            e_eff_of(ma, wall, restitution), restitution};
}

double peak_overlap_m(const ClumpContactPair& p, double speed_m_s) {
    return hertz_peak_overlap_m(p.contact_mass_kg, p.r_eff_m, p.e_eff_pa, speed_m_s);
}

// N sphere pairs of one body pair share the load: the N-fold Hertz contact peaks at
// delta_1 N^(-2/5), where each pair's stiffness and damping are N^(-1/5) and N^(-1/10) of one
// pair's at delta_1; as contacts of duration t_c N^(1/10) the leapfrog edge then reads
// N^(4/5) (w_1 dt)^2 + 2 N^(9/10) c_1 dt / m_c < 4. (The count itself is taken at delta_1, the
// deeper overlap: it may count a pair that the shared load keeps apart.) The tangential springs
// are left out: their total force is capped at mu_s |F_n| (Coulomb), so they cannot run away on
// their own.
DampedLimit damped_limit(const ClumpContactPair& p, int contacts, double speed_m_s) {
    if (!(speed_m_s > 0.0))
        return {};
    DampedLimit out;
    out.contacts = contacts;
    out.mass_ratio = p.body_mass_kg / p.contact_mass_kg;
    out.contact_time_s = hertz_contact_time_s(p.contact_mass_kg, p.r_eff_m, p.e_eff_pa, speed_m_s);
    const double shared = std::pow(std::max(1, contacts), 0.1);
    out.dt_s =
        damped_contacts_dt_s(out.contact_time_s * shared, p.restitution, contacts, out.mass_ratio);
    return out;
}

DampedLimit damped_pair_limit(const ClumpTemplate& a, double mass_a, const Material& ma,
                              const ClumpTemplate& b, double mass_b, const Material& mb,
                              double restitution, double speed_m_s) {
    if (!(speed_m_s > 0.0))
        return {};
    const ClumpContactPair p = clump_contact_pair(a, mass_a, ma, b, mass_b, mb, restitution);
    return damped_limit(p, pair_contacts(a, b, peak_overlap_m(p, speed_m_s)), speed_m_s);
}

DampedLimit damped_wall_limit(const ClumpTemplate& a, double mass_a, const Material& ma,
                              const Material& wall, double restitution, double speed_m_s) {
    if (!(speed_m_s > 0.0))
        return {};
    const ClumpContactPair p = clump_wall_pair(a, mass_a, ma, wall, restitution);
    return damped_limit(p, plane_contacts(a, peak_overlap_m(p, speed_m_s)), speed_m_s);
}

} // namespace sowsim::dem
