// /v1/jobs/{id}/geometry[.stl]: the meter a job simulates, as parts (JSON) and STL, built from
// the job's canonical document through the geometry bridge (meters::build_geometry).
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <cmath>

namespace sowsim::api {
namespace {

std::string url_encode(const std::string& text) {
    static const char* hex = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : text) {
        if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
            out += static_cast<char>(c);
        } else {
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

// Part names are lower_snake; anything else cannot name a part and is refused before building.
bool plain_part_name(const std::string& name) {
    if (name.empty() || name.size() > 128)
        return false;
    for (unsigned char c : name)
        if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.'))
            return false;
    return true;
}

struct GeometryQuery {
    std::string part;
    double t_s = 0.0;
};

std::optional<GeometryQuery> read_query(const httplib::Request& req, httplib::Response& res) {
    GeometryQuery q;
    if (auto p = query(req, "part")) {
        if (!plain_part_name(*p)) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/part",
                                          "part must be a part name as the parts list gives it"));
            return std::nullopt;
        }
        q.part = *p;
    }
    if (auto t = query(req, "t_s")) {
        char* end = nullptr;
        q.t_s = std::strtod(t->c_str(), &end);
        if (t->empty() || *end != '\0' || !std::isfinite(q.t_s) || q.t_s < 0.0 || q.t_s > 1e6) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/t_s",
                                          "t_s must be a time in seconds from 0 to 1e6"));
            return std::nullopt;
        }
    }
    return q;
}

// The job's canonical document, or a problem sent (unknown job, no bridge in this build).
std::optional<std::string> job_document(const httplib::Request& req, httplib::Response& res,
                                        ApiContext& ctx) {
    if (!ctx.bridges.job_geometry) {
        send_problem(res,
                     Problem::of(ProblemCode::unsupported, "meter geometry is not in this build"));
        return std::nullopt;
    }
    auto job = ctx.store.get_job(req.matches[1].str(), true);
    if (!job) {
        send_error(res, job.error());
        return std::nullopt;
    }
    return std::move(job->document);
}

// What both geometry routes start from: the query (only part and t_s) and the job's document,
// or a problem already sent.
struct GeometryRequest {
    GeometryQuery query;
    std::string document;
};

std::optional<GeometryRequest> geometry_request(const httplib::Request& req, httplib::Response& res,
                                                ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"part", "t_s"}))
        return std::nullopt;
    auto q = read_query(req, res);
    if (!q)
        return std::nullopt;
    auto document = job_document(req, res, ctx);
    if (!document)
        return std::nullopt;
    return GeometryRequest{std::move(*q), std::move(*document)};
}

void parts(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto r = geometry_request(req, res, ctx);
    if (!r)
        return;
    const GeometryQuery& q = r->query;
    const std::string& document = r->document;
    const std::string id = req.matches[1].str();
    if (!q.part.empty()) {
        auto stl = ctx.bridges.job_geometry(document, "stl_binary", q.part, q.t_s);
        if (!stl)
            return send_error(res, stl.take_error());
        res.set_header("Content-Disposition",
                       "attachment; filename=\"" + id + "_" + q.part + ".stl\"");
        res.status = 200;
        res.set_content(*stl, "model/stl");
        return;
    }
    auto body = ctx.bridges.job_geometry(document, "json", "", q.t_s);
    if (!body)
        return send_error(res, body.take_error());
    json doc = json::parse(*body, nullptr, false);
    if (doc.is_discarded())
        return send_problem(
            res, Problem::of(ProblemCode::internal, "the geometry bridge answered no JSON"));
    const std::string base = "/v1/jobs/" + id + "/geometry";
    const std::string at = q.t_s > 0.0 ? "&t_s=" + std::to_string(q.t_s) : "";
    for (auto& p : doc["parts"])
        p["stl"] = base + "?part=" + url_encode(p.value("name", std::string())) + at;
    doc["job_id"] = id;
    // Appended, not concatenated from temporaries: g++ 12 warns falsely (-Wrestrict) on the latter.
    std::string all_parts = base;
    all_parts.append(".stl");
    if (!at.empty())
        all_parts.append("?").append(at, 1, std::string::npos);
    doc["links"] = {{"all_parts_stl", all_parts}, {"trace_xdmf", "/v1/jobs/" + id + "/trace.xdmf"}};
    send_json(res, 200, doc);
}

void all_parts_stl(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto r = geometry_request(req, res, ctx);
    if (!r)
        return;
    const GeometryQuery& q = r->query;
    const std::string& document = r->document;
    auto stl = ctx.bridges.job_geometry(document, "stl_ascii", q.part, q.t_s);
    if (!stl)
        return send_error(res, stl.take_error());
    res.set_header("Content-Disposition",
                   "attachment; filename=\"" + req.matches[1].str() + ".stl\"");
    res.status = 200;
    res.set_content(*stl, "model/stl");
}

} // namespace

void add_geometry_routes(std::vector<Route>& t) {
    t.push_back({"GET", "/v1/jobs/{id}/geometry", Auth::none, BodyKind::none, "",
                 "service/geometry",
                 "The job's meter as parts (name, role, material, triangles, bounds, STL link), "
                 "pockets, zones and derived dimensions; ?part=NAME answers that part as binary "
                 "STL (model/stl). ?t_s places moving parts at that time.",
                 "application/json", "part,t_s", parts});
    t.push_back({"GET", "/v1/jobs/{id}/geometry.stl", Auth::none, BodyKind::none, "", "",
                 "Every part of the job's meter as one multi-solid ASCII STL (solid NAME ... "
                 "endsolid NAME per part; ?part=NAME one part), SI metres, z up.",
                 "model/stl", "part,t_s", all_parts_stl});
}

} // namespace sowsim::api
