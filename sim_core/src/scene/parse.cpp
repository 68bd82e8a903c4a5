// parse_job_document: schema (with defaults) -> typed scene -> semantic checks.
#include "checks.hpp"
#include "device_hooks.hpp"

#include "sowsim/scene/job.hpp"
#include "sowsim/schema/validator.hpp"

namespace sowsim::scene {
namespace {

using detail::json;
using detail::member;
using detail::read_part;
namespace an = sowsim::analytic;

Error invalid(std::vector<FieldError> errors) {
    Error e{ErrorCode::invalid_value, "", std::move(errors)};
    e.message = e.fields.size() == 1
                    ? e.fields[0].path + ": " + e.fields[0].message
                    : std::to_string(e.fields.size()) + " problems in the scene; see errors";
    return e;
}

} // namespace

Result<JobSpec> parse_job_document(std::string_view text) {
    // The validator hands back the default-filled tree it checked, the same tree its canonical
    // text would parse to, so the document is parsed once here.
    json doc;
    auto canonical = schema::check_document(schema::SchemaId::job, text, true, &doc);
    if (!canonical)
        return canonical.take_error();

    JobSpec spec;
    if (const json& name = member(doc, "name"); name.is_string())
        spec.name = name.get<std::string>();
    spec.fidelity_name = doc.value("fidelity", "analytic");
    const auto fidelity = fidelity_from_string(spec.fidelity_name);
    if (!fidelity)
        return Error::at(ErrorCode::unsupported, "/fidelity",
                         "fidelity \"" + spec.fidelity_name + "\" is not available");
    spec.fidelity = *fidelity;
    if (const json& seed = member(doc, "seed");
        seed.is_number_float() && !(seed.get<double>() < 18446744073709551616.0))
        // 2^64 and above parse as doubles that compare equal to the schema's maximum.
        return Error::at(ErrorCode::schema_violation, "/seed",
                         "must be <= 18446744073709551615 (got " + seed.dump() + ")");
    spec.seed = doc.value("seed", std::uint64_t{1});
    spec.replicates = doc.value("replicates", 3);
    spec.tags = doc.value("tags", std::vector<std::string>{});
    spec.priority = doc.value("priority", 0);
    spec.debug_sleep_s = member(doc, "debug").value("sleep_s", 0.0);
    if (const json& dem = member(doc, "dem"); !dem.empty()) {
        if (spec.fidelity == Fidelity::analytic)
            return Error::at(ErrorCode::invalid_value, "/dem",
                             "the analytic level runs no DEM, so its settings cannot be "
                             "overridden: remove /dem or choose fidelity dem_coarse or dem_fine");
        if (dem.contains("time_step_fraction"))
            spec.dem.time_step_fraction = dem.at("time_step_fraction").get<double>();
        if (dem.contains("shear_modulus_scale"))
            spec.dem.shear_modulus_scale = dem.at("shear_modulus_scale").get<double>();
        if (dem.contains("spheres_per_seed"))
            spec.dem.spheres_per_seed = dem.at("spheres_per_seed").get<int>();
        if (dem.contains("snapshot_every_steps"))
            spec.dem.snapshot_every_steps = dem.at("snapshot_every_steps").get<std::int64_t>();
        if (dem.contains("checkpoint_every_s"))
            spec.dem.checkpoint_every_s = dem.at("checkpoint_every_s").get<double>();
        if (dem.contains("scene_extent")) // the schema's enum admits only these two
            spec.dem.scene_extent = dem.at("scene_extent").get<std::string>() == "maximal"
                                        ? SceneExtent::maximal
                                        : SceneExtent::minimal;
    }

    const json& s = doc.at("scene");
    spec.device_name = s.at("device").get<std::string>();
    const auto device = device_from_string(spec.device_name);
    if (!device)
        return Error::at(ErrorCode::schema_violation, "/scene/device",
                         "unknown device \"" + spec.device_name + "\"");
    spec.device = *device;

    Scene& scene = spec.scene;
    scene.device = *device;
    scene.analytic.device = *device;
    std::vector<FieldError> errors;
    detail::device_hooks(*device).read(s, scene, errors);
    read_part(s, "compensation", scene.analytic.compensation);
    read_part(s, "sample", scene.analytic.sample);
    scene.allow_beyond_limit = member(s, "operating").value("allow_beyond_limit", false);

    const std::string material = member(s, "seeds").value("material", "");
    scene.seed_material = find_material(material);

    detail::check_semantics(spec, material, errors, spec.warnings);
    if (!errors.empty())
        return invalid(std::move(errors));

    spec.canonical_json = std::move(canonical.value());
    return spec;
}

std::string scene_json(const Scene& scene) {
    json s = json::object();
    s["device"] = std::string(to_string(scene.device));
    detail::device_hooks(scene.device).write(s, scene);
    s["operating"]["allow_beyond_limit"] = scene.allow_beyond_limit;
    s["seeds"]["material"] = scene.seed_material ? std::string(scene.seed_material->name) : "";
    s["compensation"] = detail::write_part(scene.analytic.compensation);
    s["sample"] = detail::write_part(scene.analytic.sample);
    return s.dump();
}

const char* to_string(SceneExtent extent) {
    return extent == SceneExtent::maximal ? "maximal" : "minimal";
}

} // namespace sowsim::scene
