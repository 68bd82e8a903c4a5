#pragma once
#include "sowsim/dem/simulation.hpp"

#include <gtest/gtest.h>

namespace dem_test {
using namespace sowsim;
using namespace sowsim::dem;

struct Setup {
    MaterialTable mats;
    MaterialIdx grain, wall;
};

// A soft grain (G = 1e7 Pa) and a stiff wall material, with one pair table row each.
inline Setup materials(double e_pp, double mu_pp, double e_pw, double mu_pw, double mur = 0.0) {
    Setup s;
    s.grain = s.mats.add({"grain", 2600.0, 1.0e7, 0.3});
    s.wall = s.mats.add({"steel", 7800.0, 8.0e10, 0.3});
    s.mats.set_pair(s.grain, s.grain, {e_pp, mu_pp, mur});
    s.mats.set_pair(s.grain, s.wall, {e_pw, mu_pw, mur});
    s.mats.set_pair(s.wall, s.wall, {e_pw, mu_pw, mur});
    return s;
}

inline SimulationConfig config(double dt, const Vec3& g, double half = 0.5) {
    SimulationConfig c;
    c.dt_s = dt;
    c.gravity_m_s2 = g;
    c.domain = {Vec3::Constant(-half), Vec3::Constant(half)};
    c.skin_m = 0.002;
    c.threads = 1;
    c.sample_every = 0;
    return c;
}

inline Simulation make(const SimulationConfig& c, const Setup& s) {
    auto r = Simulation::create(c, s.mats);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return std::move(r.value());
}

// Planes first..last-1 of geometry::make_inward_box_planes(lo, hi), facing inwards, of one wall
// material: 0/1 the x sides at lo/hi, 2/3 the y sides, 4 the floor, 5 the lid (the default
// 0..4: an open-topped box).
inline void add_box_planes(Simulation& sim, const Vec3& lo, const Vec3& hi, MaterialIdx material,
                           std::size_t first = 0, std::size_t last = 5) {
    auto box = geometry::make_inward_box_planes(lo, hi);
    ASSERT_TRUE(box.ok()) << box.error().message;
    WallOptions wo;
    wo.material = material;
    for (std::size_t k = first; k < last; ++k)
        EXPECT_TRUE(sim.add_plane((*box)[k], wo).ok()) << "box plane " << k;
}
} // namespace dem_test
