// The time-step bound of a rocking part: the seed's contact against the part's lightest point.
#include "rocking_contact.hpp"

#include "sowsim/dem/simulation.hpp"

#include <algorithm>

namespace sowsim::meters::detail {

double rocking_contact_time_s(const MeterGeometry& geometry, const dem::MaterialTable& mats,
                              const std::map<std::string, dem::MaterialIdx>& wall_mats,
                              const dem::Material& seed, double m_kg, double r_m,
                              double impact_m_s) {
    double tc = 1e30;
    for (const MeterPart& part : geometry.parts) {
        if (!part.spring || !part.spring->rocking)
            continue;
        const auto wm = wall_mats.find(part.material);
        if (wm == wall_mats.end())
            continue;
        const dem::Material& w = mats.material(wm->second);
        const double e_sw = 1.0 / ((1.0 - seed.poisson * seed.poisson) / seed.youngs_modulus_pa() +
                                   (1.0 - w.poisson * w.poisson) / w.youngs_modulus_pa());
        const double me = dem::rocking_effective_mass_kg(*part.spring->rocking, part.mesh);
        const double m_eff = m_kg * me / (m_kg + me);
        tc = std::min(tc, dem::hertz_contact_time_s(m_eff, r_m, e_sw, impact_m_s));
    }
    return tc;
}

} // namespace sowsim::meters::detail
