#include "sowsim/analytic/simulate.hpp"

#include "fill_model.hpp"
#include "motor_profile.hpp"
#include "seed_sampling.hpp"
#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::analytic {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
// Seeds released beyond the sample so that the sorted sample is not cut by the last seeds' jitter.
constexpr int tail_margin_seeds = 4;

// One stream per (replicate, purpose, cell): a cell's draws never depend on what happened before
// it, so the runs before and after compensation see the same seeds and the same jitter.
enum class Purpose : std::uint64_t {
    fill = 1,
    release = 2,
    detect = 3,
    motor = 4,
    reseed = 5,
    scatter = 6
};
std::uint64_t stream_id(int replicate, Purpose purpose, std::int64_t cell) {
    return (static_cast<std::uint64_t>(replicate) << 36) ^
           (static_cast<std::uint64_t>(purpose) << 32) ^
           static_cast<std::uint64_t>(cell & 0xffffffff);
}

const ReleaseParams& release_params(const DeviceScene& s) {
    return visit_params(s, [](const auto& p) -> const ReleaseParams& { return p.release; });
}
const SeedPopulation& seed_population(const DeviceScene& s) {
    return visit_params(s, [](const auto& p) -> const SeedPopulation& { return p.seeds; });
}
const OperatingPoint& operating_point(const DeviceScene& s) {
    return visit_params(s,
                        [](const auto& p) -> const OperatingPoint& { return p.operating.point; });
}
bool draws_seed_mass(const DeviceScene& s) {
    return visit_params(s, [](const auto& p) { return p.draws_seed_mass; });
}

// Everything a pass needs, computed once per replicate.
struct Context {
    const DeviceScene* scene = nullptr;
    std::uint64_t seed = 0;
    int replicate = 0;
    OperatingValues ov;
    FillModel fill;
    SeedSampler sampler;
    const ReleaseParams* release = nullptr;
    int cells = 1;
    double omega0 = 1.0;
    double pitch_rad = 1.0;
    double fill_centre_pitches = 1.0;
    double sin_beta = 0.0, cos_beta = 1.0;
    double nominal_dx_m = 0.0; // flight offset at the steady meter speed
    int min_cells = 0;
    int max_cells = 0;

    Context(const DeviceScene& s, std::uint64_t seed_, int replicate_)
        : scene(&s), seed(seed_), replicate(replicate_), fill(s),
          sampler(seed_population(s), draws_seed_mass(s)), release(&release_params(s)) {
        cells = fill.cells();
        ov = operating_values(operating_point(s), cells);
        omega0 = 2.0 * pi * ov.meter_speed_rpm / 60.0;
        pitch_rad = 2.0 * pi / cells;
        fill_centre_pitches =
            visit_params(s, [](const auto& p) { return p.fill_centre_pitches(); });
        sin_beta = std::sin(release->release_angle_deg * deg);
        cos_beta = std::cos(release->release_angle_deg * deg);
        nominal_dx_m = flight_dx(omega0, 0.0);
        const CompensationParams& k = s.compensation;
        if (k.induced_misses > 0) {
            const int runs = (k.induced_misses + k.block_run_length - 1) / k.block_run_length;
            min_cells = k.block_first_cell + runs * k.block_every_cells + 5;
        }
        max_cells =
            min_cells + 20 * (s.sample.spacings_per_replicate + tail_margin_seeds + 1) + 100;
    }

    double release_speed(double omega) const {
        return release->release_speed_m_s
                   ? *release->release_speed_m_s
                   : release->release_speed_factor * omega * fill.drop_radius_m();
    }
    double flight_dx(double omega, double extra_speed) const {
        const double v = std::max(release_speed(omega) + extra_speed, 0.0);
        const double vy = v * sin_beta;
        const double tau =
            (-vy + std::sqrt(vy * vy + 2.0 * gravity_m_s2 * release->drop_height_m)) / gravity_m_s2;
        return (ov.planter_speed_m_s - v * cos_beta) * tau;
    }
    bool blocked(std::int64_t k) const {
        const CompensationParams& c = scene->compensation;
        if (c.induced_misses <= 0 || k < c.block_first_cell)
            return false;
        const std::int64_t d = k - c.block_first_cell;
        const std::int64_t run = d / c.block_every_cells;
        const std::int64_t off = d % c.block_every_cells;
        return off < c.block_run_length && run * c.block_run_length + off < c.induced_misses;
    }
};

// A cell's random fill draws (its seed and the uniforms of its count). They depend on the cell
// only, so the pass without compensation reuses those of the pass with it: only the probabilities
// differ (self: the fill time under the boosted shaft).
struct CellDraws {
    SeedSample seed;
    CountUniforms count;
};

// One pass over the cells with a given compensation mode.
struct Pass {
    std::vector<std::int32_t> counts;
    std::vector<SeedLanding> landings; // in cell order
    std::vector<ReleaseEvent> releases;
    std::vector<CompensationEvent> events;
    std::vector<std::int32_t> event_prev;   // landing index of the seed before the gap (-1: none)
    std::vector<std::int32_t> event_reseed; // landing index of the reseed's first seed (-1: none)
    MotorProfile motor;
    int cells_run = 0;
};

class Simulator {
public:
    Simulator(const Context& ctx, CompensationMode mode, Pass& pass, int fixed_cells,
              std::vector<CellDraws>& draws)
        : c_(ctx), mode_(mode), p_(pass), fixed_cells_(fixed_cells), draws_(draws) {}

    void run() {
        const DeviceScene& s = *c_.scene;
        const bool self = mode_ == CompensationMode::self;
        p_.counts.clear();
        p_.landings.clear();
        p_.releases.clear();
        p_.events.clear();
        p_.event_prev.clear();
        p_.event_reseed.clear();
        p_.motor.reset(c_.omega0, self ? s.compensation.self.motor_acceleration_rad_s2 : 0.0);
        covered_until_ = -1;
        last_landing_ = -1;
        return_ = {};
        boosted_at_ = -1;
        const int needed_seeds = s.sample.spacings_per_replicate + 1 + tail_margin_seeds;
        int k = 0;
        for (;; ++k) {
            if (fixed_cells_ > 0) {
                if (k >= fixed_cells_)
                    break;
            } else if ((static_cast<int>(p_.landings.size()) >= needed_seeds &&
                        k >= c_.min_cells) ||
                       k >= c_.max_cells) {
                break;
            }
            step(k);
        }
        p_.cells_run = k;
    }

private:
    double outlet_time(std::int64_t k) const {
        return mode_ == CompensationMode::self
                   ? p_.motor.time_at_angle(static_cast<double>(k) * c_.pitch_rad)
                   : static_cast<double>(k) * c_.ov.cell_interval_s;
    }

    std::int32_t count(std::int64_t m) {
        while (static_cast<std::int64_t>(p_.counts.size()) <= m) {
            const std::int64_t j = static_cast<std::int64_t>(p_.counts.size());
            p_.counts.push_back(draw_fill(j));
        }
        return p_.counts[static_cast<std::size_t>(m)];
    }

    // Cells are drawn in order (count() extends counts one by one), so cell j is either cached or
    // the next one to cache.
    // Without compensation there is no second pass and nothing is kept.
    CellDraws cell_draws(std::int64_t j) {
        const auto u = static_cast<std::size_t>(j);
        if (u < draws_.size())
            return draws_[u];
        RandomStream rng(c_.seed, stream_id(c_.replicate, Purpose::fill, j));
        NormalSource normal(rng);
        CellDraws d;
        d.seed = c_.sampler.draw(rng, normal);
        d.count = draw_count_uniforms(rng);
        if (c_.scene->compensation.mode != CompensationMode::none)
            draws_.push_back(d);
        return d;
    }

    std::int32_t draw_fill(std::int64_t j) {
        const CellDraws d = cell_draws(j);
        double t_fill;
        const double half = 0.5 * c_.fill.fill_angle_rad();
        if (mode_ == CompensationMode::self) {
            const double centre = (static_cast<double>(j) - c_.fill_centre_pitches) * c_.pitch_rad;
            t_fill = p_.motor.time_at_angle(centre + half) - p_.motor.time_at_angle(centre - half);
        } else {
            t_fill = 2.0 * half / c_.omega0;
        }
        const int n = cell_count(c_.fill.at(d.seed, t_fill), d.count);
        return c_.blocked(j) ? 0 : n;
    }

    // Releases the seeds of cell k at its outlet time; returns the index of its first landing.
    std::int32_t release_cell(std::int64_t k, double t_out, ReleaseSource source) {
        const std::int32_t n = count(k);
        if (n <= 0)
            return -1;
        const ReleaseParams& r = *c_.release;
        RandomStream rng(c_.seed, stream_id(c_.replicate, Purpose::release, k));
        NormalSource normal(rng);
        const bool self = mode_ == CompensationMode::self;
        const std::int32_t first = static_cast<std::int32_t>(p_.landings.size());
        double t = t_out + r.release_jitter_s * normal.next();
        for (std::int32_t i = 0; i < n; ++i) {
            if (i > 0)
                t += std::fabs(normal.next()) * r.multiple_separation_sd_s;
            const double z_land = normal.next();
            double dx = c_.nominal_dx_m;
            if (self) {
                // Own stream, so the pass without compensation sees the same landing jitter.
                // The reseed rode through the acceleration; any other seed leaving while the shaft
                // is off its steady speed is scattered the same way.
                const double w = p_.motor.omega_at(t);
                const bool transient =
                    source == ReleaseSource::reseed || std::fabs(w - c_.omega0) > 1e-9 * c_.omega0;
                double scatter = 0.0;
                if (transient) {
                    RandomStream srng(c_.seed,
                                      stream_id(c_.replicate, Purpose::scatter, 8 * k + i));
                    NormalSource sn(srng);
                    scatter = c_.scene->compensation.self.boost_landing_scatter_m * sn.next();
                }
                dx = c_.flight_dx(w, 0.0) + scatter;
            }
            const double x = c_.ov.planter_speed_m_s * t + dx + r.landing_jitter_m * z_land;
            p_.landings.push_back({t, x, static_cast<std::int32_t>(k), source});
        }
        p_.releases.push_back({t_out, source, static_cast<std::int32_t>(k), n});
        last_landing_ = static_cast<std::int32_t>(p_.landings.size()) - 1;
        return first;
    }

    void step(std::int64_t k) {
        const double t_k = outlet_time(k);
        const bool reseed_cell = !pending_.empty() && pending_.front().reseed_cell == k;
        const std::int32_t first =
            release_cell(k, t_k, reseed_cell ? ReleaseSource::reseed : ReleaseSource::main);
        if (reseed_cell) {
            const std::size_t e = pending_.front().event;
            p_.event_reseed[e] = first;
            p_.events[e].reseed_release_time_s = t_k;
            p_.events[e].reseed_seeds = count(k);
            pending_.erase(pending_.begin());
        }
        switch (mode_) {
        case CompensationMode::none:
            break;
        case CompensationMode::self:
            self_sensor(k, t_k);
            if (return_.pending && return_.cell == k) {
                if (boosted_at_ != k)
                    p_.motor.command(t_k + return_.latency_s, c_.omega0);
                return_.pending = false;
            }
            break;
        case CompensationMode::auxiliary:
            auxiliary(k, t_k);
            break;
        }
    }

    // Self-compensation: look at the cells behind k when k is at the outlet.
    void self_sensor(std::int64_t k, double t_k) {
        const SelfCompensationParams& sp = c_.scene->compensation.self;
        const std::int64_t j = k + 1;
        if (j <= covered_until_ || count(j) > 0)
            return;
        if (sp.sensor_position_pitches >= 1 && count(k) <= 0)
            return; // no seed N dropped: not ours
        const int seen = std::max(sp.sensor_position_pitches, 1);
        const int r_max = std::min(sp.max_cells_per_boost, seen);
        int r = 1;
        while (r < r_max && count(j + r) <= 0)
            ++r;
        RandomStream rng(c_.seed, stream_id(c_.replicate, Purpose::detect, j));
        const bool detected = rng.uniform() < sp.detection_probability;
        const double dt = c_.ov.cell_interval_s;
        CompensationEvent ev;
        ev.cell_index = static_cast<std::int32_t>(j);
        ev.blocked = c_.blocked(j);
        ev.detected = detected;
        double t_command;
        if (sp.sensor_position_pitches >= 1) {
            ev.detected_time_s = p_.motor.time_at_angle(
                static_cast<double>(j - sp.sensor_position_pitches) * c_.pitch_rad);
            t_command = t_k; // after the seed of the cell before has dropped
        } else {
            ev.detected_time_s = outlet_time(j) + sp.outlet_timeout_intervals * dt;
            t_command = ev.detected_time_s;
        }
        covered_until_ = j + r - 1;
        add_event(ev);
        if (!detected)
            return;
        RandomStream mrng(c_.seed, stream_id(c_.replicate, Purpose::motor, j));
        NormalSource mn(mrng);
        const double lat_on =
            std::max(0.0, sp.response_latency_s + sp.response_latency_jitter_s * mn.next());
        const double lat_off =
            std::max(0.0, sp.response_latency_s + sp.response_latency_jitter_s * mn.next());
        p_.motor.command(t_command + lat_on, (1.0 + r) * c_.omega0);
        // Back to n when the outlet sensor sees the reseeding cell arrive (compensation.md: the
        // meter turns r + 1 pitches, then returns), not after a fixed interval: a slow or late
        // boost keeps running until the reseed is out instead of leaving it behind. Issued in
        // step() when that cell is at the outlet, unless a new boost is decided at that moment.
        return_ = {j + r, lat_off, true};
        boosted_at_ = k;
        CompensationEvent& e = p_.events.back();
        e.reseed_attempted = true;
        e.boost_cells = r;
        pending_.push_back({j + r, p_.events.size() - 1});
    }

    // Auxiliary: when cell k+1 is empty the reseeder is started 1.5 dt after seed N (cell k).
    void auxiliary(std::int64_t k, double t_k) {
        const AuxiliaryCompensationParams& a = c_.scene->compensation.auxiliary;
        const std::int64_t j = k + 1;
        if (count(j) > 0)
            return;
        const double dt = c_.ov.cell_interval_s;
        const double v_m = c_.ov.planter_speed_m_s;
        RandomStream rng(c_.seed, stream_id(c_.replicate, Purpose::reseed, j));
        CompensationEvent ev;
        ev.cell_index = static_cast<std::int32_t>(j);
        ev.blocked = c_.blocked(j);
        ev.detected = rng.uniform() < a.detection_probability;
        const double t_due = t_k + dt;
        ev.detected_time_s = t_due + a.detection_delay_intervals * dt;
        add_event(ev);
        if (!ev.detected)
            return;
        // Target: where seed N+1 would have landed (main outlet at t_due, main release kinematics).
        const double x_target = v_m * t_due + c_.nominal_dx_m;
        const double beta_b = a.release_angle_deg * deg;
        const double height = c_.release->drop_height_m + a.offset_height_m;
        auto dx_aux = [&](double v_b) { return free_flight(v_m, v_b, beta_b, height).dx_m; };
        double t_resp = a.response_time_min_s;
        double v_b = a.release_speed_m_s;
        if (a.solve_for == AuxSolveFor::response_time) {
            // v_m (t_det + t) + S1 + dx_b(v_b) = x_target
            t_resp = (x_target - a.offset_x_m - dx_aux(v_b)) / v_m - ev.detected_time_s;
            t_resp = std::clamp(t_resp, a.response_time_min_s, a.response_time_max_s);
        } else {
            const double want = x_target - a.offset_x_m - v_m * (ev.detected_time_s + t_resp);
            double lo = a.release_speed_min_m_s, hi = a.release_speed_max_m_s;
            const double f_lo = dx_aux(lo) - want, f_hi = dx_aux(hi) - want;
            if (f_lo * f_hi > 0.0) {
                v_b = std::fabs(f_lo) < std::fabs(f_hi) ? lo : hi; // limited: lands off target
            } else {
                for (int i = 0; i < 60; ++i) {
                    const double mid = 0.5 * (lo + hi);
                    ((dx_aux(mid) - want) * f_lo > 0.0 ? lo : hi) = mid;
                }
                v_b = 0.5 * (lo + hi);
            }
        }
        CompensationEvent& e = p_.events.back();
        e.reseed_attempted = true;
        e.boost_cells = 1;
        const double u = rng.uniform();
        const int seeds =
            u < a.empty_probability ? 0 : (u < a.empty_probability + a.double_probability ? 2 : 1);
        NormalSource rn(rng);
        double t_rel = ev.detected_time_s + t_resp + a.response_jitter_s * rn.next();
        e.reseed_release_time_s = t_rel;
        e.reseed_seeds = seeds;
        const double dx = dx_aux(v_b);
        const std::int32_t first = static_cast<std::int32_t>(p_.landings.size());
        for (int i = 0; i < seeds; ++i) {
            if (i > 0)
                t_rel += std::fabs(rn.next()) * c_.release->multiple_separation_sd_s;
            const double x = v_m * t_rel + a.offset_x_m + dx + a.landing_jitter_m * rn.next();
            p_.landings.push_back({t_rel, x, static_cast<std::int32_t>(j), ReleaseSource::reseed});
        }
        if (seeds > 0) {
            p_.releases.push_back({e.reseed_release_time_s, ReleaseSource::reseed,
                                   static_cast<std::int32_t>(j), seeds});
            p_.event_reseed.back() = first;
            last_landing_ = static_cast<std::int32_t>(p_.landings.size()) - 1;
        }
    }

    void add_event(const CompensationEvent& ev) {
        p_.events.push_back(ev);
        p_.event_prev.push_back(last_landing_);
        p_.event_reseed.push_back(-1);
    }

    struct PendingReseed {
        std::int64_t reseed_cell;
        std::size_t event;
    };

    const Context& c_;
    CompensationMode mode_;
    Pass& p_;
    int fixed_cells_;
    std::vector<CellDraws>& draws_;
    struct PendingReturn {
        std::int64_t cell = -1; // the reseeding cell whose arrival at the outlet ends the boost
        double latency_s = 0.0;
        bool pending = false;
    };
    PendingReturn return_;
    std::int64_t boosted_at_ = -1; // the outlet step of the latest boost decision
    std::int64_t covered_until_ = -1;
    std::int32_t last_landing_ = -1;
    std::vector<PendingReseed> pending_;
};

// Sorted sample of a pass: the first spacings + 1 landings in x (all but the tail margin when the
// run is long because of induced misses).
void take_sample(const Context& ctx, const Pass& pass, std::vector<SeedLanding>& sample,
                 std::vector<double>& spacings) {
    sample = pass.landings;
    std::sort(sample.begin(), sample.end(), [](const SeedLanding& a, const SeedLanding& b) {
        return a.landing_x_m < b.landing_x_m;
    });
    const std::size_t wanted =
        static_cast<std::size_t>(ctx.scene->sample.spacings_per_replicate) + 1;
    std::size_t keep = std::min(sample.size(), wanted);
    if (ctx.scene->compensation.induced_misses > 0 && sample.size() > wanted + tail_margin_seeds)
        keep = sample.size() - tail_margin_seeds;
    sample.resize(keep);
    spacings.clear();
    for (std::size_t i = 1; i < sample.size(); ++i)
        spacings.push_back(sample[i].landing_x_m - sample[i - 1].landing_x_m);
}

metrics::SeedDensity density_of(const std::vector<SeedLanding>& sample, double section_m) {
    std::vector<double> x(sample.size());
    for (std::size_t i = 0; i < sample.size(); ++i)
        x[i] = sample[i].landing_x_m;
    return metrics::seed_density(x, section_m);
}

} // namespace

Result<void> simulate_replicate_into(const DeviceScene& scene, std::uint64_t seed, int replicate,
                                     ReplicateOutput& out) {
    const auto errors = check_scene(scene);
    if (!errors.empty())
        return Error{ErrorCode::invalid_value, errors.front().path + ": " + errors.front().message,
                     errors};
    if (replicate < 0)
        return Error::at(ErrorCode::invalid_value, "/replicates",
                         "replicate index must not be negative");
    const Context ctx(scene, seed, replicate);
    const CompensationMode mode = scene.compensation.mode;
    const metrics::SpacingOptions options{ctx.ov.spacing_m};

    // Buffers kept per thread between calls (the runner's hot loop): a replicate allocates only
    // what it hands out. Every pass clears what it uses, so nothing carries over but capacity.
    thread_local std::vector<CellDraws> draws;
    thread_local Pass pass;
    thread_local Pass before;
    draws.clear();
    Simulator(ctx, mode, pass, 0, draws).run();

    out.replicate = replicate;
    out.theoretical_spacing_m = ctx.ov.spacing_m;
    take_sample(ctx, pass, out.landings, out.spacings_m);
    out.indices = metrics::spacing_indices(out.spacings_m, options);
    out.fill_counts = pass.counts;
    out.fill_counts.resize(static_cast<std::size_t>(pass.cells_run));
    out.fill = metrics::fill_metrics(out.fill_counts);
    out.density = density_of(out.landings, scene.sample.section_length_m);
    out.releases.swap(pass.releases); // pass.releases is cleared by its next run
    std::sort(out.releases.begin(), out.releases.end(),
              [](const ReleaseEvent& a, const ReleaseEvent& b) { return a.time_s < b.time_s; });

    CompensationSummary& cs = out.compensation;
    cs = CompensationSummary{};
    if (mode != CompensationMode::none) {
        cs.enabled = true;
        const double L = ctx.ov.spacing_m;
        for (std::size_t e = 0; e < pass.events.size(); ++e) {
            CompensationEvent ev = pass.events[e];
            if (ev.detected)
                ++cs.misses_detected;
            if (ev.reseed_attempted)
                ++cs.reseeds_attempted;
            const std::int32_t prev = pass.event_prev[e];
            const std::int32_t res = pass.event_reseed[e];
            if (ev.reseed_attempted && res >= 0) {
                const SeedLanding& r = pass.landings[static_cast<std::size_t>(res)];
                ev.reseed_landing_x_m = r.landing_x_m;
                if (prev >= 0) {
                    ev.spacing_from_previous_m =
                        r.landing_x_m - pass.landings[static_cast<std::size_t>(prev)].landing_x_m;
                    ev.qualified = ev.spacing_from_previous_m > 0.5 * L &&
                                   ev.spacing_from_previous_m <= 1.5 * L;
                }
            }
            if (ev.qualified)
                ++cs.reseeds_qualified;
            cs.events.push_back(ev);
        }
        cs.reseed_qualified_pct =
            cs.reseeds_attempted > 0 ? 100.0 * cs.reseeds_qualified / cs.reseeds_attempted : 0.0;
        if (mode == CompensationMode::self && scene.sample.record_events) {
            const double to_rpm = 60.0 / (2.0 * pi);
            for (const auto& v : pass.motor.vertices()) {
                if (v.t < -1.0)
                    continue; // the steady lead-in
                cs.motor_profile.push_back({v.t, v.omega * to_rpm});
            }
            if (cs.motor_profile.empty() || cs.motor_profile.front().time_s > 0.0)
                cs.motor_profile.insert(cs.motor_profile.begin(),
                                        {0.0, pass.motor.omega_at(0.0) * to_rpm});
        }
        Simulator(ctx, CompensationMode::none, before, pass.cells_run, draws).run();
        take_sample(ctx, before, cs.landings_before, cs.spacings_before_m);
        cs.before = metrics::spacing_indices(cs.spacings_before_m, options);
    }
    if (!scene.sample.record_events) {
        out.releases.clear();
        cs.landings_before.clear();
    }
    return {};
}

Result<ReplicateOutput> simulate_replicate(const DeviceScene& scene, std::uint64_t seed,
                                           int replicate) {
    ReplicateOutput out;
    auto r = simulate_replicate_into(scene, seed, replicate, out);
    if (!r)
        return r.take_error();
    return out;
}

void flat_metrics(const ReplicateOutput& out, std::vector<MetricValue>& m) {
    m.clear();
    // Without a single spacing (every cell empty past the limit speed) the indices are undefined,
    // not a measured 0 % qualified, 0 % multiple and 0 % miss that add up to nothing; null in the
    // result, next to the run's warning about the missing spacings.
    metrics::SpacingIndices s = out.indices;
    if (s.n_spacings == 0) {
        const double undefined = std::nan("");
        for (double* v : {&s.qualified_pct, &s.multiple_pct, &s.miss_pct, &s.skip_single_pct,
                          &s.skip_double_pct, &s.skip_triple_pct, &s.missed_positions_pct})
            *v = undefined;
    }
    metrics::SpacingIndices before = out.compensation.before;
    if (before.n_spacings == 0)
        before.qualified_pct = before.multiple_pct = before.miss_pct = std::nan("");
    m.push_back({"qualified_pct", s.qualified_pct});
    m.push_back({"multiple_pct", s.multiple_pct});
    m.push_back({"miss_pct", s.miss_pct});
    m.push_back({"cv_qualified_pct", s.cv_qualified_pct});
    m.push_back({"precision_iso_pct", s.precision_iso_pct});
    m.push_back({"cv_all_pct", s.cv_all_pct});
    m.push_back({"single_fill_pct", out.fill.single_fill_pct});
    m.push_back({"missing_fill_pct", out.fill.missing_fill_pct});
    m.push_back({"multiple_fill_pct", out.fill.multiple_fill_pct});
    // The denominator of the three fill rates: a calibration turns them back into cell counts.
    m.push_back({"fill_cells_counted", static_cast<double>(out.fill.n_cells)});
    m.push_back({"seeds_per_m", out.density.seeds_per_m});
    m.push_back({"seeds_per_m_cv_pct", out.density.seeds_per_m_cv_pct});
    m.push_back({"skip_single_pct", s.skip_single_pct});
    m.push_back({"skip_double_pct", s.skip_double_pct});
    m.push_back({"skip_triple_pct", s.skip_triple_pct});
    m.push_back({"missed_positions_pct", s.missed_positions_pct});
    if (out.compensation.enabled) {
        const CompensationSummary& c = out.compensation;
        m.push_back({"reseed_qualified_pct", c.reseed_qualified_pct});
        m.push_back({"misses_detected", static_cast<double>(c.misses_detected)});
        m.push_back({"reseeds_attempted", static_cast<double>(c.reseeds_attempted)});
        m.push_back({"qualified_before_pct", before.qualified_pct});
        m.push_back({"multiple_before_pct", before.multiple_pct});
        m.push_back({"miss_before_pct", before.miss_pct});
    }
}

} // namespace sowsim::analytic
