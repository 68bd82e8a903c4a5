// sowsim::db — the records of calibrations (store_calibrations.cpp): a calibration row (versioned
// per device), its DEM runs (one job each, in plan order) and the fit stored once when the last
// run is terminal.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sowsim::db {

enum class JobState;
using Millis = std::int64_t;

struct NewCalibration {
    std::optional<std::string> name;
    std::string device;
    std::string spec_json; // the validated request with its defaults filled
    std::optional<std::string> idempotency_key;
    std::string body_hash;
};

struct CalibrationRecord {
    std::int64_t seq = 0;
    std::string id;
    std::optional<std::string> name;
    std::string device;
    int version = 0;   // 1, 2, ... per device, in creation order
    std::string state; // running | completed | failed | cancelled
    std::string spec_json;
    int n_runs = 0;
    std::optional<std::string> fit_json;
    std::optional<std::string> fit_error_json;
    Millis created_at = 0;
    Millis updated_at = 0;
    std::optional<Millis> finished_at;
    std::vector<std::pair<JobState, std::int64_t>> runs_by_state;
};

// One run as the fit reads it: its plan entry (role, point, set), its job, and the parts of the
// result the fit needs ({metric_stats, level_settings}).
struct CalibrationRunRow {
    std::int64_t run = 0;
    std::string job_id;
    JobState state{};
    std::string spec_json;
    std::string document_json;
    std::optional<std::string> result_json;
};

struct CalibrationPage {
    std::vector<CalibrationRecord> items;
    std::optional<std::int64_t> next_before_seq;
};

} // namespace sowsim::db
