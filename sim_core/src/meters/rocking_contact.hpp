// The time-step bound of a rocking part (a SpringFollower with a dem::WallRocking) for run_build.
#pragma once

#include "sowsim/dem/material.hpp"
#include "sowsim/meters/meter_geometry.hpp"

#include <map>
#include <string>

namespace sowsim::meters::detail {

// The shortest Hertz contact duration of a seed (mass m, radius r, material seed) against a
// rocking part at `impact` m/s: at the part's vertex farthest from its axis the part weighs
// I / l^2, so the contact's reduced mass is m m_e / (m + m_e), not m as against a fixed wall.
// 1e30 when no part rocks.
double rocking_contact_time_s(const MeterGeometry& geometry, const dem::MaterialTable& mats,
                              const std::map<std::string, dem::MaterialIdx>& wall_mats,
                              const dem::Material& seed, double m_kg, double r_m,
                              double impact_m_s);

} // namespace sowsim::meters::detail
