// sowsim::scene — job documents: parsing, defaults, semantic validation, the typed scene.
//
// parse_job_document() is what the server calls at submission and the worker calls before it
// runs, so anything accepted can run: (1) schema validation against the embedded
// schemas/job.schema.json, defaults filled; (2) mapping onto the analytic parameter structs;
// (3) semantic checks (impossible or inconsistent values: a cell smaller than the seed, a meter
// speed above the device's limit, a guide slot flatter than the friction angle, an unknown
// material, an operating point that disagrees with itself ...). Errors carry JSON pointers into
// the submitted document ("/scene/operating/meter_speed_rpm").
#pragma once

#include "sowsim/analytic/scene.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/scene/materials.hpp"
#include "sowsim/scene/registry.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::scene {

// Pickup-finger splint gaps (devices.md §4). Checked against the tuber sizes here; the analytic
// fill model does not use them (not in analytic::PickupFingerGeometry).
struct SplintGaps {
    double min_mm = 20.0;  // limit ring
    double fill_mm = 60.0; // while filling
    double drop_mm = 70.0; // while dropping
};

struct Scene {
    Device device = Device::cell_wheel;
    analytic::DeviceScene analytic;                // typed parameters of every stage
    const MaterialRecord* seed_material = nullptr; // never null after parsing
    bool allow_beyond_limit = false;
    SplintGaps splint_gaps; // pickup_finger only
};

// How much of the device and its bench a DEM run builds (fidelity.md "Modelling only what the
// scene requires"): minimal = what the question needs (seeds leaving the region of interest are
// removed, a release is taken at the outlet and flown to the belt in closed form); maximal = the
// full box round every part, and the seeds fall in DEM from the outlet onto the belt plane.
enum class SceneExtent { minimal, maximal };
const char* to_string(SceneExtent extent);

// The job's "dem" block: overrides of a DEM level's own settings (trade-study ladders). An unset
// field keeps the level's value; the result's level_settings name each override.
struct DemOverrides {
    std::optional<double> time_step_fraction; // of the Rayleigh time of the smallest seed sphere
    std::optional<double> shear_modulus_scale;
    std::optional<int> spheres_per_seed;
    std::optional<std::int64_t> snapshot_every_steps;
    std::optional<SceneExtent> scene_extent; // unset: minimal
    // Simulated seconds between checkpoints of a long replicate (0: none); changes no result, so
    // it is not an override of the level's model. Unset: kDefaultCheckpointEveryS.
    std::optional<double> checkpoint_every_s;
    static constexpr double kDefaultCheckpointEveryS = 10.0;
    bool any() const {
        return time_step_fraction || shear_modulus_scale || spheres_per_seed ||
               snapshot_every_steps || scene_extent;
    }
};

struct JobSpec {
    std::optional<std::string> name; // nullopt: the document has none ("" is a name)
    Fidelity fidelity = Fidelity::analytic;
    std::string fidelity_name;
    Device device = Device::cell_wheel;
    std::string device_name;
    std::uint64_t seed = 1;
    int replicates = 3;
    std::vector<std::string> tags;
    int priority = 0;
    double debug_sleep_s = 0.0;
    DemOverrides dem;
    Scene scene;
    std::string canonical_json;        // validated document with defaults filled in, compact
    std::vector<std::string> warnings; // accepted but noteworthy (beyond limits, design rules)
};

// Errors: invalid_json (not JSON), schema_violation (structure, types, schema ranges),
// invalid_value (semantics), unsupported (a fidelity level the device lacks).
Result<JobSpec> parse_job_document(std::string_view json);

// The scene object of a job document as the typed scene means it (every field explicit, compact):
// parsing it again gives the same Scene.
std::string scene_json(const Scene& scene);

} // namespace sowsim::scene
