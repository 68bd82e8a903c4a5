#include "checks.hpp"
#include "device_hooks.hpp"

#include "sowsim/analytic/disclosure.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/scene/device_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace sowsim::scene::detail {

std::string fmt(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

double rad(double deg_value) {
    return deg_value * k_pi / 180.0;
}

double upper(const an::SizeDistribution& d) {
    return d.mean + 2.0 * d.sd;
}
double lower(const an::SizeDistribution& d) {
    return d.mean - 2.0 * d.sd;
}

std::string class_path(std::size_t i) {
    return "/scene/seeds/mixture/" + std::to_string(i);
}

namespace {

// Which operating field a derived meter speed is blamed on: the meter speed when it was given.
std::string meter_speed_path(const an::OperatingPoint& p) {
    return p.meter_speed_rpm ? "/scene/operating/meter_speed_rpm"
                             : "/scene/operating/planter_speed_kmh";
}

} // namespace

void check_limit(const CheckContext& c, const an::OperatingPoint& point, double n_rpm,
                 double limit_rpm, const std::string& what) {
    if (!(limit_rpm > 0.0) || n_rpm <= limit_rpm * (1.0 + k_limit_tolerance))
        return;
    const std::string text = "meter speed " + fmt(n_rpm, 4) + " r/min exceeds " + what + " " +
                             fmt(limit_rpm, 4) + " r/min";
    if (c.spec.scene.allow_beyond_limit)
        c.warn(text + "; run anyway (allow_beyond_limit), the fill degrades accordingly");
    else
        c.error(meter_speed_path(point),
                text + " (set operating.allow_beyond_limit to run it anyway)");
}

an::OperatingValues resolve(const CheckContext& c, const an::OperatingPoint& point, int cells) {
    const int given = int(point.planter_speed_kmh.has_value()) +
                      int(point.meter_speed_rpm.has_value()) + int(point.spacing_m.has_value());
    if (given < 2) {
        c.error("/scene/operating",
                "give two of planter_speed_kmh, meter_speed_rpm and spacing_m (the third follows)");
        return {};
    }
    an::OperatingValues v = an::operating_values(point, cells);
    if (!v.ok && given == 3) {
        // Name the disagreement with numbers: L = v_m 60 / (n z).
        const double l = (*point.planter_speed_kmh / 3.6) * 60.0 / (*point.meter_speed_rpm * cells);
        c.error("/scene/operating",
                "planter_speed_kmh, meter_speed_rpm and spacing_m disagree: " +
                    fmt(*point.planter_speed_kmh) + " km/h at " + fmt(*point.meter_speed_rpm) +
                    " r/min with " + std::to_string(cells) + " cells gives a spacing of " + fmt(l) +
                    " m, not " + fmt(*point.spacing_m) + " m (give two of the three)");
    } else if (!v.ok) {
        c.error("/scene/operating", v.message);
    }
    return v;
}

namespace {

void check_compensation(const CheckContext& c) {
    const auto& comp = c.spec.scene.analytic.compensation;
    if (comp.mode == an::CompensationMode::none)
        return;
    const auto& a = comp.auxiliary;
    if (a.response_time_min_s > a.response_time_max_s)
        c.error("/scene/compensation/auxiliary/response_time_min_s",
                "must not exceed response_time_max_s (" + fmt(a.response_time_max_s) + ")");
    if (a.release_speed_min_m_s > a.release_speed_max_m_s)
        c.error("/scene/compensation/auxiliary/release_speed_min_m_s",
                "must not exceed release_speed_max_m_s (" + fmt(a.release_speed_max_m_s) + ")");
    if (comp.mode == an::CompensationMode::self && comp.self.sensor_position_pitches == 0)
        c.warn("self-compensation with detection at the outlet: the reseed lands more than 1.5 L "
               "after the previous seed and is itself a miss (compensation.md)");
    if (c.spec.device != Device::horizontal_disc)
        c.warn("compensation was studied on the horizontal disc only; its parameters are applied "
               "unchanged to this device");
}

void check_seeds(const CheckContext& c, const std::string& material_name) {
    const MaterialRecord* m = c.spec.scene.seed_material;
    if (!m) {
        std::string known;
        for (const auto& r : materials())
            if (r.kind == MaterialKind::seed && r.reliability == "published-device-study")
                known += std::string(known.empty() ? "" : "; ") + "\"" + std::string(r.name) + "\"";
        c.error("/scene/seeds/material",
                "unknown material \"" + material_name +
                    "\": use a name of data/materials.json exactly, e.g. " + known);
    } else if (m->kind != MaterialKind::seed) {
        c.error("/scene/seeds/material",
                "\"" + material_name + "\" is a wall material, not a seed material");
    } else if (m->reliability != "published-device-study" &&
               c.spec.fidelity != Fidelity::analytic) {
        // The analytic level uses no material values, so only the other levels warn.
        c.warn("seed material \"" + material_name + "\": " + std::string(m->reliability));
    }
    const auto& pop = seed_population(c.spec.scene);
    for (std::size_t i = 0; i < pop.classes.size(); ++i) {
        const auto& s = pop.classes[i];
        if (s.length_mm.mean < s.width_mm.mean || s.width_mm.mean < s.thickness_mm.mean)
            c.warn(class_path(i) + ": sizes are not ordered length >= width >= thickness");
    }
}

// analytic::check_scene paths are relative to the scene and name the struct members
// ("/cell_wheel/operating/point/meter_speed_rpm"); the document is flatter.
std::string document_path(const std::string& analytic_path) {
    std::string p = analytic_path;
    for (std::string_view device : device_names()) {
        std::string prefix = "/";
        prefix += device;
        if (p == prefix || (p.rfind(prefix, 0) == 0 && p[prefix.size()] == '/')) {
            p.erase(0, prefix.size());
            break;
        }
    }
    auto replace = [&](std::string_view from, std::string_view to) {
        if (auto at = p.find(from); at != std::string::npos)
            p.replace(at, from.size(), to);
    };
    replace("/operating/point", "/operating");
    replace("/seeds/classes", "/seeds/mixture");
    return "/scene" + p;
}

// A field the level does not model, set by the job to something else than the default: the user
// expects it to matter, so say that it cannot change this result.
void warn_not_modelled(const CheckContext& c) {
    if (c.spec.fidelity != Fidelity::analytic)
        return; // the DEM levels state their own lists (runner/dem_level.cpp)
    const SplintGaps gaps_default;
    const SplintGaps& gaps = c.spec.scene.splint_gaps;
    for (const auto& n : an::analytic_not_modelled(c.spec.scene.analytic)) {
        bool set = n.set_by_job;
        if (n.field == "/scene/geometry/splint_gap_min_mm")
            set = gaps.min_mm != gaps_default.min_mm;
        else if (n.field == "/scene/geometry/splint_gap_fill_mm")
            set = gaps.fill_mm != gaps_default.fill_mm;
        else if (n.field == "/scene/geometry/splint_gap_drop_mm")
            set = gaps.drop_mm != gaps_default.drop_mm;
        if (set)
            c.warn(n.field + " is set but not modelled at the analytic level (" + n.reason +
                   "): it does not change this result");
    }
}

} // namespace

void check_semantics(const JobSpec& spec, const std::string& material_name,
                     std::vector<FieldError>& errors, std::vector<std::string>& warnings) {
    const CheckContext c{spec, errors, warnings};
    // A mixture entry that could not be read (errors already present) leaves the population
    // incomplete: size rules on it would only add noise.
    const bool mixture_ok = errors.empty();
    check_seeds(c, material_name);
    if (!mixture_ok)
        return;
    device_hooks(spec.device).check(c);
    check_compensation(c);
    warn_not_modelled(c);

    // The analytic module's own checks (what its formulas need); ours above come first and name
    // the fields, so a path we already reported is not reported twice.
    for (auto& e : an::check_scene(spec.scene.analytic)) {
        std::string path = document_path(e.path);
        const bool seen = std::any_of(errors.begin(), errors.end(),
                                      [&](const FieldError& f) { return f.path == path; });
        if (!seen)
            errors.push_back({std::move(path), std::move(e.message)});
    }
}

} // namespace sowsim::scene::detail
