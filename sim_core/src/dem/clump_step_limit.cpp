// The clump damped multi-contact limit of the time-step report (ClumpStepLimit, simulation.hpp).
#include "simulation_impl.hpp"

#include <algorithm>
#include <set>
#include <vector>

namespace sowsim::dem {

namespace {

// The materials clump bodies carry: those of the clump bodies present and of the clump inserters.
std::set<std::uint32_t> clump_materials(const Simulation::Impl& im) {
    std::set<std::uint32_t> out;
    for (std::size_t c = 0; c < im.cl.size(); ++c)
        if (im.bodies[im.cl.body_id[c]].kind == BodyKind::clump)
            out.insert(im.cl.material[c]);
    for (const auto& ins : im.flow.inserters)
        if (ins.config.clump)
            out.insert(ins.config.material.value);
    return out;
}

std::set<std::uint32_t> wall_materials(const Simulation::Impl& im) {
    std::set<std::uint32_t> out;
    for (const auto& w : im.walls)
        out.insert(w.material);
    return out;
}

// The body mass the engine gives template t in material m (insert_clump_body).
double body_mass(const Simulation::Impl& im, std::uint32_t t, std::uint32_t m) {
    return im.materials.material(MaterialIdx{m}).density_kg_m3 * im.templates[t].volume_m3();
}

// The overlap the sphere pairs are counted at: the peak overlap at the configured impact speed,
// else the guard's deepest accepted overlap of the smaller sphere.
void count_overlap(const Simulation::Impl& im, detail::ClumpPairTerms& e, double smaller_r) {
    const double v = im.config.time_step_limits.max_impact_speed_m_s;
    e.counted_at_impact_speed = v > 0.0;
    e.counted_at_m = e.counted_at_impact_speed ? peak_overlap_m(e.pair, v)
                                               : im.config.guards.max_overlap_fraction * smaller_r;
}

detail::ClumpPairTerms pair_terms(const Simulation::Impl& im, std::uint32_t ta, std::uint32_t ma,
                                  std::uint32_t tb, std::uint32_t mb, double restitution) {
    const ClumpTemplate& a = im.templates[ta];
    const ClumpTemplate& b = im.templates[tb];
    detail::ClumpPairTerms e;
    e.pair = clump_contact_pair(a, body_mass(im, ta, ma), im.materials.material(MaterialIdx{ma}), b,
                                body_mass(im, tb, mb), im.materials.material(MaterialIdx{mb}),
                                restitution);
    count_overlap(im, e, std::min(a.min_radius_m(), b.min_radius_m()));
    e.contacts = pair_contacts(a, b, e.counted_at_m);
    return e;
}

detail::ClumpPairTerms wall_terms(const Simulation::Impl& im, std::uint32_t ta, std::uint32_t ma,
                                  std::uint32_t mw, double restitution) {
    const ClumpTemplate& a = im.templates[ta];
    detail::ClumpPairTerms e;
    e.pair = clump_wall_pair(a, body_mass(im, ta, ma), im.materials.material(MaterialIdx{ma}),
                             im.materials.material(MaterialIdx{mw}), restitution);
    count_overlap(im, e, a.min_radius_m());
    e.contacts = plane_contacts(a, e.counted_at_m);
    return e;
}

// The limit of one pair at speed v, its terms sampled the first time the pair is met. A material
// pair without interaction values is skipped (run() refuses it with its own error).
void note_pair(const Simulation::Impl& im, ClumpStepLimit& best, std::array<std::uint32_t, 4> key,
               double v) {
    const bool wall = key[2] == detail::kWallKey;
    auto it = im.clump_pairs.find(key);
    if (it == im.clump_pairs.end()) {
        const auto pair = im.materials.pair(MaterialIdx{key[1]}, MaterialIdx{key[3]});
        if (!pair)
            return;
        const double e = pair->restitution;
        it = im.clump_pairs
                 .emplace(key, wall ? wall_terms(im, key[0], key[1], key[3], e)
                                    : pair_terms(im, key[0], key[1], key[2], key[3], e))
                 .first;
    }
    const detail::ClumpPairTerms& t = it->second;
    const DampedLimit lim = damped_limit(t.pair, t.contacts, v);
    if (!(lim.dt_s < best.dt_s))
        return;
    best.dt_s = lim.dt_s;
    best.contacts = lim.contacts;
    best.mass_ratio = lim.mass_ratio;
    best.against_wall = wall;
    best.counted_at_m = t.counted_at_m;
    best.counted_at_impact_speed = t.counted_at_impact_speed;
}

} // namespace

ClumpStepLimit Simulation::Impl::clump_step_limit(double impact_m_s) const {
    ClumpStepLimit best;
    if (!(impact_m_s > 0.0) || templates.empty())
        return best;
    const std::set<std::uint32_t> mats = clump_materials(*this);
    std::vector<std::array<std::uint32_t, 2>> kinds; // (template, material), ascending
    for (std::uint32_t t = 0; t < templates.size(); ++t)
        for (const std::uint32_t m : mats)
            kinds.push_back({t, m});
    const std::set<std::uint32_t> walls_m = wall_materials(*this);
    for (std::size_t i = 0; i < kinds.size(); ++i) {
        for (std::size_t j = i; j < kinds.size(); ++j)
            note_pair(*this, best, {kinds[i][0], kinds[i][1], kinds[j][0], kinds[j][1]},
                      impact_m_s);
        for (const std::uint32_t w : walls_m)
            note_pair(*this, best, {kinds[i][0], kinds[i][1], detail::kWallKey, w}, impact_m_s);
    }
    best.dt_fraction = config.dt_s / best.dt_s;
    return best;
}

} // namespace sowsim::dem
