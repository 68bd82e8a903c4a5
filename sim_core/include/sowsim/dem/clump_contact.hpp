// sowsim::dem — what a rigid clump brings to the time-step rule (dem.md "Time step and
// stability"): the inertia a contact on one of its spheres meets, and how many sphere pairs
// two clumps (or a clump and a flat wall) can touch through at once.
//
// Every sphere pair between two clumps is a Hertz contact of its own, damped with the two BODIES'
// effective mass m* (dem.md; LIGGGHTS' multisphere and EDEM do the same). A body pair touching
// through N sphere pairs therefore carries N springs and N dashpots of that size, and the explicit
// step must be stable for their sum, not for one pair.
#pragma once

#include "sowsim/dem/clump_template.hpp"
#include "sowsim/dem/material.hpp"

#include <limits>

namespace sowsim::dem {

// The least effective mass, as a fraction of the body mass, that a contact normal through the
// centre of one of the clump's spheres meets: 1/m_c = 1/m + (d x n).I^-1 (d x n), d the sphere
// centre from the centre of mass, minimised over the spheres and the normal directions n.
// A sphere fixed in a clump moves with the body's inertia, never with its own volume's mass.
double contact_mass_fraction(const ClumpTemplate& clump);

// The most component spheres that touch one flat wall when the clump is pressed `overlap_m` into
// it, over every orientation (sampled on 6 axes and 122 spiral directions).
int plane_contacts(const ClumpTemplate& clump, double overlap_m);

// The most sphere pairs that touch at once when clump b is pushed onto clump a along their
// centre line until the deepest pair overlaps `overlap_m`, over a fixed sample of 128 approach
// directions (the 6 principal axes among them) and 48 relative orientations (the 24 axis-aligned
// rotations among them, so that flat faces can meet square on). A sampled estimate, not a bound.
int pair_contacts(const ClumpTemplate& a, const ClumpTemplate& b, double overlap_m);

// Peak Hertz overlap of one head-on contact: delta = (15 m* v^2 / (16 E* sqrt R*))^(2/5).
double hertz_peak_overlap_m(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_m_s);

// The largest step at which `contacts` equal Hertz contacts of one body pair, each at its peak
// stiffness S = 2 E* sqrt(R* delta) of a contact lasting `contact_time_s` (computed with the
// inertia m_c the contact meets) and damped with 2 sqrt(5/6) |beta| sqrt(S m*), are stable in
// the leapfrog step: N (w dt)^2 + 2 N c dt / m_c < 4 with w^2 = S / m_c, c / m_c = damping
// factor x w sqrt(mass_ratio), mass_ratio = m* / m_c >= 1. At peak overlap w t_c = 4.03.
double damped_contacts_dt_s(double contact_time_s, double restitution, int contacts,
                            double mass_ratio);

// The damped multi-contact step limit of one body pair (or a body and a flat wall).
struct DampedLimit {
    double dt_s = std::numeric_limits<double>::infinity();
    int contacts = 0;        // simultaneous sphere pairs counted (pair_contacts / plane_contacts)
    double mass_ratio = 1.0; // m* of the bodies over the least m_c a contact meets
    double contact_time_s = 0.0; // t_c with that m_c
};

// One body pair (or a body and a flat wall) as the limit sees one of its sphere pairs: the bodies'
// m* (the dashpot's mass; against a wall the clump's mass), the least inertia m_c a contact meets
// (contact_mass_fraction of each body, in series), R* of the two smallest spheres (a wall: the
// smallest sphere's radius), E* and the pair's restitution. Speed-free: a caller that keeps it
// (and the sphere-pair count) evaluates the limit at any impact speed without the geometry.
struct ClumpContactPair {
    double body_mass_kg = 0.0;
    double contact_mass_kg = 0.0;
    double r_eff_m = 0.0;
    double e_eff_pa = 0.0;
    double restitution = 1.0;
};
ClumpContactPair clump_contact_pair(const ClumpTemplate& a, double mass_a, const Material& ma,
                                    const ClumpTemplate& b, double mass_b, const Material& mb,
                                    double restitution);
ClumpContactPair clump_wall_pair(const ClumpTemplate& a, double mass_a, const Material& ma,
                                 const Material& wall, double restitution);
// Peak overlap of one of the pair's sphere contacts at `speed_m_s` (hertz_peak_overlap_m at m_c).
double peak_overlap_m(const ClumpContactPair& p, double speed_m_s);
// The limit of the pair touching through `contacts` sphere pairs at once (see damped_pair_limit);
// infinite for a speed <= 0.
DampedLimit damped_limit(const ClumpContactPair& p, int contacts, double speed_m_s);
// Clumps a and b of body masses mass_a, mass_b (their own density) and materials ma, mb with
// restitution e, meeting at speed v: the normal leapfrog limit for the sphere pairs
// pair_contacts counts at the peak overlap delta_1 of one contact, each at the inertia m_c
// (contact_mass_fraction) and sharing the load (the N-fold contact peaks at delta_1 N^(-2/5):
// damped_contacts_dt_s at t_c N^(1/10)).
DampedLimit damped_pair_limit(const ClumpTemplate& a, double mass_a, const Material& ma,
                              const ClumpTemplate& b, double mass_b, const Material& mb,
                              double restitution, double speed_m_s);
// Clump a against a flat wall (m* = the clump's mass; plane_contacts).
DampedLimit damped_wall_limit(const ClumpTemplate& a, double mass_a, const Material& ma,
                              const Material& wall, double restitution, double speed_m_s);
// The tighter of two limits.
inline const DampedLimit& tighter(const DampedLimit& x, const DampedLimit& y) {
    return y.dt_s < x.dt_s ? y : x;
}

} // namespace sowsim::dem
