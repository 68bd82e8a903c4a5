// Calibration documents: fitted from finished DEM runs, shipped per device, applied to a job's
// analytic scene (formats at sowsim/runner/calibration.hpp).
#include "sowsim/runner/calibration.hpp"

#include "sowsim/analytic/calibration.hpp"
#include "sowsim/metrics/proportion.hpp"
#include "sowsim/scene/registry.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

namespace sowsim::runner {
namespace generated {
std::string_view calibration_text(std::string_view device); // embedded_calibrations_generated.cpp
} // namespace generated

namespace {

using json = nlohmann::json;
namespace an = sowsim::analytic;

constexpr const char* kUncalibratedSource = "uncalibrated: published-point fit";

json number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

int cells_of(const an::DeviceScene& s) {
    return an::visit_params(s, [](const auto& p) { return p.cells(); });
}

const an::OperatingPoint& point_of(const an::DeviceScene& s) {
    return an::visit_params(
        s, [](const auto& p) -> const an::OperatingPoint& { return p.operating.point; });
}

// A factor's value in a job: the operating point's three values from the resolved point (a job
// may give any two of them), anything else from the canonical document at the pointer.
Result<double> factor_value(const json& doc, const an::DeviceScene& scene,
                            const std::string& pointer) {
    const an::OperatingValues ov = an::operating_values(point_of(scene), cells_of(scene));
    if (pointer == "/scene/operating/planter_speed_kmh")
        return ov.planter_speed_m_s * 3.6;
    if (pointer == "/scene/operating/meter_speed_rpm")
        return ov.meter_speed_rpm;
    if (pointer == "/scene/operating/spacing_m")
        return ov.spacing_m;
    json::json_pointer p;
    try {
        p = json::json_pointer(pointer);
    } catch (const json::exception&) {
        return Error::at(ErrorCode::invalid_value, pointer, "not a JSON pointer");
    }
    if (!doc.contains(p) || !doc.at(p).is_number())
        return Error::at(ErrorCode::invalid_value, pointer,
                         "the calibration depends on " + pointer +
                             ", which this job document does not give as a number");
    return doc.at(p).get<double>();
}

Result<an::FillSurface> parse_surface(const json& cal, an::Device device) {
    const std::string at = "/calibration/surface";
    if (!cal.contains("surface") || !cal["surface"].is_object())
        return Error::at(ErrorCode::invalid_value, at, "the calibration has no surface");
    const json& s = cal["surface"];
    an::FillSurface out;
    out.device = device;
    for (const json& f : s.value("factors", json::array())) {
        an::CalibrationFactor c;
        c.pointer = f.value("pointer", std::string());
        c.centre = f.value("centre", 0.0);
        c.half_range = f.value("half_range", 0.0);
        if (c.pointer.empty() || !(c.half_range > 0.0))
            return Error::at(ErrorCode::invalid_value, at + "/factors",
                             "each factor needs a pointer and a half_range > 0");
        out.factors.push_back(c);
    }
    for (const json& p : s.value("parameters", json::array())) {
        an::CalibratedParameter c;
        c.name = p.value("name", std::string());
        if (!p.contains("log_intercept") || !p["log_intercept"].is_number())
            return Error::at(ErrorCode::invalid_value, at + "/parameters",
                             "parameter '" + c.name + "' has no log_intercept");
        c.log_intercept = p["log_intercept"].get<double>();
        for (const json& v : p.value("log_slopes", json::array()))
            c.log_slopes.push_back(v.is_number() ? v.get<double>() : 0.0);
        if (!c.log_slopes.empty() && c.log_slopes.size() != out.factors.size())
            return Error::at(ErrorCode::invalid_value, at + "/parameters",
                             "parameter '" + c.name + "' needs one slope per factor");
        out.parameters.push_back(c);
    }
    if (out.parameters.empty())
        return Error::at(ErrorCode::invalid_value, at + "/parameters",
                         "the calibration sets no parameter");
    return out;
}

json surface_json(const an::FillSurface& s, bool linear) {
    json factors = json::array(), params = json::array();
    for (const auto& f : s.factors)
        factors.push_back(
            {{"pointer", f.pointer}, {"centre", f.centre}, {"half_range", f.half_range}});
    for (const auto& p : s.parameters) {
        json se = json::array();
        for (double v : p.standard_errors)
            se.push_back(number(v));
        params.push_back({{"name", p.name},
                          {"log_intercept", p.log_intercept},
                          {"log_slopes", p.log_slopes},
                          {"standard_errors", std::move(se)}});
    }
    return {{"terms", linear ? "linear" : "constant"},
            {"factors", std::move(factors)},
            {"parameters", std::move(params)}};
}

struct PointData {
    std::string role;
    int point = 0;
    std::vector<std::string> job_ids;
    std::vector<double> x;
    json set = json::object();
    an::FillObservation obs;
    double cpu_s = 0.0;
    bool have_scene = false;
    // The size variants the point's DEM runs drew, weighted by each run's counted cells; usable
    // only while every run read them and had one replicate (level_settings are replicate 0's).
    an::SeedPopulation drawn;
    std::vector<std::string> drawn_text; // per run, as its level_settings state them
    bool drawn_usable = true;
};

const json* per_replicate(const json& result, const char* metric) {
    if (!result.contains("metric_stats") || !result["metric_stats"].contains(metric))
        return nullptr;
    const json& s = result["metric_stats"][metric];
    return s.contains("per_replicate") && s["per_replicate"].is_array() ? &s["per_replicate"]
                                                                        : nullptr;
}

// Adds a result's per-replicate fill counts to obs; false when it lacks the metrics.
bool add_counts(const json& result, an::FillObservation& obs) {
    const json* n = per_replicate(result, "fill_cells_counted");
    const json* e = per_replicate(result, "missing_fill_pct");
    const json* m = per_replicate(result, "multiple_fill_pct");
    if (!n || !e || !m || n->size() != e->size() || n->size() != m->size())
        return false;
    for (std::size_t r = 0; r < n->size(); ++r) {
        if (!(*n)[r].is_number() || !(*e)[r].is_number() || !(*m)[r].is_number())
            continue; // a replicate that read no cell
        const double cells = (*n)[r].get<double>();
        const auto empty = std::llround(cells * (*e)[r].get<double>() / 100.0);
        const auto multiple = std::llround(cells * (*m)[r].get<double>() / 100.0);
        obs.n_empty += empty;
        obs.n_multiple += multiple;
        obs.n_single += std::llround(cells) - empty - multiple;
    }
    return true;
}

// Adds the sizes the run drew (its level_settings) to p.drawn, weighted by its counted cells.
void add_drawn_sizes(const json& result, const an::SeedPopulation& scene_seeds, PointData& p) {
    const json* n = per_replicate(result, "fill_cells_counted");
    const json& ls = result.value("level_settings", json::object());
    const auto it = ls.find("seed_size_variants_mm");
    if (!n || n->size() != 1 || !(*n)[0].is_number() || it == ls.end() || !it->is_string()) {
        p.drawn_usable = false;
        return;
    }
    auto drawn = drawn_seed_population(it->get<std::string>(), scene_seeds, (*n)[0].get<double>());
    if (!drawn) {
        p.drawn_usable = false;
        return;
    }
    p.drawn_text.push_back(it->get<std::string>());
    for (auto& c : drawn->classes)
        p.drawn.classes.push_back(std::move(c));
}

std::string seeds_note(const an::FillObservation& o) {
    return o.drawn_seeds.classes.empty()
               ? "the scene's population (the DEM run's drawn sizes not usable)"
               : "the DEM run's " + std::to_string(o.drawn_seeds.classes.size()) +
                     " drawn size variants";
}

json rates_json(const an::FillRates& r) {
    return {{"empty_pct", 100.0 * r.empty},
            {"single_pct", 100.0 * r.single},
            {"multiple_pct", 100.0 * r.multiple}};
}

json dem_json(const an::FillObservation& o) {
    const double n = static_cast<double>(o.n_empty + o.n_single + o.n_multiple);
    json out = {{"cells", n}};
    const std::pair<const char*, double> parts[] = {
        {"empty", static_cast<double>(o.n_empty)},
        {"single", static_cast<double>(o.n_single)},
        {"multiple", static_cast<double>(o.n_multiple)}};
    for (const auto& [name, k] : parts) {
        // Wilson: honest near 0 and 1, where DEM fill rates often sit
        const metrics::ProportionInterval ci = metrics::wilson_interval(k, n);
        const double lo = n > 0.0 ? ci.low : 0.0, hi = n > 0.0 ? ci.high : 1.0;
        out[std::string(name) + "_pct"] = {
            {"value", 100.0 * k / n}, {"ci95_low", 100.0 * lo}, {"ci95_high", 100.0 * hi}};
    }
    return out;
}

} // namespace

Result<an::SeedPopulation>
drawn_seed_population(std::string_view text, const an::SeedPopulation& scene_seeds, double weight) {
    const std::string field = "/level_settings/seed_size_variants_mm";
    std::vector<std::pair<std::size_t, an::SeedClass>> read;
    std::map<std::size_t, int> per_class;
    const std::string all(text);
    for (std::size_t at = 0; at < all.size();) {
        std::size_t end = all.find(';', at);
        if (end == std::string::npos)
            end = all.size();
        const std::string item = all.substr(at, end - at);
        unsigned k = 0;
        double l = 0.0, w = 0.0, t = 0.0;
        if (std::sscanf(item.c_str(), " %u: %lf x %lf x %lf", &k, &l, &w, &t) != 4 ||
            k >= scene_seeds.classes.size() || !(l > 0.0 && w > 0.0 && t > 0.0))
            return Error::at(ErrorCode::invalid_value, field,
                             "cannot read drawn seed size '" + item +
                                 "' (class index into the scene's seeds: L x W x T mm)");
        an::SeedClass c = scene_seeds.classes[k];
        c.length_mm = {l, 0.0};
        c.width_mm = {w, 0.0};
        c.thickness_mm = {t, 0.0};
        read.emplace_back(k, std::move(c));
        ++per_class[k];
        at = end + 1;
    }
    if (read.empty())
        return Error::at(ErrorCode::invalid_value, field, "no drawn seed sizes");
    double wsum = 0.0;
    for (const auto& c : scene_seeds.classes)
        wsum += std::max(c.weight, 0.0);
    an::SeedPopulation out;
    for (auto& [k, c] : read) {
        c.weight = std::max(scene_seeds.classes[k].weight, 0.0) / wsum / per_class[k] * weight;
        out.classes.push_back(std::move(c));
    }
    return out;
}

std::string_view shipped_calibration(std::string_view device) {
    return generated::calibration_text(device);
}

Result<std::string> fit_calibration_json(std::string_view spec_text, std::string_view runs_text) {
    const json spec = json::parse(spec_text, nullptr, false);
    const json runs = json::parse(runs_text, nullptr, false);
    if (spec.is_discarded() || !spec.is_object())
        return Error{ErrorCode::invalid_json, "the calibration request is not a JSON object", {}};
    if (runs.is_discarded() || !runs.is_array())
        return Error{ErrorCode::invalid_json, "the calibration runs are not a JSON array", {}};
    // The request names the device through its base scene; a stored spec may carry it itself.
    std::string device_name = spec.value("device", std::string());
    if (device_name.empty() && spec.contains("base") && spec["base"].contains("scene"))
        device_name = spec["base"]["scene"].value("device", std::string());
    auto device = scene::device_from_string(device_name);
    if (!device)
        return Error::at(ErrorCode::invalid_value, "/device",
                         "unknown device '" + device_name + "'");
    const an::Device kind = *device;
    const bool linear = spec.value("terms", std::string("linear")) == "linear";

    std::vector<an::CalibrationFactor> factors;
    const json fs = spec.value("factors", json::array());
    for (std::size_t i = 0; i < fs.size(); ++i) {
        const json& f = fs[i];
        double lo = 0.0, hi = 0.0;
        if (f.contains("low") && f.contains("high")) {
            lo = f["low"].get<double>();
            hi = f["high"].get<double>();
        } else if (f.contains("levels") && f["levels"].is_array() && !f["levels"].empty()) {
            lo = hi = f["levels"][0].get<double>();
            for (const json& v : f["levels"]) {
                lo = std::min(lo, v.get<double>());
                hi = std::max(hi, v.get<double>());
            }
        }
        if (!(hi > lo))
            return Error::at(ErrorCode::invalid_value, "/factors/" + std::to_string(i),
                             "a calibration factor needs low < high (or two distinct levels)");
        factors.push_back({f.value("pointer", std::string()), 0.5 * (lo + hi), 0.5 * (hi - lo)});
    }

    std::map<std::pair<std::string, int>, PointData> points;
    json skipped = json::array(), job_ids = json::array();
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const json& run = runs[i];
        const std::string at = "/runs/" + std::to_string(i);
        const std::string job_id = run.value("job_id", std::string());
        const std::string state = run.value("state", std::string());
        job_ids.push_back(job_id);
        if (!run.contains("result") || !run["result"].is_object()) {
            skipped.push_back({{"job_id", job_id}, {"state", state}});
            continue;
        }
        PointData& p = points[{run.value("role", std::string("fit")), run.value("point", 0)}];
        p.role = run.value("role", std::string("fit"));
        p.point = run.value("point", 0);
        p.job_ids.push_back(job_id);
        if (!p.have_scene) {
            const json& doc = run["document"];
            auto parsed = scene::parse_job_document(doc.dump());
            if (!parsed)
                return Error::at(ErrorCode::invalid_value, at + "/document",
                                 "the run's job document no longer parses: " +
                                     parsed.error().message);
            p.obs.scene = parsed->scene.analytic;
            for (const auto& f : factors) {
                auto v = factor_value(doc, p.obs.scene, f.pointer);
                if (!v)
                    return v.take_error();
                p.x.push_back(*v);
                p.set[f.pointer] = *v;
            }
            p.obs.factor_values = p.x;
            p.have_scene = true;
        }
        if (!add_counts(run["result"], p.obs))
            return Error::at(ErrorCode::invalid_value, at + "/result",
                             "the result has no per-replicate fill_cells_counted / fill rates "
                             "(a result from before calibrations existed?)");
        add_drawn_sizes(
            run["result"],
            an::visit_params(p.obs.scene,
                             [](const auto& d) -> const an::SeedPopulation& { return d.seeds; }),
            p);
        const json& ls = run["result"].value("level_settings", json::object());
        if (ls.contains("cpu_s") && ls["cpu_s"].is_number())
            p.cpu_s += ls["cpu_s"].get<double>();
    }

    std::vector<an::FillObservation> fit_obs;
    std::vector<const PointData*> fit_points, held;
    double cpu_total = 0.0;
    for (auto& [key, p] : points) {
        cpu_total += p.cpu_s;
        // The analytic seed sampler folds more than 8 classes into the last one.
        if (p.drawn_usable && !p.drawn.classes.empty() && p.drawn.classes.size() <= 8)
            p.obs.drawn_seeds = p.drawn;
        if (p.obs.n_empty + p.obs.n_single + p.obs.n_multiple == 0) {
            for (const auto& id : p.job_ids)
                skipped.push_back({{"job_id", id}, {"state", "succeeded, no cell counted"}});
            continue;
        }
        if (p.role == "held_back") {
            held.push_back(&p);
        } else {
            fit_points.push_back(&p);
            fit_obs.push_back(p.obs);
        }
    }
    an::FitOptions options;
    options.linear = linear;
    auto fit = an::fit_fill_surface(kind, factors, fit_obs, options);
    if (!fit)
        return fit.take_error();

    json fit_rows = json::array();
    for (std::size_t i = 0; i < fit_points.size(); ++i)
        fit_rows.push_back({{"job_ids", fit_points[i]->job_ids},
                            {"factors", fit_points[i]->set},
                            {"seeds", seeds_note(fit_points[i]->obs)},
                            {"seed_size_variants_mm", fit_points[i]->drawn_text},
                            {"dem", dem_json(fit_points[i]->obs)},
                            {"analytic", rates_json(fit->predicted[i])}});

    json held_rows = json::array();
    double sq[3] = {}, sq_population[3] = {}, covered = 0.0;
    const char* names[3] = {"empty", "single", "multiple"};
    for (const PointData* p : held) {
        auto pred = an::predict_fill_rates(*fit, p->obs);
        if (!pred)
            return pred.take_error();
        const json dem = dem_json(p->obs);
        json analytic = json::object(), error = json::object();
        bool all_cover = true;
        for (int k = 0; k < 3; ++k) {
            auto pick = [&](const an::FillRates& r) {
                return 100.0 * (k == 0 ? r.empty : k == 1 ? r.single : r.multiple);
            };
            const double a = pick(pred->mean), a_lo = pick(pred->low), a_hi = pick(pred->high);
            const json& d = dem[std::string(names[k]) + "_pct"];
            const double dv = d["value"], d_lo = d["ci95_low"], d_hi = d["ci95_high"];
            const double e = a - dv;
            // Independent intervals of the two sides combined in quadrature (as the trade studies
            // do for the error against their reference).
            const double lo = e - std::hypot(a - a_lo, d_hi - dv);
            const double hi = e + std::hypot(a_hi - a, dv - d_lo);
            analytic[std::string(names[k]) + "_pct"] = {
                {"value", a}, {"ci95_low", a_lo}, {"ci95_high", a_hi}};
            error[std::string(names[k]) + "_pct"] = {
                {"value", e}, {"ci95_low", lo}, {"ci95_high", hi}};
            sq[k] += e * e;
            all_cover = all_cover && lo <= 0.0 && hi >= 0.0;
        }
        covered += all_cover ? 1.0 : 0.0;
        // What a job at this point gets: the calibrated model over the scene's population.
        an::DeviceScene at_population = p->obs.scene;
        if (auto ok = an::apply_fill_surface(fit->surface, p->obs.factor_values, at_population);
            !ok)
            return ok.take_error();
        const an::FillRates pop = an::expected_fill_rates(at_population);
        for (int k = 0; k < 3; ++k) {
            const double a = 100.0 * (k == 0 ? pop.empty : k == 1 ? pop.single : pop.multiple);
            const double e = a - dem[std::string(names[k]) + "_pct"]["value"].get<double>();
            sq_population[k] += e * e;
        }
        held_rows.push_back({{"job_ids", p->job_ids},
                             {"factors", p->set},
                             {"seeds", seeds_note(p->obs)},
                             {"seed_size_variants_mm", p->drawn_text},
                             {"dem", dem},
                             {"analytic", std::move(analytic)},
                             {"analytic_at_population", rates_json(pop)},
                             {"error", std::move(error)}});
    }
    json summary = {{"points", held.size()}};
    if (!held.empty()) {
        const double n = static_cast<double>(held.size());
        summary["rms_error_pct"] = {{"empty", std::sqrt(sq[0] / n)},
                                    {"single", std::sqrt(sq[1] / n)},
                                    {"multiple", std::sqrt(sq[2] / n)}};
        summary["points_within_interval"] = covered;
        summary["rms_error_pct_at_population"] = {{"empty", std::sqrt(sq_population[0] / n)},
                                                  {"single", std::sqrt(sq_population[1] / n)},
                                                  {"multiple", std::sqrt(sq_population[2] / n)}};
    }

    json out = {{"device", device_name},
                {"level", spec.value("level", std::string("dem_coarse"))},
                {"surface", surface_json(fit->surface, linear)},
                {"fit",
                 {{"points", std::move(fit_rows)},
                  {"deviance", fit->deviance},
                  {"degrees_of_freedom", fit->degrees_of_freedom},
                  {"evaluations", fit->evaluations},
                  {"converged", fit->converged},
                  {"method", "multinomial maximum likelihood of the DEM cell counts; log-linear "
                             "surface, normal prior sd 3 on slopes and 10 on intercepts (log "
                             "scale); Nelder-Mead; standard errors from the curvature; the model "
                             "is evaluated at the seed sizes each DEM run drew (its size "
                             "variants), held-back points too ('analytic'); "
                             "'analytic_at_population' is what a job gets"}}},
                {"held_back", std::move(held_rows)},
                {"held_back_summary", std::move(summary)},
                {"jobs", std::move(job_ids)},
                {"runs_without_counts", std::move(skipped)},
                {"dem_cpu_s", cpu_total}};
    return out.dump();
}

Result<AppliedCalibration> apply_job_calibration(const scene::JobSpec& spec,
                                                 an::DeviceScene& scene) {
    AppliedCalibration out;
    const json doc = json::parse(spec.canonical_json, nullptr, false);
    json cal;
    if (!doc.is_discarded() && doc.is_object() && doc.contains("calibration"))
        cal = doc["calibration"];
    const std::string device = std::string(device_name(scene.device));
    if (cal.is_null() || cal == "default") {
        const std::string_view shipped = shipped_calibration(device);
        if (shipped.empty()) {
            out.id = "none";
            out.source = kUncalibratedSource;
            return out;
        }
        cal = json::parse(shipped, nullptr, false);
        if (cal.is_discarded())
            return Error{ErrorCode::internal,
                         "the shipped calibration of the " + device + " is not JSON",
                         {}};
    } else if (cal == "none") {
        out.id = "none";
        out.source = "the job asked for none: the scene's fill block as given (published-point "
                     "fit unless the job sets it)";
        return out;
    } else if (cal.is_string()) {
        return Error::at(ErrorCode::invalid_value, "/calibration",
                         "calibration '" + cal.get<std::string>() +
                             "' was not resolved: the server replaces a stored calibration's id "
                             "with its coefficients when the job is submitted through "
                             "POST /v1/jobs");
    }
    if (!cal.is_object())
        return Error::at(ErrorCode::invalid_value, "/calibration", "must be an id or an object");
    if (cal.value("device", std::string()) != device)
        return Error::at(ErrorCode::invalid_value, "/calibration",
                         "calibration '" + cal.value("id", std::string()) + "' is for the " +
                             cal.value("device", std::string("?")) + ", this job's scene is a " +
                             device);
    auto surface = parse_surface(cal, scene.device);
    if (!surface)
        return surface.take_error();
    std::vector<double> x;
    for (std::size_t i = 0; i < surface->factors.size(); ++i) {
        const an::CalibrationFactor& f = surface->factors[i];
        auto v = factor_value(doc, scene, f.pointer);
        if (!v)
            return v.take_error();
        const double z = (*v - f.centre) / f.half_range;
        if (std::abs(z) > 1.0 + 1e-9)
            out.warnings.push_back(
                f.pointer + " = " + fmt(*v) + " lies outside the calibrated range [" +
                fmt(f.centre - f.half_range) + ", " + fmt(f.centre + f.half_range) +
                "]: the fill surface is extrapolated");
        x.push_back(*v);
        out.factors.push_back(f.pointer);
    }
    // A fill parameter the job's scene sets itself is the job's choice, not the calibration's.
    const an::DeviceScene defaults = an::default_scene(scene.device);
    std::vector<std::pair<std::string, double>> kept;
    for (const auto& p : surface->parameters) {
        auto mine = an::fill_parameter(scene, p.name);
        auto base = an::fill_parameter(defaults, p.name);
        if (!mine || !base)
            return Error::at(ErrorCode::invalid_value, "/calibration/surface/parameters",
                             "'" + p.name + "' is not a calibrated fill parameter of the " +
                                 device);
        if (*mine != *base)
            kept.emplace_back(p.name, *mine);
        out.parameters.push_back(p.name);
    }
    if (auto ok = an::apply_fill_surface(*surface, x, scene); !ok)
        return ok.take_error();
    for (const auto& [name, value] : kept) {
        (void)an::set_fill_parameter(scene, name, value);
        out.kept_from_job.push_back(name);
    }
    out.id = cal.value("id", std::string("unnamed"));
    out.version = cal.value("version", 0);
    out.level = cal.value("level", std::string());
    out.source = cal.value("source", std::string());
    return out;
}

} // namespace sowsim::runner
