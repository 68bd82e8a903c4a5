// What the scene layer does per device, one file each (device_<id>.cpp): read the device's parts
// of a scene document into the typed scene, write them back, check their semantics. The table
// that dispatches on the device is generated from SOWSIM_DEVICES (sowsim/common/devices.hpp), so
// adding a device is its row there plus its file here: a row without a file does not link.
#pragma once

#include "checks.hpp"
#include "fields.hpp"
#include "seeds_map.hpp"

#include "sowsim/scene/job.hpp"

#include <string>
#include <vector>

namespace sowsim::scene::detail {

// What a semantic check reads and where it reports.
struct CheckContext {
    const JobSpec& spec;
    std::vector<FieldError>& errors;
    std::vector<std::string>& warnings;

    void error(std::string path, std::string message) const {
        errors.push_back({std::move(path), std::move(message)});
    }
    void warn(std::string message) const { warnings.push_back(std::move(message)); }
};

struct DeviceHooks {
    // The device's parts of the scene document (operating, geometry, fill, release, seeds and
    // whatever else it has) into scene.analytic and scene; mixture errors go to `errors`.
    void (*read)(const json& scene_doc, Scene& scene, std::vector<FieldError>& errors);
    // The inverse: the typed scene's device parts into the scene document.
    void (*write)(json& scene_doc, const Scene& scene);
    // The device's semantic rules (the study's design rules and limits) with document paths.
    void (*check)(const CheckContext& c);
    // The DEM's default damage threshold for the device's seed (scene/device_parts.hpp).
    double default_damage_threshold_n;
};

#define SOWSIM_DEVICE_HOOKS_DECLARE(id, name, kind) extern const DeviceHooks id##_hooks;
SOWSIM_DEVICES(SOWSIM_DEVICE_HOOKS_DECLARE)
#undef SOWSIM_DEVICE_HOOKS_DECLARE

const DeviceHooks& device_hooks(Device device);

// ---- shared by the device files ----

const json& member(const json& j, const char* key);

// Reads the part named `key` of the scene document into `part` (operating, geometry ...).
template <class T> void read_part(const json& scene_doc, const char* key, T& part) {
    Reader r{member(scene_doc, key)};
    visit(r, part);
}

template <class T> json write_part(T part) {
    json obj = json::object();
    Writer w{obj};
    visit(w, part);
    return obj;
}

// The parts every device's parameter struct has.
template <class Params>
void read_common_parts(const json& s, Params& p, std::vector<FieldError>& errors) {
    // The operating point is whatever two (or three) values the document gives; the struct's
    // default point must not fill the gaps.
    p.operating.point = {};
    read_part(s, "operating", p.operating);
    read_part(s, "geometry", p.geometry);
    read_part(s, "fill", p.fill);
    read_part(s, "release", p.release);
    const json& seeds = member(s, "seeds");
    if (auto it = seeds.find("mixture"); it != seeds.end())
        read_mixture(*it, "/scene/seeds/mixture", p.seeds, errors);
}

template <class Params> void write_common_parts(json& s, const Params& p) {
    s["operating"] = write_part(p.operating);
    s["geometry"] = write_part(p.geometry);
    s["fill"] = write_part(p.fill);
    s["release"] = write_part(p.release);
    s["seeds"]["mixture"] = write_mixture(p.seeds);
}

// The read and write hooks of a device whose scene document has the common parts only; `params`
// is its member of analytic::DeviceScene (&an::DeviceScene::cell_wheel).
template <auto params>
void read_common_device(const json& s, Scene& scene, std::vector<FieldError>& errors) {
    read_common_parts(s, scene.analytic.*params, errors);
}
template <auto params> void write_common_device(json& s, const Scene& scene) {
    write_common_parts(s, scene.analytic.*params);
}

// Check helpers (checks.cpp).
std::string fmt(double v, int digits = 3);
double rad(double deg_value);
// Largest sizes of a class: the studies print max values that ANALYTIC reads as mean + 2 sd
// (seeds.hpp), so "largest seed" here is mean + 2 sd and "smallest" mean - 2 sd.
double upper(const an::SizeDistribution& d);
double lower(const an::SizeDistribution& d);
std::string class_path(std::size_t i);
// A meter speed above a limit: an error naming the operating field, or a warning when the job
// allows running beyond limits.
void check_limit(const CheckContext& c, const an::OperatingPoint& point, double n_rpm,
                 double limit_rpm, const std::string& what);
// The operating point's three values from the two (or three, consistent) the document gives.
an::OperatingValues resolve(const CheckContext& c, const an::OperatingPoint& point, int cells);

inline constexpr double k_pi = 3.14159265358979323846;

} // namespace sowsim::scene::detail
