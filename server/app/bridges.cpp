// The sim_core functions the routes use, behind api::Bridges (the api layer itself depends on no
// sim_core module, so its tests can inject fakes).
#include "app/service.hpp"

#include "app/geometry_bridge.hpp"

#include "sowsim/scene/job.hpp"
#include "sowsim/schema/validator.hpp"
#include "sowsim/trace/image.hpp"
#include "sowsim/trace/xdmf.hpp"
#include "sowsim/doe/json_api.hpp"
#include "sowsim/runner/calibration.hpp"
#include "cron.hpp"

namespace sowsim::app {

api::Bridges sim_core_bridges() {
    // Every embedded schema compiles here, at start, rather than inside the first request that
    // needs one: ~0.1 s in a Release build and over 1 s under ASan, which a client would see as
    // a slow first answer (and the hardening test's design-refusal deadline did).
    (void)schema::embedded_validator(schema::SchemaId::job);
    api::Bridges b;
    b.validate_job = [](std::string_view body) -> Result<api::ValidatedJob> {
        auto spec = scene::parse_job_document(body);
        if (!spec)
            return spec.take_error();
        return api::ValidatedJob{std::move(spec->canonical_json), std::move(spec->device_name),
                                 std::move(spec->fidelity_name),  std::move(spec->name),
                                 std::move(spec->tags),           spec->priority};
    };
    b.validate_result = [](std::string_view body, api::json* parsed) -> Result<std::string> {
        // Kept as the worker sent it: a sowsim worker's text is nlohmann's compact dump already,
        // the same bytes the re-dump made (and the copy inside its trace).
        if (auto checked = schema::check_as_sent(schema::SchemaId::result, body, parsed); !checked)
            return checked.take_error();
        return std::string(body);
    };
    b.validate_sweep = [](std::string_view body) -> Result<std::string> {
        return schema::check_document(schema::SchemaId::sweep, body, false);
    };
    b.validate_trade_study = [](std::string_view body) -> Result<std::string> {
        return schema::check_document(schema::SchemaId::trade_study, body, true);
    };
    b.list_datasets = [](const std::string& bytes) -> Result<std::string> {
        auto list = trace::list_datasets(bytes);
        if (!list)
            return list.take_error();
        return trace::datasets_json(*list);
    };
    b.read_dataset = [](const std::string& bytes, const std::string& path, std::int64_t start,
                        std::int64_t count) -> Result<std::string> {
        auto slice = trace::read_dataset_slice(bytes, path, static_cast<std::uint64_t>(start),
                                               static_cast<std::uint64_t>(count));
        if (!slice)
            return slice.take_error();
        return trace::slice_json(*slice);
    };
    b.trace_xdmf = [](const std::string& bytes, const std::string& h5_file,
                      int replicate) -> Result<std::string> {
        return trace::write_xdmf(bytes, {h5_file, replicate});
    };
    b.job_geometry = [](std::string_view document, std::string_view format, std::string_view part,
                        double t_s) { return job_geometry(document, format, part, t_s); };
    b.expand_design = [](std::string_view req) { return doe::expand_design_json(req); };
    b.apply_factors = [](std::string_view base, std::string_view run) {
        return doe::apply_factors_json(base, run);
    };
    b.analyze_sweep = [](std::string_view spec, std::string_view table) {
        return doe::analyze_sweep_json(spec, table);
    };
    b.analyze_table = [](std::string_view req) { return doe::analyze_table_json(req); };
    b.plan_calibration = [](std::string_view req) { return runner::plan_calibration_json(req); };
    b.fit_calibration = [](std::string_view spec, std::string_view runs) {
        return runner::fit_calibration_json(spec, runs);
    };
    b.next_fire = [](const std::string& expr, const std::string& tz,
                     db::Millis after_ms) -> Result<db::Millis> {
        // Cron works in whole seconds: the next firing strictly after the second holding after_ms.
        const auto after = cron::TimePoint(
            std::chrono::seconds(after_ms >= 0 ? after_ms / 1000 : (after_ms - 999) / 1000));
        auto next = cron::next_fire_after(expr, tz, after);
        if (!next)
            return next.take_error();
        return static_cast<db::Millis>(next->time_since_epoch().count()) * 1000;
    };
    return b;
}

} // namespace sowsim::app
