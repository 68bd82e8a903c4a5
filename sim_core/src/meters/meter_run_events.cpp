// Seed events of a chunk: releases (outlet entry, or the maximal scene's first touch of the belt)
// and removals the observer saw, and seeds crushed at the overlap guard.
#include "meter_run_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;

// The angle of a point about the rotor axis, right-handed from the axis's reference direction,
// in [0, 2 pi): the convention of the geometry's zone angles.
double zone_angle_rad(const RotorAxis& rotor, const Vec3& p) {
    const Vec3 v = p - rotor.point_m;
    const Vec3& ref = rotor.angle_reference_dir;
    const double a = std::atan2(v.dot(rotor.dir.cross(ref)), v.dot(ref));
    return a < 0.0 ? a + 2.0 * pi : a;
}

SeedEvent event_of(const MeterRun& r, const dem::BodyRemoved& e) {
    SeedEvent ev;
    ev.kind = e.region == r.b.outlet ? SeedEventKind::released : SeedEventKind::removed;
    ev.time_s = e.time_s;
    ev.body = e.id.value;
    ev.position_m = e.position_m;
    ev.velocity_m_s = e.velocity_m_s;
    if (r.setup.fall_in_dem && ev.kind == SeedEventKind::released) {
        const auto t_r = r.feed.touch_radius.find(e.id.value);
        const BeltTouch t = touch_belt(
            e.time_s, e.position_m, e.velocity_m_s,
            t_r != r.feed.touch_radius.end() ? t_r->second : r.seeds.largest_bounding_radius_m,
            r.setup.fall.belt_z_m, r.gravity_m_s2);
        ev.time_s = t.time_s;
        ev.position_m = t.position_m;
        ev.velocity_m_s = t.velocity_m_s;
    }
    ev.zone_angle_rad = zone_angle_rad(r.geo.rotor, ev.position_m);
    return ev;
}

// The part a wall of the trip belongs to; -1 when the trip names no wall.
std::int32_t part_of(const MeterRun& r, dem::WallIdx wall) {
    for (std::size_t w = 0; wall.valid() && w < r.b.walls.size(); ++w)
        if (r.b.walls[w] == wall)
            return static_cast<std::int32_t>(w);
    return -1;
}

// Where the guard tripped, for the run's error: the body, and the part or body it overlapped.
std::string describe_trip(const MeterRun& r, const dem::GuardTrip& trip) {
    if (!trip.body.valid() || !r.sim.alive(trip.body))
        return {};
    std::ostringstream o;
    o.precision(4);
    const Vec3 p = r.sim.position(trip.body);
    o << "; guard " << dem::to_string(trip.kind) << " on body " << trip.body.value << " at ("
      << p.x() << ", " << p.y() << ", " << p.z() << ") m";
    if (trip.kind == dem::GuardKind::overlap) {
        const std::int32_t part = part_of(r, trip.wall);
        const std::string against =
            part < 0 ? "body " + std::to_string(trip.other.value)
                     : "part " + r.geo.parts[static_cast<std::size_t>(part)].name;
        o << " against " << against << ", overlap " << trip.value << " of its radius";
    }
    return o.str();
}

} // namespace

} // namespace sowsim::meters::detail

namespace sowsim::meters {

std::string crushed_against(const SeedEvent& e, const MeterGeometry& geometry) {
    if (e.kind != SeedEventKind::crushed)
        return {};
    if (e.partner_part >= 0 && static_cast<std::size_t>(e.partner_part) < geometry.parts.size())
        return "part " + geometry.parts[static_cast<std::size_t>(e.partner_part)].name;
    return e.partner_body >= 0 ? "body " + std::to_string(e.partner_body) : std::string();
}

} // namespace sowsim::meters

namespace sowsim::meters::detail {

void handle_removed(MeterRun& r) {
    const double per_pocket_s = 2.0 * pi / std::max(r.pockets.omega0, 1e-9) / r.pockets.npk;
    for (const dem::BodyRemoved& e : r.obs.removed) {
        SeedEvent ev = event_of(r, e);
        if (r.setup.fall_in_dem)
            r.feed.touch_radius.erase(e.id.value);
        auto it = r.pockets.attributed.find(e.id.value);
        if (it != r.pockets.attributed.end()) {
            ev.pocket = it->second.pocket;
            ev.pocket_pass = it->second.pass;
        }
        r.tally.peaks[e.id.value] = std::max(r.tally.peaks[e.id.value], e.peak_contact_force_n);
        if (ev.kind == SeedEventKind::released) {
            ++r.rec.seeds_released;
            const double count_from_s = r.pockets.count_from_s;
            const bool counted =
                it != r.pockets.attributed.end()
                    ? r.rec.readings[static_cast<std::size_t>(it->second.reading)].time_s >=
                          count_from_s
                    : e.time_s >= count_from_s + per_pocket_s;
            if (counted)
                ++r.tally.counted_releases;
            ev.counted = counted;
        } else {
            ++r.rec.seeds_removed;
        }
        r.rec.events.push_back(ev);
    }
    r.obs.removed.clear();
}

// A jam, not a blow-up: the seed is squeezed past the overlap limit no faster than the highest
// impact speed the time step was sized for, i.e. slowly, between a driven part and the housing or
// the seeds behind it. A rigid wall gives without limit where a real meter crushes the seed (or
// stalls); the run takes the seed out as crushed, a damage event, and goes on. Many crushed seeds
// mean the geometry jams this seed representation: that fails the run with the count.
Result<void> take_out_crushed(MeterRun& r, const Error& tripped) {
    dem::Simulation& sim = r.sim;
    const dem::GuardTrip trip = sim.last_guard_trip();
    const dem::BodyId jammed = trip.kind == dem::GuardKind::overlap ? trip.body : dem::BodyId{};
    const std::string where = describe_trip(r, trip);
    const double crush_speed_m_s = sim.time_step_report().impact_speed_m_s;
    const std::int64_t crush_limit = std::max<std::int64_t>(3, r.rec.seeds_inserted / 20);
    const bool crush = jammed.valid() && sim.alive(jammed) &&
                       sim.velocity(jammed).norm() <= crush_speed_m_s &&
                       r.rec.seeds_crushed < crush_limit;
    if (!crush)
        return Error{ErrorCode::simulation_diverged,
                     "DEM replicate " + std::to_string(r.replicate + 1) +
                         " at t = " + num(sim.time_s()) + " s: " + tripped.message + where +
                         (r.rec.seeds_crushed >= crush_limit
                              ? "; " + std::to_string(r.rec.seeds_crushed) +
                                    " seeds were already crushed (limit " +
                                    std::to_string(crush_limit) +
                                    "): the parts jam this seed representation"
                              : std::string()),
                     tripped.fields};
    SeedEvent ev;
    ev.kind = SeedEventKind::crushed;
    ev.time_s = sim.time_s();
    ev.body = jammed.value;
    ev.position_m = sim.position(jammed);
    ev.velocity_m_s = sim.velocity(jammed);
    ev.zone_angle_rad = zone_angle_rad(r.geo.rotor, ev.position_m);
    ev.partner_part = part_of(r, trip.wall);
    if (ev.partner_part < 0 && trip.other.valid())
        ev.partner_body = trip.other.value;
    ev.partner_overlap = trip.value;
    if (auto it = r.pockets.attributed.find(jammed.value); it != r.pockets.attributed.end()) {
        ev.pocket = it->second.pocket;
        ev.pocket_pass = it->second.pass;
    }
    r.tally.peaks[jammed.value] =
        std::max(r.tally.peaks[jammed.value], sim.peak_contact_force_n(jammed));
    r.rec.events.push_back(ev);
    sim.remove_body(jammed);
    ++r.rec.seeds_removed;
    ++r.rec.seeds_crushed;
    return {};
}

} // namespace sowsim::meters::detail
