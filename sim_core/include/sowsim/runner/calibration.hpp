// sowsim::runner — calibrations of the analytic fill model as JSON documents
// (schemas/calibration.schema.json, "$defs/calibration"): fitting one from finished DEM runs, the
// shipped default per device, and applying the one a job names to its analytic scene.
//
// A calibration document: {id, version, device, level, source, surface: {terms, factors:
// [{pointer, centre, half_range}], parameters: [{name, log_intercept, log_slopes,
// standard_errors}]}, fit, held_back, held_back_summary, jobs, provenance}. A job carries the
// part the worker needs (id, version, device, level, source, surface) in its "calibration" field,
// so workers stay stateless; the server writes it there when the job names a stored one by id.
#pragma once

#include "sowsim/analytic/scene.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/scene/job.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace sowsim::runner {

// A calibration request (POST /v1/calibrations, schemas/calibration.schema.json) -> its DEM runs.
// request: {name?, base: a job document (its scene's device is the calibration's), factors:
// [{name, pointer, low, high | levels}] over geometry and operating fields, design: a doe design
// (sowsim/doe/json_api.hpp expand_design_json), level: "dem_coarse" (default) | "dem_fine",
// replicates (default 1), held_back: [{pointer: value, ...}] (default none), terms: "linear"
// (default) | "constant"}. Returns {spec: the request with its defaults filled, runs: [{role:
// "fit" | "held_back", point, set: {pointer: value}, document}]}: one job per design point and
// per held-back point, each at the level, with its own seed. Errors name the request field.
Result<std::string> plan_calibration_json(std::string_view request);

// spec: the calibration request as stored (device, level, terms, factors [{name, pointer, low,
// high | levels}]). runs: a JSON array of {job_id, role: "fit" | "held_back", point, state,
// document (the job's canonical document, object), result (its result document or null)}.
// Pools each point's replicates and runs into (empty, single, multiple) cell counts from the
// results' per-replicate fill metrics, fits analytic::fit_fill_surface, and reports the held-back
// points' error against DEM with 95 % intervals. Returns the calibration document without id,
// version and source (the caller stores it and adds them). Errors name the request field or the
// run ("/runs/3/result").
Result<std::string> fit_calibration_json(std::string_view spec, std::string_view runs);

// The sizes a DEM run drew, from its level_settings "seed_size_variants_mm" ("<class>: L x W x T;
// ..."): one class per variant, a copy of the scene's class with those sizes and no spread,
// weighted as the run picks them (class by weight, then a variant uniformly) times `weight`.
// invalid_value naming /level_settings/seed_size_variants_mm for text it cannot read.
Result<analytic::SeedPopulation> drawn_seed_population(std::string_view text,
                                                       const analytic::SeedPopulation& scene_seeds,
                                                       double weight = 1.0);

// The calibration shipped for a device (schemas/calibrations/<device>.json, embedded at build);
// empty when the repository ships none (the finger spoon).
std::string_view shipped_calibration(std::string_view device);

// What made an analytic job's fill probabilities, for level_settings and assumptions.
struct AppliedCalibration {
    std::string id; // "none" when the scene's own fill block was used
    int version = 0;
    std::string level;                      // the DEM level it was fitted at ("" for none)
    std::string source;                     // how it was made, or why there is none
    std::vector<std::string> parameters;    // the fill parameters it set
    std::vector<std::string> factors;       // the pointers its surface depends on
    std::vector<std::string> kept_from_job; // parameters the job's fill block set itself
    std::vector<std::string> warnings;      // factors outside the calibrated box
};

// Applies the job's "calibration" (an embedded object, "default" or absent: the device's shipped
// one, "none": the scene's fill block as given) to `scene`, a copy of the job's analytic scene.
// A fill parameter the job's scene sets to a value other than the device default stays the job's.
// Errors: a calibration for another device, a factor the job cannot give, an unresolved id.
Result<AppliedCalibration> apply_job_calibration(const scene::JobSpec& spec,
                                                 analytic::DeviceScene& scene);

} // namespace sowsim::runner
