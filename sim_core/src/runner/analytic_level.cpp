// The analytic level: closed-form kinematics once, then one simulate_replicate per replicate.
#include "levels.hpp"

#include "sowsim/analytic/disclosure.hpp"
#include "sowsim/analytic/simulate.hpp"
#include "sowsim/runner/calibration.hpp"

#include <algorithm>
#include <chrono>

namespace sowsim::runner::detail {
namespace {

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v)
        s += (s.empty() ? "" : ", ") + x;
    return s;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
}

// Names the calibration the fill probabilities came from (level_settings) and restates the basis
// of every fill parameter it set (assumptions), so no result hides where its fill rates came from.
void describe_calibration(const AppliedCalibration& c, JobOutput& out) {
    out.level_settings.push_back({"calibration_id", c.id, 0.0});
    out.level_settings.push_back({"calibration_version", "", static_cast<double>(c.version)});
    out.level_settings.push_back({"calibration_level", c.level.empty() ? "none" : c.level, 0.0});
    out.level_settings.push_back({"calibration_source", c.source, 0.0});
    if (!c.factors.empty())
        out.level_settings.push_back({"calibration_factors", joined(c.factors), 0.0});
    if (!c.kept_from_job.empty())
        out.level_settings.push_back({"calibration_kept_from_job", joined(c.kept_from_job), 0.0});
    const std::string basis = c.id == "none" ? c.source
                                             : "calibrated from " + c.level + " DEM: calibration " +
                                                   c.id + " v" + std::to_string(c.version);
    for (auto& a : out.assumptions) {
        if (a.name.rfind("/scene/fill/", 0) != 0)
            continue;
        const std::string param = a.name.substr(12);
        if (c.id == "none")
            a.basis = c.source + "; " + a.basis;
        else if (contains(c.parameters, param) && !contains(c.kept_from_job, param))
            a.basis = basis + (c.factors.empty() ? "" : " (value at this job's factors)");
    }
    for (const auto& w : c.warnings)
        out.warnings.push_back("calibration " + c.id + ": " + w);
}

} // namespace

Result<void> run_analytic(const scene::JobSpec& spec, RunControl& control, JobOutput& out) {
    // The fill probabilities come from the job's calibration (or the device's shipped one), so
    // the level runs on a copy of the scene with the calibrated fill parameters written in.
    analytic::DeviceScene calibrated = spec.scene.analytic;
    auto applied = apply_job_calibration(spec, calibrated);
    if (!applied)
        return applied.take_error();
    const analytic::DeviceScene& scene = calibrated;
    control.progress(0.0, "kinematics");
    auto kin = analytic::derived_kinematics(scene);
    if (!kin)
        return kin.take_error();
    out.kinematics = std::move(kin.value());
    out.theoretical_spacing_m = out.kinematics.theoretical_spacing_m;
    out.not_modelled = analytic::analytic_not_modelled(scene);
    // A calibration factor the fill mechanism ignores reaches the answer through the calibrated
    // surface: it is modelled now.
    std::erase_if(out.not_modelled, [&](const analytic::NotModelled& n) {
        return contains(applied->factors, n.field);
    });
    // The splint gaps are scene-layer fields: whether the job set them is known only here.
    const scene::SplintGaps default_gaps;
    for (auto& n : out.not_modelled) {
        const auto& g = spec.scene.splint_gaps;
        if (n.field == "/scene/geometry/splint_gap_min_mm")
            n.set_by_job = g.min_mm != default_gaps.min_mm;
        else if (n.field == "/scene/geometry/splint_gap_fill_mm")
            n.set_by_job = g.fill_mm != default_gaps.fill_mm;
        else if (n.field == "/scene/geometry/splint_gap_drop_mm")
            n.set_by_job = g.drop_mm != default_gaps.drop_mm;
    }
    out.assumptions = analytic::analytic_assumptions(scene);
    out.level_settings = {
        {"level", "analytic", 0.0},
        {"model", std::string(scene::describe(spec.fidelity)), 0.0},
        {"spacings_per_replicate", "", static_cast<double>(scene.sample.spacings_per_replicate)},
        {"section_length_m", "", scene.sample.section_length_m},
    };
    describe_calibration(*applied, out);
    // The finger-spoon study's "CV" (12.32 % next to 88.41 % qualified) can only be the CV of the
    // qualified spacings; metrics.md reads it as the CV of all spacings. Say which one we matched.
    if (scene.device == analytic::Device::finger_spoon)
        out.level_settings.push_back(
            {"calibration_note",
             "the study's CV is read as cv_qualified_pct (calibrated to 12.3 %); cv_all_pct "
             "cannot be 12 % at 88 % qualified and is not comparable with it",
             0.0});
    out.replicate_results.resize(static_cast<std::size_t>(spec.replicates));
    for (int r = 0; r < spec.replicates; ++r) {
        if (control.cancelled())
            return Error{
                ErrorCode::cancelled, "cancelled before replicate " + std::to_string(r + 1), {}};
        ReplicateResult& rep = out.replicate_results[static_cast<std::size_t>(r)];
        const auto t0 = std::chrono::steady_clock::now();
        // Replicate r draws from the streams of (seed, r) only: bit-identical whatever else runs.
        if (auto ok = analytic::simulate_replicate_into(scene, spec.seed, r, rep.output); !ok)
            return ok.take_error();
        analytic::flat_metrics(rep.output, rep.metrics);
        rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        control.progress(static_cast<double>(r + 1) / spec.replicates,
                         "replicate " + std::to_string(r + 1) + "/" +
                             std::to_string(spec.replicates));
    }
    return {};
}

} // namespace sowsim::runner::detail
