// Pocket read-outs (a chunk ends at each pocket's read-out crossing; the seeds within the pocket's
// capture sphere, and its hold where it has one, then are its occupancy and are attributed to it)
// and the self-compensation's motor, which drives the rotor inside the simulation.
#include "meter_run_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <numbers>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;

// Angle of pocket i past the read-out (unwrapped, in the direction of travel).
double past_readout(const MeterRun& r, int i, double t) {
    return r.pockets.sense * (r.geo.pockets[static_cast<std::size_t>(i)].phase0_rad +
                              r.pockets.rotor_motion.rotation_angle_rad(t) - r.geo.readout_rad);
}

// Self-compensation (compensation.md): the sensor reads the cell sensor_position_pitches before
// the outlet (the read-out: 2 pitches, cell 3); an empty cell after a filled one commands
// n_b = 2 n once the seed of the cell before has dropped (one pitch later), for one interval,
// then n.
void detect_miss(MeterRun& r, const PocketReading& rd, bool is_blocked) {
    const std::vector<PocketReading>& readings = r.rec.readings;
    if (!(r.setup.self_comp && rd.counted && rd.seeds == 0 && readings.size() >= 2 &&
          readings[readings.size() - 2].seeds > 0))
        return;
    analytic::CompensationEvent ev;
    ev.cell_index = static_cast<std::int32_t>(readings.size() - 1);
    ev.blocked = is_blocked;
    ev.detected = true;
    ev.detected_time_s = rd.time_s;
    ev.reseed_attempted = true;
    ev.boost_cells = 1;
    r.rec.compensation_events.push_back(ev);
    r.motor.pending_boosts.push_back(rd.time_s);
}

// A seed counted by another pocket that has not reached the drop since still belongs to that
// pocket: one seed never counts for two pockets. Applied to the pockets with a hold (the pickup's
// clamps, whose read-out sees tubers outside any cavity); the cells and spoons are cavities that
// carry their seeds away, and their DEM counts were not re-measured with the rule.
bool claimed_by_other(const MeterRun& r, int i, std::uint32_t body, double t) {
    const auto it = r.pockets.attributed.find(body);
    if (it == r.pockets.attributed.end() || it->second.pocket == i)
        return false;
    const auto reading = it->second.reading;
    if (reading < 0 || reading >= static_cast<std::int64_t>(r.rec.readings.size()))
        return false;
    const PocketClock& pc = r.pockets;
    double carry =
        std::fmod(pc.sense * (r.geo.release_rad - r.geo.readout_rad) + 4.0 * pi, 2.0 * pi);
    carry /= std::max(pc.omega0, 1e-9);
    const auto& counted_at = r.rec.readings[static_cast<std::size_t>(reading)];
    return counted_at.time_s + carry > t;
}

PocketReading read_pocket(MeterRun& r, int i, double t) {
    PocketClock& pc = r.pockets;
    const Pocket& pk = r.geo.pockets[static_cast<std::size_t>(i)];
    const geometry::Pose pose = pk.part == r.geo.rotor_part
                                    ? pc.rotor_motion.pose(t)
                                    : r.geo.parts[static_cast<std::size_t>(pk.part)].motion.pose(t);
    PocketReading rd;
    rd.time_s = t;
    rd.pocket = i;
    rd.pass = pc.passes[static_cast<std::size_t>(i)]++;
    const bool holds = pk.hold && pk.hold->holder_part >= 0;
    const double opening =
        holds ? r.sim.wall_opening_m(r.b.walls[static_cast<std::size_t>(pk.hold->holder_part)])
              : 0.0;
    // A tuber the holder presses by its edge (the splint rocked on its leaf spring, or the tuber
    // caught at a side edge) is held with its centre beside the outline: between the faces and
    // touching the holder counts too. Over the outline alone read 43 % of the default job's
    // clamps empty (seeds 1-4) where the belt missed 20 %.
    Pocket by_contact = pk;
    std::set<std::uint32_t> touching;
    if (holds) {
        by_contact.hold->half_across_m = by_contact.hold->half_along_m =
            std::numeric_limits<double>::infinity();
        const dem::WallIdx holder = r.b.walls[static_cast<std::size_t>(pk.hold->holder_part)];
        for (const dem::ContactInfo& c : r.sim.contacts())
            if (c.wall == holder)
                touching.insert(c.a.value);
    }
    for (dem::BodyId id : r.sim.body_ids())
        if ((pocket_contains(pk, pose, opening, r.sim.position(id)) ||
             (touching.count(id.value) &&
              pocket_contains(by_contact, pose, opening, r.sim.position(id)))) &&
            !(pk.hold && claimed_by_other(r, i, id.value, t))) {
            ++rd.seeds;
            pc.attributed[id.value] = {i, rd.pass,
                                       static_cast<std::int64_t>(r.rec.readings.size())};
        }
    rd.counted = t >= pc.count_from_s;
    return rd;
}

// One boost: the shaft follows after the latency at the motor's acceleration limit.
Result<void> boost(MeterRun& r, double t_read) {
    const analytic::SelfCompensationParams& sp = r.scene.analytic.compensation.self;
    const double t_cmd = t_read + r.motor.cell_dt; // the seed of the cell before has dropped
    const double sense = r.pockets.sense, omega0 = r.pockets.omega0;
    r.motor.commands.push_back({t_cmd + sp.response_latency_s, sense * 2.0 * omega0});
    r.motor.commands.push_back({t_cmd + r.motor.cell_dt + sp.response_latency_s, sense * omega0});
    return drive_motor(r);
}

} // namespace

void start_pocket_clock(MeterRun& r) {
    PocketClock& pc = r.pockets;
    const MeterPart& rotor = r.geo.parts[static_cast<std::size_t>(r.geo.rotor_part)];
    pc.rotor_motion = rotor.motion;
    pc.omega0 = std::fabs(r.geo.rotor.omega_rad_s);
    pc.sense = r.geo.rotor.omega_rad_s >= 0.0 ? 1.0 : -1.0;
    pc.npk = static_cast<int>(r.geo.pockets.size());
    pc.crossings.assign(static_cast<std::size_t>(pc.npk), 0);
    pc.passes.assign(static_cast<std::size_t>(pc.npk), 0);
    for (int i = 0; i < pc.npk; ++i)
        pc.crossings[static_cast<std::size_t>(i)] =
            static_cast<std::int64_t>(std::floor(past_readout(r, i, 0.0) / (2.0 * pi)));
    // A reading counts once the hopper has settled: its pocket entered the fill zone after
    // settle_s.
    double fill_to_readout = pc.sense * (r.geo.readout_rad - r.geo.fill_start_rad);
    fill_to_readout = std::fmod(fill_to_readout + 4.0 * pi, 2.0 * pi);
    pc.count_from_s = r.settings.settle_s + (pc.omega0 > 0.0 ? fill_to_readout / pc.omega0 : 0.0);
}

void read_pockets(MeterRun& r, double t) {
    PocketClock& pc = r.pockets;
    for (int i = 0; i < pc.npk; ++i) {
        const auto c = static_cast<std::int64_t>(std::floor(past_readout(r, i, t) / (2.0 * pi)));
        if (c <= pc.crossings[static_cast<std::size_t>(i)])
            continue;
        pc.crossings[static_cast<std::size_t>(i)] = c;
        const PocketReading rd = read_pocket(r, i, t);
        r.rec.readings.push_back(rd);
        const auto& blocked = r.setup.blocked;
        detect_miss(r, rd, std::find(blocked.begin(), blocked.end(), i) != blocked.end());
    }
}

double next_readout_time(const MeterRun& r, double t) {
    const PocketClock& pc = r.pockets;
    double best = 1e300;
    const double w =
        std::max(std::fabs(pc.rotor_motion.angular_velocity(t).dot(r.geo.rotor.dir)), 1e-9);
    for (int i = 0; i < pc.npk; ++i) {
        const double ahead =
            static_cast<double>(pc.crossings[static_cast<std::size_t>(i)] + 1) * 2.0 * pi -
            past_readout(r, i, t);
        best = std::min(best, t + std::max(ahead, 0.0) / w);
    }
    return best;
}

// The disc's motion from every command so far (PiecewiseLinearProfile::rate_limited at the
// motor's acceleration limit; a resumed run rebuilds it the same way).
Result<void> drive_motor(MeterRun& r) {
    const analytic::SelfCompensationParams& sp = r.scene.analytic.compensation.self;
    auto prof = geometry::PiecewiseLinearProfile::rate_limited(
        r.pockets.sense * r.pockets.omega0, r.motor.commands, sp.motor_acceleration_rad_s2);
    if (!prof)
        return prof.take_error();
    auto motion = geometry::RigidMotion::create(
        geometry::RotationSpec{r.geo.rotor.point_m, r.geo.rotor.dir, prof.value()}, std::nullopt);
    if (!motion)
        return motion.take_error();
    for (std::size_t w : r.setup.rotor_parts)
        if (auto ok = r.sim.set_wall_motion(r.b.walls[w], motion.value()); !ok)
            return ok.take_error();
    r.pockets.rotor_motion = motion.value();
    r.rec.motor_profile.clear();
    for (const auto& v : prof.value().points())
        r.rec.motor_profile.push_back({v.t_s, std::fabs(v.value) * 60.0 / (2.0 * pi)});
    return {};
}

Result<void> apply_boosts(MeterRun& r) {
    for (double t_read : r.motor.pending_boosts)
        if (auto ok = boost(r, t_read); !ok)
            return ok;
    r.motor.pending_boosts.clear();
    return {};
}

} // namespace sowsim::meters::detail
