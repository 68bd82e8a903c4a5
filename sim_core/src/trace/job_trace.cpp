// The trace layout of schemas/trace.md: replicates pooled into columns, metrics, metadata.
#include "sowsim/trace/trace.hpp"

#include "dem_trace.hpp"

#include "sowsim/analytic/simulate.hpp"
#include "sowsim/metrics/summary.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <ctime>
#include <deque>
#include <limits>

#ifndef SOWSIM_VERSION
#define SOWSIM_VERSION "unknown"
#endif

namespace sowsim::trace {
namespace {

std::string utc_now_rfc3339() {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms.count()));
    return buf;
}

// Columns own their data until write_image has copied it into the file image.
// (deques: references to earlier columns stay valid as more are added).
struct Columns {
    std::deque<std::vector<double>> f64;
    std::deque<std::vector<std::int32_t>> i32;
    std::vector<double>& new_f64(std::size_t reserve) {
        f64.emplace_back().reserve(reserve);
        return f64.back();
    }
    std::vector<std::int32_t>& new_i32(std::size_t reserve) {
        i32.emplace_back().reserve(reserve);
        return i32.back();
    }
};

std::int32_t flag(bool b) {
    return b ? 1 : 0;
}

// Pools one table over the replicates: `size(rep)` rows each, a replicate column at the end.
// The replicates by reference over TraceInput's pointers. Not std::views::transform: clang 14, the
// compiler of the sanitizer and fuzz builds (tests/sanitize/run.sh), cannot instantiate libstdc++
// 12's range adaptors, so this file did not build there.
struct ReplicateRefs {
    const std::vector<const analytic::ReplicateOutput*>& items;
    struct Iterator {
        std::vector<const analytic::ReplicateOutput*>::const_iterator at;
        const analytic::ReplicateOutput& operator*() const { return **at; }
        Iterator& operator++() {
            ++at;
            return *this;
        }
        bool operator!=(const Iterator& other) const { return at != other.at; }
    };
    Iterator begin() const { return {items.begin()}; }
    Iterator end() const { return {items.end()}; }
};

template <class Reps, class Size>
std::vector<std::int32_t>& replicate_column(Columns& c, const Reps& reps, const Size& size,
                                            std::size_t total) {
    auto& col = c.new_i32(total);
    for (const auto& r : reps)
        col.insert(col.end(), size(r), static_cast<std::int32_t>(r.replicate));
    return col;
}

} // namespace

Result<std::string> write_trace(const TraceInput& in) {
    if (in.spec == nullptr)
        return Error{ErrorCode::internal, "write_trace without a job spec", {}};
    const auto& spec = *in.spec;
    const ReplicateRefs reps{in.replicates};
    const std::size_t r_count = in.replicates.size();
    Columns c;
    TraceContent t;
    auto& ds = t.datasets;
    ds.reserve(48);

    std::size_t n_rel = 0, n_land = 0, n_sp = 0, n_cells = 0, n_ev = 0, n_mot = 0, n_spb = 0;
    bool compensation = false;
    for (const auto& r : reps) {
        n_rel += r.releases.size();
        n_land += r.landings.size();
        n_sp += r.spacings_m.size();
        n_cells += r.fill_counts.size();
        compensation = compensation || r.compensation.enabled;
        n_ev += r.compensation.events.size();
        n_mot += r.compensation.motor_profile.size();
        n_spb += r.compensation.spacings_before_m.size();
    }

    // /releases
    {
        auto& time = c.new_f64(n_rel);
        auto& source = c.new_i32(n_rel);
        auto& cell = c.new_i32(n_rel);
        auto& seeds = c.new_i32(n_rel);
        for (const auto& r : reps)
            for (const auto& e : r.releases) {
                time.push_back(e.time_s);
                source.push_back(static_cast<std::int32_t>(e.source));
                cell.push_back(e.cell_index);
                seeds.push_back(e.seeds);
            }
        auto& rep = replicate_column(
            c, reps, [](const auto& r) { return r.releases.size(); }, n_rel);
        ds.push_back(DatasetSpec::f64("/releases/time_s", time, "s",
                                      "release time from the start of the run"));
        ds.push_back(DatasetSpec::i32("/releases/source", source, "", "0 main meter, 1 reseed"));
        ds.push_back(DatasetSpec::i32("/releases/cell_index", cell, "1",
                                      "main: cell counter; reseed: the empty cell"));
        ds.push_back(DatasetSpec::i32("/releases/seeds", seeds, "1", "seeds released"));
        ds.push_back(DatasetSpec::i32("/releases/replicate", rep, "", "replicate"));
    }
    // /landings
    {
        auto& x = c.new_f64(n_land);
        auto& time = c.new_f64(n_land);
        auto& cell = c.new_i32(n_land);
        auto& source = c.new_i32(n_land);
        for (const auto& r : reps)
            for (const auto& l : r.landings) {
                x.push_back(l.landing_x_m);
                time.push_back(l.release_time_s);
                cell.push_back(l.cell_index);
                source.push_back(static_cast<std::int32_t>(l.source));
            }
        auto& rep = replicate_column(
            c, reps, [](const auto& r) { return r.landings.size(); }, n_land);
        ds.push_back(DatasetSpec::f64("/landings/x_m", x, "m", "landing position along the row"));
        ds.push_back(
            DatasetSpec::f64("/landings/release_time_s", time, "s", "release time of the seed"));
        ds.push_back(
            DatasetSpec::i32("/landings/cell_index", cell, "1", "cell the seed came from"));
        ds.push_back(DatasetSpec::i32("/landings/source", source, "", "0 main meter, 1 reseed"));
        ds.push_back(DatasetSpec::i32("/landings/replicate", rep, "", "replicate"));
    }
    // /spacings and /fill
    {
        auto& s = c.new_f64(n_sp);
        for (const auto& r : reps)
            s.insert(s.end(), r.spacings_m.begin(), r.spacings_m.end());
        auto& rep = replicate_column(
            c, reps, [](const auto& r) { return r.spacings_m.size(); }, n_sp);
        ds.push_back(
            DatasetSpec::f64("/spacings/spacing_m", s, "m", "consecutive landing spacings"));
        ds.push_back(DatasetSpec::i32("/spacings/replicate", rep, "", "replicate"));
        auto& fill = c.new_i32(n_cells);
        for (const auto& r : reps)
            fill.insert(fill.end(), r.fill_counts.begin(), r.fill_counts.end());
        auto& frep = replicate_column(
            c, reps, [](const auto& r) { return r.fill_counts.size(); }, n_cells);
        ds.push_back(DatasetSpec::i32("/fill/seeds_per_cell", fill, "1",
                                      "seeds held by the cell leaving the fill zone"));
        ds.push_back(DatasetSpec::i32("/fill/replicate", frep, "", "replicate"));
    }
    // /indices: the runner's summaries, or the flat metrics of each replicate matched by name.
    {
        std::vector<std::string> names;
        std::vector<double> values, summary;
        if (!in.metrics.empty()) {
            for (const auto& m : in.metrics) {
                names.emplace_back(m.name);
                for (std::size_t r = 0; r < r_count; ++r)
                    values.push_back(r < m.per_replicate.size()
                                         ? m.per_replicate[r]
                                         : std::numeric_limits<double>::quiet_NaN());
                summary.insert(summary.end(), {m.stats.mean, m.stats.sd, m.stats.ci95_low,
                                               m.stats.ci95_high, static_cast<double>(m.stats.n)});
            }
        } else {
            std::vector<std::vector<analytic::MetricValue>> per(r_count);
            for (std::size_t r = 0; r < r_count; ++r)
                analytic::flat_metrics(*in.replicates[r], per[r]);
            if (!per.empty())
                for (const auto& m : per[0])
                    names.emplace_back(m.name);
            values.assign(names.size() * r_count, std::numeric_limits<double>::quiet_NaN());
            for (std::size_t r = 0; r < r_count; ++r)
                for (const auto& v : per[r])
                    for (std::size_t m = 0; m < names.size(); ++m)
                        if (names[m] == v.name)
                            values[m * r_count + r] = v.value;
            std::vector<double> row;
            for (std::size_t m = 0; m < names.size(); ++m) {
                row.clear();
                for (std::size_t r = 0; r < r_count; ++r)
                    if (std::isfinite(values[m * r_count + r]))
                        row.push_back(values[m * r_count + r]);
                const auto st = metrics::summarize(row);
                summary.insert(summary.end(), {st.mean, st.sd, st.ci95_low, st.ci95_high,
                                               static_cast<double>(st.n)});
            }
        }
        const std::size_t m_count = names.size();
        auto& v = c.new_f64(0);
        v = std::move(values);
        auto& su = c.new_f64(0);
        su = std::move(summary);
        ds.push_back(DatasetSpec::strings("/indices/metric", std::move(names),
                                          "metric names, units in the names"));
        ds.push_back(DatasetSpec::f64_matrix("/indices/per_replicate", v, m_count, r_count, "",
                                             "metric m (row) in replicate r (column)"));
        auto sum = DatasetSpec::f64_matrix("/indices/summary", su, m_count, 5, "",
                                           "over replicates: mean, sd, Student t 95 % interval, n");
        sum.attributes.push_back({"columns", std::string("mean,sd,ci95_low,ci95_high,n")});
        ds.push_back(std::move(sum));
    }
    // /compensation
    if (compensation) {
        auto& cell = c.new_i32(n_ev);
        auto& blocked = c.new_i32(n_ev);
        auto& detected = c.new_i32(n_ev);
        auto& attempted = c.new_i32(n_ev);
        auto& boost = c.new_i32(n_ev);
        auto& t_det = c.new_f64(n_ev);
        auto& t_rel = c.new_f64(n_ev);
        auto& x_land = c.new_f64(n_ev);
        auto& gap = c.new_f64(n_ev);
        auto& seeds = c.new_i32(n_ev);
        auto& qualified = c.new_i32(n_ev);
        for (const auto& r : reps)
            for (const auto& e : r.compensation.events) {
                cell.push_back(e.cell_index);
                blocked.push_back(flag(e.blocked));
                detected.push_back(flag(e.detected));
                attempted.push_back(flag(e.reseed_attempted));
                boost.push_back(e.boost_cells);
                t_det.push_back(e.detected_time_s);
                t_rel.push_back(e.reseed_release_time_s);
                x_land.push_back(e.reseed_landing_x_m);
                gap.push_back(e.spacing_from_previous_m);
                seeds.push_back(e.reseed_seeds);
                qualified.push_back(flag(e.qualified));
            }
        auto& rep = replicate_column(
            c, reps, [](const auto& r) { return r.compensation.events.size(); }, n_ev);
        const std::string e = "/compensation/events/";
        ds.push_back(DatasetSpec::i32(e + "cell_index", cell, "1", "the empty cell"));
        ds.push_back(DatasetSpec::i32(e + "blocked", blocked, "",
                                      "1: induced (blocked cell), 0: fill miss"));
        ds.push_back(DatasetSpec::i32(e + "detected", detected, "", "1: the sensor saw the miss"));
        ds.push_back(
            DatasetSpec::i32(e + "reseed_attempted", attempted, "", "1: a reseed was tried"));
        ds.push_back(DatasetSpec::i32(e + "boost_cells", boost, "1",
                                      "self: r of n_b = (1 + r) n; auxiliary: 1"));
        ds.push_back(DatasetSpec::f64(e + "detected_time_s", t_det, "s", "detection time"));
        ds.push_back(
            DatasetSpec::f64(e + "reseed_release_time_s", t_rel, "s", "reseed release time"));
        ds.push_back(
            DatasetSpec::f64(e + "reseed_landing_x_m", x_land, "m", "reseed landing position"));
        ds.push_back(DatasetSpec::f64(e + "spacing_from_previous_m", gap, "m",
                                      "reseed landing minus the previous seed's landing"));
        ds.push_back(
            DatasetSpec::i32(e + "reseed_seeds", seeds, "1", "seeds the reseeding cell carried"));
        ds.push_back(DatasetSpec::i32(e + "qualified", qualified, "",
                                      "1: 0.5 L < spacing_from_previous <= 1.5 L"));
        ds.push_back(DatasetSpec::i32(e + "replicate", rep, "", "replicate"));

        auto& mt = c.new_f64(n_mot);
        auto& mn = c.new_f64(n_mot);
        for (const auto& r : reps)
            for (const auto& s : r.compensation.motor_profile) {
                mt.push_back(s.time_s);
                mn.push_back(s.speed_rpm);
            }
        auto& mrep = replicate_column(
            c, reps, [](const auto& r) { return r.compensation.motor_profile.size(); }, n_mot);
        ds.push_back(DatasetSpec::f64("/compensation/motor/time_s", mt, "s",
                                      "vertex of the piecewise-linear n(t)"));
        ds.push_back(DatasetSpec::f64("/compensation/motor/speed_rpm", mn, "rpm",
                                      "meter speed at the vertex"));
        ds.push_back(DatasetSpec::i32("/compensation/motor/replicate", mrep, "", "replicate"));

        auto& sb = c.new_f64(n_spb);
        for (const auto& r : reps)
            sb.insert(sb.end(), r.compensation.spacings_before_m.begin(),
                      r.compensation.spacings_before_m.end());
        auto& sbrep = replicate_column(
            c, reps, [](const auto& r) { return r.compensation.spacings_before_m.size(); }, n_spb);
        ds.push_back(DatasetSpec::f64("/compensation/spacings_before/spacing_m", sb, "m",
                                      "spacings of the same cells without compensation"));
        ds.push_back(
            DatasetSpec::i32("/compensation/spacings_before/replicate", sbrep, "", "replicate"));
        t.group_descriptions.push_back(
            {"/compensation",
             std::string(
                 "miss-seeding compensation: events, motor speed profile, spacings without it")});
    }
    // /dem: what the DEM levels recorded besides the analytic-shaped tables above.
    detail::DemColumns dem_columns;
    if (!in.dem.empty()) {
        std::vector<std::int32_t> ids;
        for (std::size_t i = 0; i < in.dem.size(); ++i)
            ids.push_back(i < r_count ? static_cast<std::int32_t>(in.replicates[i]->replicate)
                                      : static_cast<std::int32_t>(i));
        detail::add_dem_group(dem_columns, t, in.dem, ids, in.frame_budget_bytes);
    }
    t.group_descriptions.push_back({"/releases", std::string("every release at the drop point")});
    t.group_descriptions.push_back(
        {"/landings", std::string("seeds on the bed, sorted by position per replicate")});
    t.group_descriptions.push_back({"/spacings", std::string("consecutive landing spacings")});
    t.group_descriptions.push_back({"/fill", std::string("seeds per cell leaving the fill zone")});
    t.group_descriptions.push_back(
        {"/indices", std::string("metrics per replicate and summarised")});

    // Root attributes.
    const double spacing_m = r_count == 0 ? 0.0 : in.replicates[0]->theoretical_spacing_m;
    t.root_attributes = {
        {"format", std::string("sowsim-trace")},
        {"format_version", std::int64_t{1}},
        {"sowsim_version", std::string(SOWSIM_VERSION)},
        {"created_at", utc_now_rfc3339()},
        {"device", spec.device_name},
        {"fidelity", spec.fidelity_name},
        {"seed", static_cast<std::uint64_t>(spec.seed)},
        {"replicates", static_cast<std::int64_t>(spec.replicates)},
        {"theoretical_spacing_m", spacing_m},
        {"level_settings",
         in.level_settings_json.empty() ? std::string("{}") : in.level_settings_json},
        {"job_document", spec.canonical_json},
        {"result", std::string(in.result_json.empty() ? "{}" : in.result_json)},
        {"warnings", nlohmann::json(spec.warnings).dump()},
    };
    return write_image(t);
}

} // namespace sowsim::trace
