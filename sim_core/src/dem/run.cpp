// Simulation::run: set-up of a run, chunking between samples, guards and insertion events.
#include "rolling_models.hpp"
#include "simulation_impl.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace sowsim::dem {

namespace {
std::size_t rolling_state_size(RollingModel m) {
    switch (m) {
#define SOWSIM_DEM_STATE(name)                                                                     \
    case RollingModel::name:                                                                       \
        return static_cast<std::size_t>(detail::Rolling_##name::state_size);
        SOWSIM_DEM_ROLLING_MODELS(SOWSIM_DEM_STATE)
#undef SOWSIM_DEM_STATE
    }
    return 0;
}
} // namespace

void Simulation::Impl::setup_run() {
    work.nthreads = config.threads > 0 ? config.threads : omp_get_max_threads();
    if (work.nthreads < 1)
        work.nthreads = 1;
    const std::size_t n = el.size();
    work.bufs.resize(static_cast<std::size_t>(work.nthreads));
    for (auto& b : work.bufs) {
        if (b.fx.size() != n)
            for (auto* v : {&b.fx, &b.fy, &b.fz, &b.tx, &b.ty, &b.tz, &b.pk})
                v->assign(n, 0.0);
        b.walls.assign(walls.size(), detail::WallAccum{});
        b.scratch.reserve(16);
        b.scratch_wall.reserve(16);
        b.scratch_slot.reserve(16);
    }
    const std::size_t nm = materials.size();
    pair_params.assign(nm * nm, detail::PairParams{});
    pair_defined.assign(nm * nm, 0);
    for (std::uint32_t a = 0; a < nm; ++a)
        for (std::uint32_t b = 0; b < nm; ++b)
            if (auto p = materials.pair(MaterialIdx{a}, MaterialIdx{b})) {
                pair_params[a * nm + b] = detail::mix_pair(materials.material(MaterialIdx{a}),
                                                           materials.material(MaterialIdx{b}), *p);
                pair_defined[a * nm + b] = 1;
            }
    rt.coulomb_total = config.contact.coulomb == CoulombLimit::total_force ? 1.0 : 0.0;
    rt.normal_floor = config.contact.clip_tensile_normal ? 0.0 : -1e300;
    rt.tangential_damping = config.contact.tangential_damping ? 1.0 : 0.0;
    rt.lever_overlap_share = config.contact.lever == TangentialLever::contact_radius ? 0.5 : 0.0;
    const int stride = 3 + static_cast<int>(rolling_state_size(config.contact.rolling));
    if (stride != history_stride) {
        history_stride = stride;
        need_rebuild = true;
        nbrs.row_start.clear(); // no history to carry in another layout
        wcon.ws_start.clear();
    }
    loads.last.resize(walls.size());
    loads.mean.resize(walls.size());
    loads.mean_acc.resize(walls.size());
    if (nbrs.row_start.size() != n + 1)
        need_rebuild = true;
    if (work.elem_range.size() != static_cast<std::size_t>(work.nthreads) + 1)
        need_rebuild = true;
}

namespace {
Result<void> check_pairs(const Simulation::Impl& im) {
    std::set<std::uint32_t> particle, wall;
    for (std::size_t i = 0; i < im.el.size(); ++i)
        particle.insert(im.el.material[i]);
    for (const auto& ins : im.flow.inserters)
        particle.insert(ins.config.material.value);
    for (const auto& w : im.walls)
        wall.insert(w.material);
    const std::size_t nm = im.materials.size();
    // The first pair of `a` with a member of `others` that has no coefficients, as an error.
    auto undefined_pair = [&](std::uint32_t a, const std::set<std::uint32_t>& others,
                              const char* pair_kind) -> Result<void> {
        for (std::uint32_t b : others)
            if (!im.pair_defined[a * nm + b])
                return Error::at(ErrorCode::invalid_value, "/pairs",
                                 std::string("no interaction coefficients for the ") + pair_kind +
                                     " " + im.materials.material(MaterialIdx{a}).name + " - " +
                                     im.materials.material(MaterialIdx{b}).name);
        return {};
    };
    for (std::uint32_t a : particle) {
        if (auto ok = undefined_pair(a, particle, "material pair"); !ok)
            return ok;
        if (auto ok = undefined_pair(a, wall, "particle-wall pair"); !ok)
            return ok;
    }
    return {};
}
} // namespace

void Simulation::Impl::fill_wall_loads() {
    for (std::size_t w = 0; w < walls.size(); ++w) {
        WallLoad& m = loads.mean[w];
        const double inv = loads.mean_steps > 0 ? 1.0 / static_cast<double>(loads.mean_steps) : 0.0;
        const auto& a = loads.mean_acc[w];
        m.force_n = Vec3(a.f[0], a.f[1], a.f[2]) * inv;
        m.torque_nm = Vec3(a.t[0], a.t[1], a.t[2]) * inv;
        m.rolling_torque_nm = Vec3(a.tr[0], a.tr[1], a.tr[2]) * inv;
        m.power_w = a.power * inv;
        m.contacts = static_cast<std::int32_t>(std::lround(a.contacts * inv));
        loads.mean_acc[w] = detail::WallAccum{};
    }
    loads.mean_steps = 0;
}

namespace {

// The insertion and removal events of the last chunk, to the observer (if any), then cleared.
void emit_events(Simulation::Impl& im, Observer* observer) {
    if (observer) {
        for (const auto& e : im.flow.pending_inserted)
            observer->on_inserted(e);
        for (const auto& e : im.flow.pending_removed)
            observer->on_removed(e);
    }
    im.flow.pending_inserted.clear();
    im.flow.pending_removed.clear();
}

// A sample of the current state (every snapshot_every-th sample with the particles).
void emit_sample(Simulation::Impl& im, Observer* observer) {
    if (!observer)
        return;
    im.fill_wall_loads();
    Sample s;
    s.step = im.step;
    s.time_s = im.time_s();
    s.bodies = static_cast<std::int64_t>(im.live_bodies);
    s.contacts = im.loads.touching;
    s.energies = im.energies();
    s.walls = im.loads.last;
    s.walls_mean = im.loads.mean;
    ParticleSnapshot snap;
    const std::int64_t se = im.config.sample_every;
    if (im.config.snapshot_every > 0 && se > 0 && (im.step / se) % im.config.snapshot_every == 0) {
        snap = im.snapshot();
        s.particles = &snap;
    }
    observer->on_sample(s);
}

// The step the next chunk runs to: the run's end, or the first sample, energy check or
// inserter batch before it.
std::int64_t chunk_end(const Simulation::Impl& im, std::int64_t end, bool energy_guard) {
    std::int64_t next = end;
    const std::int64_t se = im.config.sample_every;
    if (se > 0)
        next = std::min(next, (im.step / se + 1) * se);
    const std::int64_t ec = im.config.guards.energy_check_every;
    if (energy_guard)
        next = std::min(next, (im.step / ec + 1) * ec);
    for (const auto& ins : im.flow.inserters) {
        if (ins.next_time_s > ins.config.stop_s)
            continue;
        const auto at =
            static_cast<std::int64_t>(std::ceil(ins.next_time_s / im.config.dt_s - 1e-9));
        if (at > im.step)
            next = std::min(next, at);
    }
    return next;
}

// The batches due at the current step; new bodies start with zero force (they were placed free
// of contacts), so a rebuild, not a new force evaluation, follows.
Result<void> insert_due(Simulation::Impl& im, Observer* observer) {
    bool due = false;
    for (const auto& ins : im.flow.inserters)
        due |= ins.next_time_s <= ins.config.stop_s &&
               ins.next_time_s <= im.time_s() + 0.5 * im.config.dt_s;
    if (!due)
        return {};
    im.do_insertions(im.time_s());
    emit_events(im, observer);
    if (im.need_rebuild) {
        im.setup_run();
        if (auto r = im.rebuild(); !r)
            return r;
    }
    return {};
}

// Before the first chunk: the batches due now, forces of the current state, the energy guard's
// reference.
Result<void> start_run(Simulation::Impl& im, bool energy_guard) {
    for (auto& ins : im.flow.inserters)
        if (ins.next_time_s <= im.time_s() + 0.5 * im.config.dt_s) {
            im.do_insertions(im.time_s());
            break;
        }
    if (!im.forces_valid || im.need_rebuild) {
        im.setup_run();
        if (auto r = im.prime(); !r)
            return r;
    }
    if (energy_guard && !im.guards.primed)
        (void)im.energy_guard();
    return {};
}

} // namespace

Result<void> Simulation::run(std::int64_t steps, Observer* observer) {
    auto& im = *impl_;
    if (steps < 0)
        return Error::at(ErrorCode::invalid_value, "/steps", "step count must be >= 0");
    im.guards.last_trip = GuardTrip{};
    im.setup_run();
    if (auto r = check_pairs(im); !r)
        return r;
    if (!im.config.force_time_step)
        if (auto r = check_time_step(); !r)
            return r;
    const bool energy_guard = im.config.guards.enabled && im.config.guards.energy_check_every > 0;
    if (auto r = start_run(im, energy_guard); !r)
        return r;
    const std::int64_t end = im.step + steps;
    const std::int64_t se = im.config.sample_every;
    const std::int64_t ec = im.config.guards.energy_check_every;
    while (im.step < end) {
        const std::int64_t next = chunk_end(im, end, energy_guard);
        if (auto r = im.run_chunk(next - im.step); !r) {
            emit_events(im, observer);
            return r;
        }
        emit_events(im, observer);
        if (se > 0 && im.step % se == 0 && im.step != end)
            emit_sample(im, observer);
        if (energy_guard && im.step % ec == 0)
            if (auto r = im.energy_guard(); !r)
                return r;
        if (auto r = insert_due(im, observer); !r)
            return r;
    }
    emit_sample(im, observer);
    return {};
}

Result<void> Simulation::run_for(double seconds, Observer* observer) {
    if (!(seconds >= 0.0))
        return Error::at(ErrorCode::invalid_value, "/seconds", "duration must be >= 0");
    return run(static_cast<std::int64_t>(std::llround(seconds / impl_->config.dt_s)), observer);
}

} // namespace sowsim::dem
