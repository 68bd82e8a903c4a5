// Checkpoints of long DEM jobs (issue 9 item 3). The worker holding a job's lease uploads the
// runner's checkpoint (PUT, multipart, fenced by the lease token like completions: a lapsed or
// foreign lease gets 409), the next holder fetches it (GET, the bytes with their digest) and
// reports that it resumed from it (POST .../resumed); the job's events record both. GET
// /v1/jobs/{id}/checkpoint shows what is stored (no bytes).
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstdlib>

namespace sowsim::api {
namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxLeaseTokenLength = 64;

json checkpoint_json(const db::CheckpointRecord& c) {
    return {{"job_id", c.job_id},
            {"attempt", c.attempt},
            {"worker_id", c.worker_id},
            {"simulated_s", c.simulated_s},
            {"replicate", c.replicate + 1},
            {"replicates_finished", c.replicates_finished},
            {"size_bytes", c.size_bytes},
            {"sha256", c.sha256},
            {"saved_at", rfc3339(c.saved_at)}};
}

void put_checkpoint(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    FormReader form(req, {"job_id", "lease_token", "worker_id", "simulated_s", "replicate",
                          "replicates_finished", "checkpoint"});
    db::NewCheckpoint cp;
    cp.job_id = form.required("job_id");
    if (!cp.job_id.empty() && !is_job_id(cp.job_id))
        form.add_error("/job_id", "is not a job id (j_ and 13 base32 characters)");
    cp.lease_token = form.required("lease_token");
    if (cp.lease_token.size() > kMaxLeaseTokenLength)
        form.add_error("/lease_token",
                       "is longer than " + std::to_string(kMaxLeaseTokenLength) + " characters");
    cp.worker_id = form.required("worker_id");
    if (cp.worker_id.size() > 256)
        form.add_error("/worker_id", "is longer than 256 characters");
    if (auto v = form.number("simulated_s", 0.0, 1e9, "a number in [0, 1e9]"))
        cp.simulated_s = *v;
    if (auto v = form.integer("replicate", 1, 1000000, "an integer >= 1 (the replicate running)"))
        cp.replicate = static_cast<int>(*v) - 1;
    if (auto v = form.integer("replicates_finished", 0, 1000000, "an integer >= 0"))
        cp.replicates_finished = static_cast<int>(*v);
    cp.bytes = form.required("checkpoint");
    if (!form.finish(res))
        return;
    cp.sha256 = sha256_hex(cp.bytes);
    auto saved = ctx.store.save_job_checkpoint(cp);
    if (!saved)
        return send_error(res, saved.error());
    send_json(res, 200, {{"status", "stored"}, {"checkpoint", checkpoint_json(*saved)}});
}

void get_worker_checkpoint(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"job_id", "lease_token"}))
        return;
    const std::string job_id = query(req, "job_id").value_or("");
    const std::string token = query(req, "lease_token").value_or("");
    if (!is_job_id(job_id))
        return send_problem(res, Problem::at(ProblemCode::schema_violation, "/job_id",
                                             "job_id must be a job id (j_ and 13 base32 "
                                             "characters)"));
    if (token.empty() || token.size() > kMaxLeaseTokenLength)
        return send_problem(res, Problem::at(ProblemCode::schema_violation, "/lease_token",
                                             "lease_token is required (the job's lease)"));
    // Fenced like the upload: only the lease holding the job now reads it (409 otherwise).
    auto cp = ctx.store.job_checkpoint(job_id, true, token);
    if (!cp)
        return send_error(res, cp.error());
    if (!*cp)
        return send_problem(res, Problem::at(ProblemCode::not_found, "/job_id",
                                             "job " + job_id + " has no checkpoint"));
    const db::CheckpointRecord& c = **cp;
    res.set_header("X-Checkpoint-Sha256", c.sha256);
    res.set_header("X-Checkpoint-Simulated-S", std::to_string(c.simulated_s));
    res.set_header("X-Checkpoint-Attempt", std::to_string(c.attempt));
    res.set_header("X-Checkpoint-Replicates-Finished", std::to_string(c.replicates_finished));
    res.status = 200;
    res.set_content(c.bytes, "application/octet-stream");
}

void post_resumed(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    db::CheckpointResume resume;
    resume.job_id = r.str("job_id", true).value_or("");
    resume.lease_token = r.str("lease_token", true, kMaxLeaseTokenLength).value_or("");
    resume.worker_id = r.str("worker_id", true).value_or("");
    resume.simulated_s = r.number("simulated_s", true, 0.0, 1e9).value_or(0.0);
    resume.replicates_finished =
        static_cast<int>(r.integer("replicates_finished", true, 0, 1000000).value_or(0));
    if (!resume.job_id.empty() && !is_job_id(resume.job_id))
        r.add_error("/job_id", "is not a job id (j_ and 13 base32 characters)");
    if (!r.finish(res))
        return;
    if (auto ok = ctx.store.record_checkpoint_resume(resume); !ok)
        return send_error(res, ok.error());
    send_json(res, 200, {{"status", "recorded"}});
}

void get_job_checkpoint(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const std::string id = req.matches[1].str();
    if (!is_job_id(id))
        return send_problem(res,
                            Problem::at(ProblemCode::not_found, "", "no job with id '" + id + "'"));
    auto cp = ctx.store.job_checkpoint(id, false);
    if (!cp)
        return send_error(res, cp.error());
    send_json(res, 200, {{"checkpoint", *cp ? checkpoint_json(**cp) : json(nullptr)}});
}

} // namespace

void add_checkpoint_routes(std::vector<Route>& t) {
    t.push_back({"PUT", "/v1/workers/checkpoint", Auth::worker, BodyKind::multipart,
                 "service/checkpoint_form", "service/checkpoint_stored",
                 "Store the checkpoint of a running DEM job (the latest replaces the one before); "
                 "fenced by the job's lease token (409 when the lease is not held).",
                 "application/json", "", put_checkpoint});
    t.push_back({"GET", "/v1/workers/checkpoint", Auth::worker, BodyKind::none, "", "",
                 "The checkpoint of a job this lease holds (bytes; digest in X-Checkpoint-Sha256); "
                 "404 when the job has none.",
                 "application/octet-stream", "job_id,lease_token", get_worker_checkpoint});
    t.push_back({"POST", "/v1/workers/checkpoint/resumed", Auth::worker, BodyKind::json_doc,
                 "service/resumed_request", "service/recorded",
                 "Record that the lease holder resumed the job from its checkpoint.",
                 "application/json", "", post_resumed});
    t.push_back({"GET", "/v1/jobs/{id}/checkpoint", Auth::none, BodyKind::none, "",
                 "service/checkpoint",
                 "What is stored of the job's latest checkpoint (attempt, simulated time, size, "
                 "sha256; null when none).",
                 "application/json", "", get_job_checkpoint});
}

} // namespace sowsim::api
