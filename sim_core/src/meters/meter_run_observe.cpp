// What the run records between chunks besides events: the time series (seeds in the box, shaft
// torque and power, kinetic energy, rotor speed) and particle frames with the parts' poses.
#include "meter_run_state.hpp"

namespace sowsim::meters::detail {

void Collector::on_sample(const dem::Sample& s) {
    last = s;
    last.walls = {};
    last.walls_mean = {};
    last.particles = nullptr;
    const std::int64_t d = s.step - last_step;
    const double w = static_cast<double>(d);
    last_step = s.step;
    acc_steps += d;
    acc.resize(s.walls_mean.size());
    for (std::size_t i = 0; i < s.walls_mean.size(); ++i) {
        acc[i].torque_nm += w * s.walls_mean[i].torque_nm;
        acc[i].force_n += w * s.walls_mean[i].force_n;
        acc[i].power_w += w * s.walls_mean[i].power_w;
    }
}

void Collector::take_mean() {
    walls_mean = acc;
    const double inv = acc_steps > 0 ? 1.0 / static_cast<double>(acc_steps) : 0.0;
    for (auto& l : walls_mean) {
        l.torque_nm *= inv;
        l.force_n *= inv;
        l.power_w *= inv;
    }
    acc.assign(acc.size(), dem::WallLoad{});
    acc_steps = 0;
}

void sample_series(MeterRun& r, double t) {
    SeriesSample s;
    s.time_s = t;
    s.seeds_in_box = seeds_in(r.sim, r.geo.seed_region);
    s.seeds_total = static_cast<std::int32_t>(r.sim.body_count());
    if (r.rotor_wall < r.obs.walls_mean.size()) {
        const dem::WallLoad& l = r.obs.walls_mean[r.rotor_wall];
        // The load is what the seeds exert on the disc: the drive supplies its opposite.
        s.shaft_torque_nm = -l.torque_nm.dot(r.geo.rotor.dir);
        s.shaft_power_w = l.power_w;
    }
    s.kinetic_energy_j = r.obs.last.energies.kinetic_j();
    s.rotor_omega_rad_s = r.pockets.rotor_motion.angular_velocity(t).dot(r.geo.rotor.dir);
    r.rec.series.push_back(s);
}

void take_frame(MeterRun& r, double t) {
    const dem::ParticleSnapshot snap = r.sim.snapshot();
    ParticleFrame f;
    f.time_s = t;
    f.body = snap.id;
    f.clump_template = snap.clump_template;
    f.x = snap.x;
    f.y = snap.y;
    f.z = snap.z;
    f.qw = snap.qw;
    f.qx = snap.qx;
    f.qy = snap.qy;
    f.qz = snap.qz;
    f.vx = snap.vx;
    f.vy = snap.vy;
    f.vz = snap.vz;
    f.radius_m = snap.radius_m;
    for (std::size_t w = 0; w < r.geo.parts.size(); ++w) {
        const geometry::Pose p = r.sim.wall_pose(r.b.walls[w]);
        f.parts.push_back({r.geo.parts[w].name, p.translation, p.rotation});
    }
    r.rec.frames.push_back(std::move(f));
}

} // namespace sowsim::meters::detail
