// The analysis of a finished trade study: per rung the indices with 95 % intervals, the error
// against the reference rung, the cost; the Pareto front of error against cost per index; a
// convergence verdict per ladder.
//
// Intervals. A share (qualified/multiple/miss/skip of the spacings, single/missing/multiple of
// the cells) is a proportion: its interval is the Wilson score interval of the counts pooled over
// the replicates (the result's per-replicate shares times their spacings or counted cells),
// widened by the replicates' overdispersion (metrics::pooled_proportion), so it stays inside
// [0, 100 %] and does not explode on two replicates as Student t does (t(0.975, 1) = 12.7 gave
// +-60-90 points). A result without per-replicate counts falls back to the replicates'
// Student-t interval clipped to [0, 100] (said in the method), or on one replicate to the Wilson
// interval of the spacings. Precision and CV: Student t over the replicates, clipped at 0; on one
// replicate the normal-theory standard error of a standard deviation, s / sqrt(2 (m - 1)) (the
// CV's mean term adds CV^2, McKay 1932). Each interval states its method.
//
// Errors against the reference: e = x - x_ref with Newcombe's square-and-add bounds (Newcombe
// 1998, method 10): low = e - hypot(x - x_low, x_ref_high - x_ref), high = e + hypot(x_high - x,
// x_ref - x_ref_low); for symmetric intervals the half width is hypot(h, h_ref). The rungs share
// the base seed (common random numbers), which correlates them positively, so these bounds are
// wider than the independent-draw ones.
//
// Convergence: a ladder index has converged when the difference between its two finest rungs
// lies, interval and all, inside +-convergence_margin (an equivalence test); it has not when the
// interval excludes zero; otherwise it is inconclusive: the intervals are wider than the effect
// the margin asks to resolve, and more replicates or spacings are needed. A ladder whose rungs
// all ran the same value of what its setting drives (every dt fraction capped by the same Hertz
// contact-time limit) is not_refined, whatever its indices do: identical runs agree trivially.
//
// A cancelled study (or one with rungs cancelled on their own) is analysed over the rungs that
// finished; "partial" names the cancelled ones.
#include "api/trade_studies.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "sowsim/metrics/proportion.hpp"

namespace sowsim::api {
namespace {

constexpr double kZ95 = 1.959963984540054;
// Percentage points. Resolving even this needs ~500 spacings per rung for a share near 80 %
// (two Wilson half widths of ~3.5 points each); a finer default would leave every ladder this
// machine can afford inconclusive. Stated in every analysis; a request's convergence_margin
// replaces it.
constexpr double kDefaultConvergenceMargin = 5.0;

struct Interval {
    double mean = 0.0;
    std::optional<double> half; // none: no interval; else the wider side of [low, high]
    double low = 0.0, high = 0.0;
    std::string method;
    std::int64_t n = 0;                   // replicates, or the count the interval was built on
    std::optional<double> overdispersion; // pooled counts only
};

// Bounds [low, high] around mean given; half is the wider side (what a single number can say).
Interval bounded(Interval iv, double low, double high) {
    iv.low = low;
    iv.high = high;
    iv.half = std::max(iv.mean - low, high - iv.mean);
    return iv;
}

std::optional<double> number_at(const json& object, const char* key) {
    if (!object.is_object())
        return std::nullopt;
    auto it = object.find(key);
    if (it == object.end() || !it->is_number())
        return std::nullopt;
    const double v = it->get<double>();
    return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

bool is_spacing_share(const std::string& name) {
    return name == "qualified_pct" || name == "multiple_pct" || name == "miss_pct" ||
           name == "skip_single_pct" || name == "skip_double_pct" || name == "skip_triple_pct";
}

bool is_fill_share(const std::string& name) {
    return name == "single_fill_pct" || name == "missing_fill_pct" || name == "multiple_fill_pct";
}

// The per-replicate array of a metric_stats entry or of a result member; empty when absent.
std::vector<std::optional<double>> per_replicate(const json& holder, const char* key) {
    std::vector<std::optional<double>> out;
    if (!holder.is_object() || !holder.contains(key) || !holder[key].is_array())
        return out;
    for (const auto& v : holder[key])
        out.push_back(v.is_number() && std::isfinite(v.get<double>())
                          ? std::optional<double>(v.get<double>())
                          : std::nullopt);
    return out;
}

// A share's events and trials per replicate, from its per-replicate shares and the trials each
// replicate had (spacings for spacing shares, counted cells for fill shares).
std::optional<metrics::ProportionInterval> pooled_share(const json& result, const json& stat,
                                                        const std::string& name) {
    const auto shares = per_replicate(stat, "per_replicate");
    std::vector<std::optional<double>> trials;
    if (is_spacing_share(name) && result.contains("sample"))
        trials = per_replicate(result["sample"], "spacings_per_replicate");
    else if (is_fill_share(name) && result["metric_stats"].contains("fill_cells_counted"))
        trials = per_replicate(result["metric_stats"]["fill_cells_counted"], "per_replicate");
    if (shares.empty() || shares.size() != trials.size())
        return std::nullopt;
    std::vector<double> k, n;
    for (std::size_t r = 0; r < shares.size(); ++r)
        if (shares[r] && trials[r] && *trials[r] > 0.0) {
            // The share was computed from whole counts: recover them.
            k.push_back(std::round(*shares[r] / 100.0 * *trials[r]));
            n.push_back(*trials[r]);
        }
    if (n.empty())
        return std::nullopt;
    return metrics::pooled_proportion(k, n);
}

std::optional<Interval> index_interval(const json& result, const std::string& name) {
    if (!result.is_object() || !result.contains("metric_stats") ||
        !result["metric_stats"].is_object() || !result["metric_stats"].contains(name))
        return std::nullopt;
    const json& stat = result["metric_stats"][name];
    const auto mean = number_at(stat, "mean");
    if (!mean)
        return std::nullopt;
    Interval out;
    out.mean = *mean;
    out.n = stat.value("n", std::int64_t{0});
    const bool is_share = is_spacing_share(name) || is_fill_share(name);
    if (is_share) {
        if (const auto p = pooled_share(result, stat, name)) {
            // The pooled share is the count-weighted mean: the interval is around it.
            out.mean = 100.0 * p->p;
            out.method = "wilson_pooled_counts";
            out.n = static_cast<std::int64_t>(std::llround(p->n));
            out.overdispersion = p->overdispersion;
            return bounded(out, 100.0 * p->low, 100.0 * p->high);
        }
    }
    const auto lo = number_at(stat, "ci95_low"), hi = number_at(stat, "ci95_high");
    if (out.n >= 2 && lo && hi) {
        // Shares lie in [0, 100], the spread indices are >= 0: a t-interval past either end
        // claims values no run can give.
        const double floor = 0.0,
                     ceiling = is_share ? 100.0 : std::numeric_limits<double>::infinity();
        const bool clipped = *lo < floor || *hi > ceiling;
        out.method = clipped ? "student_t_replicates_clipped" : "student_t_replicates";
        return bounded(out, std::clamp(*lo, floor, out.mean), std::clamp(*hi, out.mean, ceiling));
    }
    const double spacings = result.contains("sample")
                                ? number_at(result["sample"], "spacings_total").value_or(0.0)
                                : 0.0;
    if (is_spacing_share(name) && spacings >= 1.0) {
        const double k = std::round(*mean / 100.0 * spacings);
        const metrics::ProportionInterval p = metrics::wilson_interval(k, spacings);
        out.method = "wilson_spacings";
        out.n = static_cast<std::int64_t>(spacings);
        return bounded(out, std::min(100.0 * p.low, *mean), std::max(100.0 * p.high, *mean));
    }
    if (name == "precision_iso_pct" || name == "cv_qualified_pct" || name == "cv_all_pct") {
        const double share =
            name == "cv_all_pct"
                ? 1.0
                : number_at(result["metric_stats"].value("qualified_pct", json::object()), "mean")
                          .value_or(0.0) /
                      100.0;
        const double m = std::round(share * spacings);
        if (m >= 3.0) {
            const double rel = name == "precision_iso_pct" ? 0.0 : (*mean / 100.0);
            out.method = "normal_theory_sd";
            const double half = kZ95 * *mean * std::sqrt((0.5 + rel * rel) / (m - 1.0));
            out.n = static_cast<std::int64_t>(m);
            return bounded(out, std::max(0.0, *mean - half), *mean + half);
        }
    }
    out.method = "none";
    return out;
}

json interval_json(const std::optional<Interval>& iv) {
    if (!iv)
        return nullptr;
    json o = {{"mean", iv->mean}, {"method", iv->method}, {"n", iv->n}};
    if (iv->overdispersion)
        o["overdispersion"] = *iv->overdispersion;
    if (iv->half) {
        o["ci95_low"] = iv->low;
        o["ci95_high"] = iv->high;
        o["half_width"] = *iv->half;
    } else {
        o["ci95_low"] = o["ci95_high"] = o["half_width"] = nullptr;
    }
    return o;
}

std::string rung_status(const TradeRungOutcome& r) {
    if (r.state == "succeeded")
        return r.result.is_object() ? "ok" : "failed";
    if (r.state == "cancelled")
        return "cancelled";
    if (r.state == "failed") {
        // A level that cannot model the scene says so; that is an answer, not a broken rung.
        if (r.error.is_object() && r.error.value("code", std::string()) == "unsupported")
            return "refused";
        return "failed";
    }
    return "unfinished";
}

struct Cost {
    std::optional<double> cpu_s, wall_s, particle_steps_per_s, cost_s;
    std::string cost_source;
};

Cost rung_cost(const json& result) {
    Cost c;
    if (!result.is_object())
        return c;
    const json settings = result.value("level_settings", json::object());
    c.cpu_s = number_at(settings, "cpu_s");
    c.wall_s = number_at(settings, "wall_s");
    if (!c.wall_s)
        c.wall_s = number_at(result.value("timing", json::object()), "wall_s");
    c.particle_steps_per_s = number_at(settings, "particle_steps_per_s");
    // CPU seconds are what the rung costs the machine; the analytic level reports only wall
    // time, which is its CPU time (one thread, no waiting).
    if (c.cpu_s) {
        c.cost_s = c.cpu_s;
        c.cost_source = "cpu_s";
    } else if (c.wall_s) {
        c.cost_s = c.wall_s;
        c.cost_source = "wall_s";
    }
    return c;
}

json opt(const std::optional<double>& v) {
    return v ? json(*v) : json(nullptr);
}

// level_settings states most values as text ("3.2e-06"); a leading number is the value.
std::optional<double> setting_number(const json& settings, const char* key) {
    if (auto v = number_at(settings, key))
        return v;
    if (!settings.is_object() || !settings.contains(key) || !settings[key].is_string())
        return std::nullopt;
    const std::string text = settings[key].get<std::string>();
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

// What the DEM level ran with: a ladder value can be overruled (the Hertz contact-time limit
// caps the time step whatever the Rayleigh fraction asks).
json effective_settings(const json& result) {
    if (!result.is_object() || !result.contains("level_settings"))
        return nullptr;
    const json& ls = result["level_settings"];
    if (!setting_number(ls, "dt_s"))
        return nullptr;
    json o = json::object();
    for (const char* key : {"dt_s", "dt_fraction_of_rayleigh", "hertz_contact_time_s",
                            "steps_per_contact", "shear_modulus_scale"})
        o[key] = opt(setting_number(ls, key));
    for (const char* key : {"dt_limited_by", "spheres_per_seed"})
        o[key] = ls.contains(key) ? ls[key] : json(nullptr);
    return o;
}

struct RungView {
    std::string status;
    std::vector<std::optional<Interval>> indices; // per requested index
    Cost cost;
};

// x - ref with Newcombe's square-and-add bounds from each interval's own sides.
struct Difference {
    double value = 0.0, low = 0.0, high = 0.0;
    double half() const { return std::max(value - low, high - value); }
};

Difference difference(const Interval& x, const Interval& ref) {
    Difference d;
    d.value = x.mean - ref.mean;
    d.low = d.value - std::hypot(x.mean - x.low, ref.high - ref.mean);
    d.high = d.value + std::hypot(x.high - x.mean, ref.mean - ref.low);
    return d;
}

bool within(const std::optional<Interval>& a, const std::optional<Interval>& b) {
    if (!(a && b && a->half && b->half))
        return false;
    const Difference d = difference(*a, *b);
    return d.low <= 0.0 && 0.0 <= d.high;
}

// The difference, interval and all, inside +-margin: the rungs agree to within what was asked.
bool equivalent(const std::optional<Interval>& a, const std::optional<Interval>& b, double margin) {
    if (!(a && b && a->half && b->half))
        return false;
    const Difference d = difference(*a, *b);
    return d.low >= -margin && d.high <= margin;
}

bool determinable(const std::optional<Interval>& a) {
    return a && a->half.has_value();
}

// "dem_fine", or "dem_coarse time_step_fraction=0.08": how a rung is named in notes.
std::string rung_label(const json& spec) {
    std::string out = spec.value("level", std::string("?"));
    if (spec.value("kind", std::string()) == "ladder") {
        char value[32] = "?";
        if (spec.contains("value") && spec["value"].is_number())
            std::snprintf(value, sizeof value, "%g", spec["value"].get<double>());
        out += " " + spec.value("setting", std::string("?")) + "=" + value;
    }
    return out;
}

std::string joined(const std::vector<std::string>& parts) {
    std::string out;
    for (const auto& p : parts)
        out += (out.empty() ? "" : ", ") + p;
    return out;
}

std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// What a ladder's setting changed in the run: the time-step fraction is only a request (the
// Hertz contact-time limit caps dt below it), so its ladder is judged by the dt each rung ran.
const char* effective_key(const std::string& setting) {
    if (setting == "time_step_fraction")
        return "dt_s";
    if (setting == "shear_modulus_scale")
        return "shear_modulus_scale";
    if (setting == "spheres_per_seed")
        return "spheres_per_seed";
    return nullptr;
}

std::optional<double> effective_number(const json& effective, const char* key) {
    if (!effective.is_object() || !effective.contains(key))
        return std::nullopt;
    return setting_number(effective, key);
}

// The limit named by the first rung's dt_limited_by, when every rung names the same one; the
// part after " (" restates the rung's own Rayleigh step, which differs by construction.
std::optional<std::string> common_dt_limit(const json& table, const std::vector<std::size_t>& ok) {
    std::optional<std::string> common;
    for (std::size_t r : ok) {
        const json& e = table[r]["effective"];
        const json why = e.is_object() ? e.value("dt_limited_by", json(nullptr)) : json(nullptr);
        if (!why.is_string())
            return std::nullopt;
        std::string text = why.get<std::string>();
        text = text.substr(0, text.find(" ("));
        if (common && *common != text)
            return std::nullopt;
        common = text;
    }
    return common;
}

// When every rung that ran had the same value of what the ladder's setting drives, the ladder
// did not refine it: identical runs "agree", and that agreement says nothing about convergence.
// Returns the note that names why, or nullopt when the setting did move.
std::optional<std::string> unrefined_note(const json& ladder, const json& table,
                                          const std::vector<std::size_t>& ok) {
    const std::string setting = ladder.value("setting", std::string());
    const char* key = effective_key(setting);
    if (!key || ok.size() < 2)
        return std::nullopt;
    std::optional<double> first;
    std::vector<std::string> asked;
    for (std::size_t r : ok) {
        const auto v = effective_number(table[r]["effective"], key);
        if (!v)
            return std::nullopt;
        if (!first)
            first = v;
        if (std::abs(*v - *first) > 1e-9 * std::abs(*first))
            return std::nullopt;
        const json& value = table[r]["spec"].value("value", json(nullptr));
        asked.push_back(value.is_number() ? number_text(value.get<double>()) : "?");
    }
    const std::string every = " at every rung (" + setting + " " + joined(asked) + ")";
    if (setting == "time_step_fraction") {
        const auto limit = common_dt_limit(table, ok);
        return "dt limited by " +
               (limit ? *limit
                      : std::string("another limit than the Rayleigh fraction (see each "
                                    "rung's effective.dt_limited_by)")) +
               every + ": each ran dt = " + number_text(*first) +
               " s, so this ladder does not refine the time step and shows nothing about its "
               "convergence";
    }
    return std::string("every rung ran ") + key + " = " + number_text(*first) + every +
           ", so this ladder does not refine it and shows nothing about its convergence";
}

} // namespace

json analyze_trade_study(const json& request, const std::vector<TradeRungOutcome>& rungs,
                         bool study_cancelled) {
    std::vector<std::string> names;
    for (const auto& n : request.value("indices", json::array()))
        if (n.is_string())
            names.push_back(n.get<std::string>());

    std::vector<RungView> views(rungs.size());
    for (std::size_t r = 0; r < rungs.size(); ++r) {
        views[r].status = rung_status(rungs[r]);
        for (const auto& n : names)
            views[r].indices.push_back(views[r].status == "ok" ? index_interval(rungs[r].result, n)
                                                               : std::nullopt);
        views[r].cost = rung_cost(rungs[r].result);
    }

    // The reference: the requested level's own rung; when it did not succeed, the finest level
    // rung that did.
    const std::string wanted = trade_reference_level(request);
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::size_t ref = kNone;
    std::string ref_note;
    for (std::size_t r = 0; r < rungs.size(); ++r)
        if (rungs[r].spec.value("kind", "") == "level" &&
            rungs[r].spec.value("level", "") == wanted)
            ref = r;
    if (ref == kNone || views[ref].status != "ok") {
        const std::string why = ref != kNone ? "the " + wanted + " rung is " + views[ref].status
                                             : "there is no " + wanted + " rung";
        ref = kNone;
        for (std::size_t r = 0; r < rungs.size(); ++r)
            if (rungs[r].spec.value("kind", "") == "level" && views[r].status == "ok")
                ref = r; // level rungs come coarse to fine: the last one is the finest
        ref_note = why + (ref != kNone ? "; the finest level rung that succeeded stands in"
                                       : "; no level rung succeeded, so no errors are computed");
    }

    json out;
    out["indices"] = names;
    out["reference"] = {
        {"requested_level", wanted},
        {"rung", ref != kNone ? json(ref) : json(nullptr)},
        {"level", ref != kNone ? rungs[ref].spec.value("level", json(nullptr)) : json(nullptr)},
        {"note", ref_note.empty() ? json(nullptr) : json(ref_note)}};
    // A cancelled rung has no result: the analysis covers the others, and says which it lacks
    // (the reference falls back above when it is one of them).
    std::vector<std::size_t> cancelled;
    std::vector<std::string> cancelled_labels;
    for (std::size_t r = 0; r < rungs.size(); ++r)
        if (views[r].status == "cancelled") {
            cancelled.push_back(r);
            cancelled_labels.push_back(rung_label(rungs[r].spec));
        }
    if (cancelled.empty() && !study_cancelled) {
        out["partial"] = nullptr;
    } else {
        const std::size_t finished = rungs.size() - cancelled.size();
        out["partial"] = {
            {"study_cancelled", study_cancelled},
            {"cancelled_rungs", cancelled},
            {"cancelled", cancelled_labels},
            {"note",
             std::string(study_cancelled ? "the study was cancelled" : "rungs were cancelled") +
                 ": this analysis covers the " + std::to_string(finished) + " of " +
                 std::to_string(rungs.size()) + " rungs that finished" +
                 (cancelled.empty() ? std::string() : "; cancelled: " + joined(cancelled_labels))}};
    }
    out["error_interval_method"] =
        "Newcombe's square-and-add bounds of the two rungs' 95 % intervals (sqrt(h^2 + h_ref^2) "
        "for symmetric ones); the rungs share the base seed, so this bounds the independent-draw "
        "interval from above";
    const double margin = request.value("convergence_margin", kDefaultConvergenceMargin);
    out["convergence"] = {
        {"margin", margin},
        {"margin_source", request.contains("convergence_margin") ? "request" : "default"},
        {"rule",
         "converged: the two finest rungs' difference, with its 95 % interval, lies inside "
         "+-margin (index units); not_converged: the interval excludes zero; inconclusive: "
         "neither, the intervals are wider than the margin resolves; not_refined: every rung ran "
         "the same value of what the setting drives (the note says which limit)"}};

    json table = json::array();
    for (std::size_t r = 0; r < rungs.size(); ++r) {
        const RungView& v = views[r];
        json row;
        row["rung"] = r;
        row["job_id"] = rungs[r].job_id;
        row["state"] = rungs[r].state;
        row["status"] = v.status;
        row["spec"] = rungs[r].spec;
        row["is_reference"] = ref == r;
        if (rungs[r].error.is_object())
            row["problem"] = {{"code", rungs[r].error.value("code", json(nullptr))},
                              {"message", rungs[r].error.value("message", json(nullptr))}};
        row["cost"] = {{"cpu_s", opt(v.cost.cpu_s)},
                       {"wall_s", opt(v.cost.wall_s)},
                       {"particle_steps_per_s", opt(v.cost.particle_steps_per_s)},
                       {"cost_s", opt(v.cost.cost_s)},
                       {"cost_source", v.cost.cost_s ? json(v.cost.cost_source) : json(nullptr)}};
        json idx = json::object(), err = json::object();
        for (std::size_t i = 0; i < names.size(); ++i) {
            idx[names[i]] = interval_json(v.indices[i]);
            const auto& x = v.indices[i];
            const auto& x_ref = ref != kNone ? views[ref].indices[i] : std::optional<Interval>();
            if (!x || !x_ref) {
                err[names[i]] = nullptr;
                continue;
            }
            const double e = x->mean - x_ref->mean;
            json ej = {{"value", e}, {"abs", std::abs(e)}};
            if (ref == r) {
                ej["ci95_low"] = ej["ci95_high"] = ej["half_width"] = 0.0;
                ej["significant"] = false;
            } else if (x->half && x_ref->half) {
                const Difference d = difference(*x, *x_ref);
                ej["ci95_low"] = d.low;
                ej["ci95_high"] = d.high;
                ej["half_width"] = d.half();
                ej["significant"] = d.low > 0.0 || d.high < 0.0;
            } else {
                ej["ci95_low"] = ej["ci95_high"] = ej["half_width"] = ej["significant"] = nullptr;
            }
            err[names[i]] = ej;
        }
        row["indices"] = idx;
        row["error"] = err;
        row["effective"] = effective_settings(rungs[r].result);
        table.push_back(std::move(row));
    }

    // Pareto front per index: no other rung is both cheaper (or as cheap) and closer.
    json pareto = json::object();
    for (std::size_t i = 0; i < names.size(); ++i) {
        std::vector<std::pair<double, std::size_t>> by_cost;
        for (std::size_t r = 0; r < rungs.size(); ++r)
            if (views[r].cost.cost_s && table[r]["error"][names[i]].is_object())
                by_cost.emplace_back(*views[r].cost.cost_s, r);
        using Entry = std::pair<double, std::size_t>;
        std::sort(by_cost.begin(), by_cost.end(), [&](const Entry& a, const Entry& b) {
            if (a.first != b.first)
                return a.first < b.first;
            return table[a.second]["error"][names[i]]["abs"].get<double>() <
                   table[b.second]["error"][names[i]]["abs"].get<double>();
        });
        json front = json::array();
        double best = std::numeric_limits<double>::infinity();
        for (const auto& [cost, r] : by_cost) {
            const double a = table[r]["error"][names[i]]["abs"].get<double>();
            if (a < best) {
                front.push_back(r);
                best = a;
            }
        }
        pareto[names[i]] = front;
    }
    out["pareto"] = pareto;

    // Convergence per ladder: an index has converged when every rung from some value on lies
    // within the combined interval of the finest rung that ran, the second finest included.
    json ladders = json::array();
    const json requested = request.value("ladders", json::array());
    for (std::size_t l = 0; l < requested.size(); ++l) {
        std::vector<std::size_t> members, ok, lost;
        for (std::size_t r = 0; r < rungs.size(); ++r)
            if (rungs[r].spec.value("kind", "") == "ladder" &&
                rungs[r].spec.value("ladder", std::size_t{9999}) == l) {
                members.push_back(r);
                if (views[r].status == "ok")
                    ok.push_back(r);
                if (views[r].status == "cancelled")
                    lost.push_back(r);
            }
        json lj = {{"ladder", l},
                   {"setting", requested[l].value("setting", "")},
                   {"level", requested[l].value("level", "dem_coarse")},
                   {"rungs", members},
                   {"rungs_ok", ok},
                   {"rungs_cancelled", lost}};
        const std::optional<std::string> unrefined = unrefined_note(lj, table, ok);
        json per = json::object();
        std::vector<std::string> moved, unknown, unresolved;
        for (std::size_t i = 0; i < names.size(); ++i) {
            json pj;
            json steps = json::array();
            std::string verdict = "undetermined";
            json converged_from = nullptr;
            if (ok.size() >= 2) {
                const auto& fin = views[ok.back()].indices[i];
                for (std::size_t k = 0; k + 1 < ok.size(); ++k) {
                    const auto& x = views[ok[k]].indices[i];
                    json s = {{"rung", ok[k]},
                              {"value", rungs[ok[k]].spec.value("value", json(nullptr))}};
                    if (x && fin) {
                        s["difference_from_finest"] = x->mean - fin->mean;
                        const bool both = x->half && fin->half;
                        s["half_width"] = both ? json(difference(*x, *fin).half()) : json(nullptr);
                        s["within"] = both ? json(within(x, fin)) : json(nullptr);
                        s["within_margin"] =
                            both ? json(equivalent(x, fin, margin)) : json(nullptr);
                    }
                    steps.push_back(s);
                }
                const auto& second = views[ok[ok.size() - 2]].indices[i];
                if (determinable(second) && determinable(fin)) {
                    verdict = equivalent(second, fin, margin) ? "converged"
                              : !within(second, fin)          ? "not_converged"
                                                              : "inconclusive";
                    if (verdict == "converged") {
                        std::size_t from = ok.size() - 1;
                        while (from > 0 && equivalent(views[ok[from - 1]].indices[i], fin, margin))
                            --from;
                        converged_from = rungs[ok[from]].spec.value("value", json(nullptr));
                    }
                }
            }
            if (unrefined) {
                verdict = "not_refined";
                converged_from = nullptr;
            }
            pj["verdict"] = verdict;
            pj["converged_from"] = converged_from;
            pj["against_finest"] = steps;
            if (verdict == "not_converged")
                moved.push_back(names[i]);
            if (verdict == "undetermined")
                unknown.push_back(names[i]);
            if (verdict == "inconclusive")
                unresolved.push_back(names[i]);
            per[names[i]] = pj;
        }
        // One index still moving is enough to say the ladder has not converged; one that the
        // intervals cannot resolve keeps it from reading converged.
        std::string verdict = "undetermined";
        if (!moved.empty())
            verdict = "not_converged";
        else if (!unresolved.empty())
            verdict = "inconclusive";
        else if (unknown.size() < names.size())
            verdict = "converged";
        if (unrefined)
            verdict = "not_refined";
        lj["note"] = unrefined ? json(*unrefined) : json(nullptr);
        lj["verdict"] = verdict;
        lj["not_converged"] = moved;
        lj["undetermined"] = unknown;
        lj["inconclusive"] = unresolved;
        lj["per_index"] = per;
        ladders.push_back(std::move(lj));
    }
    out["ladders"] = ladders;
    out["rungs"] = table;
    return out;
}

namespace {

json at(const json& o, const std::string& a, const char* b) {
    if (!o.is_object() || !o.contains(a) || !o[a].is_object())
        return nullptr;
    return o[a].value(b, json(nullptr));
}

} // namespace

std::string trade_table_csv(const json& analysis) {
    std::vector<std::string> names;
    for (const auto& n : analysis.value("indices", json::array()))
        names.push_back(n.get<std::string>());
    std::string out = "rung,kind,level,setting,value,state,status,is_reference,job_id,cpu_s,"
                      "wall_s,particle_steps_per_s,cost_s";
    for (const auto& n : names)
        for (const char* suffix :
             {"", "_ci95_low", "_ci95_high", "_error", "_error_ci95_low", "_error_ci95_high"})
            out += "," + n + suffix;
    out += "\r\n";
    for (const auto& row : analysis.value("rungs", json::array())) {
        const json& spec = row["spec"];
        const json& cost = row["cost"];
        std::vector<json> cells = {row["rung"],
                                   spec.value("kind", json(nullptr)),
                                   spec.value("level", json(nullptr)),
                                   spec.value("setting", json(nullptr)),
                                   spec.value("value", json(nullptr)),
                                   row["state"],
                                   row["status"],
                                   row["is_reference"],
                                   row["job_id"],
                                   cost["cpu_s"],
                                   cost["wall_s"],
                                   cost["particle_steps_per_s"],
                                   cost["cost_s"]};
        for (const auto& n : names) {
            cells.push_back(at(row["indices"], n, "mean"));
            cells.push_back(at(row["indices"], n, "ci95_low"));
            cells.push_back(at(row["indices"], n, "ci95_high"));
            cells.push_back(at(row["error"], n, "value"));
            cells.push_back(at(row["error"], n, "ci95_low"));
            cells.push_back(at(row["error"], n, "ci95_high"));
        }
        for (std::size_t c = 0; c < cells.size(); ++c) {
            if (c > 0)
                out += ',';
            out += csv_cell(cells[c]);
        }
        out += "\r\n";
    }
    return out;
}

} // namespace sowsim::api
