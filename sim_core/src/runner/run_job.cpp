#include "levels.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace sowsim::runner {
namespace detail {
namespace {

void add_warning(std::vector<std::string>& warnings, std::string w) {
    if (std::find(warnings.begin(), warnings.end(), w) == warnings.end())
        warnings.push_back(std::move(w));
}

// t(0.975, nu) for nu = 1 .. 127, computed once: inverting the incomplete beta for every metric
// of every job was a tenth of an analytic run.
double t975(int nu) {
    static const std::array<double, 128> table = [] {
        std::array<double, 128> t{};
        for (int k = 1; k < 128; ++k)
            t[k] = metrics::student_t_quantile(0.975, k);
        return t;
    }();
    return nu < 128 ? table[static_cast<std::size_t>(nu)] : metrics::student_t_quantile(0.975, nu);
}

// Same definitions as metrics::summarize (sample sd, mean -/+ t sd / sqrt(n), interval = mean for
// n < 2), with the cached quantile.
metrics::SummaryStats stats_of(const std::vector<double>& v) {
    metrics::SummaryStats s;
    s.n = static_cast<int>(v.size());
    if (v.empty())
        return s;
    double sum = 0.0;
    for (double x : v)
        sum += x;
    s.mean = sum / static_cast<double>(v.size());
    s.ci95_low = s.ci95_high = s.mean;
    if (v.size() < 2)
        return s;
    double ss = 0.0;
    for (double x : v)
        ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    const double half = t975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
    s.ci95_low = s.mean - half;
    s.ci95_high = s.mean + half;
    return s;
}

// A share of spacings or cells lies in [0, 100] %: Student t on two or three replicates reaches
// far past either end (t(0.975, 1) = 12.7), which claims values no run can give. The trade
// study's analysis builds Wilson intervals on the pooled counts instead.
void clip_share_interval(MetricSummary& m) {
    static const char* shares[] = {"qualified_pct",   "multiple_pct",     "miss_pct",
                                   "skip_single_pct", "skip_double_pct",  "skip_triple_pct",
                                   "single_fill_pct", "missing_fill_pct", "multiple_fill_pct"};
    if (std::none_of(std::begin(shares), std::end(shares),
                     [&](const char* n) { return m.name == n; }))
        return;
    m.stats.ci95_low = std::clamp(m.stats.ci95_low, 0.0, 100.0);
    m.stats.ci95_high = std::clamp(m.stats.ci95_high, 0.0, 100.0);
}

void summarise_metrics(JobOutput& out) {
    out.metrics.clear();
    std::vector<double> defined;
    // The union of the names in first-seen order (a level may report a metric only where defined).
    for (const auto& rep : out.replicate_results)
        for (const auto& m : rep.metrics)
            if (std::none_of(out.metrics.begin(), out.metrics.end(),
                             [&](const MetricSummary& s) { return s.name == m.name; }))
                out.metrics.push_back({m.name, {}, {}});
    const std::size_t n = out.replicate_results.size();
    for (auto& s : out.metrics) {
        s.per_replicate.assign(n, std::nan(""));
        defined.clear();
        for (std::size_t r = 0; r < n; ++r)
            for (const auto& m : out.replicate_results[r].metrics)
                if (s.name == m.name) {
                    s.per_replicate[r] = m.value;
                    if (std::isfinite(m.value))
                        defined.push_back(m.value);
                }
        s.stats = stats_of(defined);
        clip_share_interval(s);
    }
}

void build_histogram(JobOutput& out) {
    constexpr int bins = 40; // 0.1 L wide up to 4 L
    const double l = out.theoretical_spacing_m;
    auto& h = out.spacing_histogram;
    h.bin_edges_m.resize(bins + 1);
    for (int i = 0; i <= bins; ++i)
        h.bin_edges_m[i] = 0.1 * i * l;
    h.counts.assign(bins, 0);
    if (!(l > 0.0))
        return;
    for (const auto& rep : out.replicate_results)
        for (double x : rep.output.spacings_m) {
            // Right-closed bins like the index classes (x <= 0.5 L is a multiple).
            int i = static_cast<int>(std::ceil(x / (0.1 * l) - 1e-9)) - 1;
            h.counts[static_cast<std::size_t>(std::clamp(i, 0, bins - 1))] += 1;
        }
}

void total_compensation(JobOutput& out, analytic::CompensationMode mode) {
    CompensationTotals& t = out.compensation;
    t = {};
    t.mode = mode;
    int n = 0;
    for (const auto& rep : out.replicate_results) {
        const auto& c = rep.output.compensation;
        if (!c.enabled)
            continue;
        t.enabled = true;
        ++n;
        t.misses_detected += c.misses_detected;
        t.reseeds_attempted += c.reseeds_attempted;
        t.reseeds_qualified += c.reseeds_qualified;
        t.qualified_before_pct += c.before.qualified_pct;
        t.multiple_before_pct += c.before.multiple_pct;
        t.miss_before_pct += c.before.miss_pct;
        t.qualified_after_pct += rep.output.indices.qualified_pct;
        t.multiple_after_pct += rep.output.indices.multiple_pct;
        t.miss_after_pct += rep.output.indices.miss_pct;
    }
    if (n == 0)
        return;
    for (double* v : {&t.qualified_before_pct, &t.multiple_before_pct, &t.miss_before_pct,
                      &t.qualified_after_pct, &t.multiple_after_pct, &t.miss_after_pct})
        *v /= n;
    t.reseed_qualified_pct = t.reseeds_attempted > 0
                                 ? 100.0 * static_cast<double>(t.reseeds_qualified) /
                                       static_cast<double>(t.reseeds_attempted)
                                 : std::nan("");
}

} // namespace

void summarise(JobOutput& out) {
    summarise_metrics(out);
    build_histogram(out);
}

} // namespace detail

Result<JobOutput> run_job(const scene::JobSpec& spec, RunControl& control) {
    const auto t0 = std::chrono::steady_clock::now();
    JobOutput out;
    out.device = spec.device;
    out.fidelity = spec.fidelity;
    out.device_name = std::string(scene::to_string(spec.device));
    out.fidelity_name = std::string(scene::to_string(spec.fidelity));
    out.seed = spec.seed;
    out.replicates = spec.replicates;
    if (spec.replicates < 1)
        return Error::at(ErrorCode::invalid_value, "/replicates", "at least one replicate");

    Result<void> ran = Error{ErrorCode::unsupported, "no engine for this fidelity level", {}};
    switch (spec.fidelity) {
#define SOWSIM_RUNNER_DISPATCH(id, name, what)                                                     \
    case scene::Fidelity::id:                                                                      \
        ran = detail::run_##id(spec, control, out);                                                \
        break;
        SOWSIM_FIDELITIES(SOWSIM_RUNNER_DISPATCH)
#undef SOWSIM_RUNNER_DISPATCH
    }
    if (!ran)
        return ran.take_error();

    detail::summarise(out);
    detail::total_compensation(out, spec.scene.analytic.compensation.mode);
    for (const auto& w : spec.warnings)
        detail::add_warning(out.warnings, w);
    for (const auto& w : out.kinematics.warnings)
        detail::add_warning(out.warnings, w);
    const int wanted = spec.scene.analytic.sample.spacings_per_replicate;
    for (const auto& rep : out.replicate_results)
        if (static_cast<int>(rep.output.spacings_m.size()) < wanted)
            detail::add_warning(out.warnings,
                                "replicate " + std::to_string(rep.output.replicate + 1) +
                                    " measured " + std::to_string(rep.output.spacings_m.size()) +
                                    " spacings, fewer than the " + std::to_string(wanted) +
                                    " asked for");
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    control.progress(1.0, "done");
    return out;
}

} // namespace sowsim::runner
