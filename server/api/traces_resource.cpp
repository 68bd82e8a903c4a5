// /v1/jobs/{id}/trace (the HDF5 file, streamed from disk) and the JSON views of its datasets
// (through sowsim::trace's readers on the file's bytes).
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <memory>

namespace sowsim::api {
namespace {

std::optional<std::string> trace_file(const httplib::Request& req, httplib::Response& res,
                                      ApiContext& ctx, db::TraceRecord* record) {
    auto trace = ctx.store.get_trace(req.matches[1].str());
    if (!trace) {
        send_error(res, trace.error());
        return std::nullopt;
    }
    if (record)
        *record = *trace;
    return (std::filesystem::path(ctx.settings.trace_dir) / trace->path).string();
}

void download(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    db::TraceRecord rec;
    auto path = trace_file(req, res, ctx, &rec);
    if (!path)
        return;
    auto file = std::make_shared<std::ifstream>(*path, std::ios::binary);
    if (!*file)
        return send_problem(
            res, Problem::of(ProblemCode::io_error, "the trace file is missing on disk"));
    if (rec.sha256)
        res.set_header("ETag", "\"" + *rec.sha256 + "\"");
    res.set_header("Content-Disposition",
                   "attachment; filename=\"" + req.matches[1].str() + ".h5\"");
    res.status = 200;
    res.set_content_provider(static_cast<size_t>(rec.size), "application/x-hdf5",
                             [file](size_t offset, size_t length, httplib::DataSink& sink) {
                                 std::vector<char> buf(std::min<size_t>(length, 1u << 16));
                                 file->seekg(static_cast<std::streamoff>(offset));
                                 file->read(buf.data(), static_cast<std::streamsize>(buf.size()));
                                 const auto n = file->gcount();
                                 if (n <= 0)
                                     return false;
                                 sink.write(buf.data(), static_cast<size_t>(n));
                                 return true;
                             });
}

std::optional<std::string> read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return std::nullopt;
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void datasets(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!ctx.bridges.list_datasets)
        return send_problem(
            res, Problem::of(ProblemCode::unsupported, "trace reading is not in this build"));
    auto path = trace_file(req, res, ctx, nullptr);
    if (!path)
        return;
    auto bytes = read_all(*path);
    if (!bytes)
        return send_problem(
            res, Problem::of(ProblemCode::io_error, "the trace file is missing on disk"));
    auto body = ctx.bridges.list_datasets(*bytes);
    if (!body)
        return send_error(res, body.error());
    res.status = 200;
    res.set_content(*body, "application/json");
}

std::optional<std::int64_t> int_param(const httplib::Request& req, httplib::Response& res,
                                      const char* name, std::int64_t dflt, std::int64_t max) {
    auto v = query(req, name);
    if (!v)
        return dflt;
    char* end = nullptr;
    const long long n = std::strtoll(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || n < 0 || n > max) {
        send_problem(res, Problem::at(ProblemCode::bad_request, std::string("/query/") + name,
                                      std::string(name) + " must be an integer from 0 to " +
                                          std::to_string(max)));
        return std::nullopt;
    }
    return n;
}

void data(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"path", "start", "count"}))
        return;
    if (!ctx.bridges.read_dataset)
        return send_problem(
            res, Problem::of(ProblemCode::unsupported, "trace reading is not in this build"));
    auto dataset = query(req, "path");
    if (!dataset || dataset->empty() || (*dataset)[0] != '/')
        return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/path",
                                             "path must name a dataset, e.g. /spacings/spacing_m"));
    auto start = int_param(req, res, "start", 0, std::int64_t{1} << 40);
    if (!start)
        return;
    auto count = int_param(req, res, "count", 1000, 100000);
    if (!count)
        return;
    auto path = trace_file(req, res, ctx, nullptr);
    if (!path)
        return;
    auto bytes = read_all(*path);
    if (!bytes)
        return send_problem(
            res, Problem::of(ProblemCode::io_error, "the trace file is missing on disk"));
    auto body = ctx.bridges.read_dataset(*bytes, *dataset, *start, *count);
    if (!body) {
        // The reader names its inputs "/path" and "/start"; on the wire they are query parameters.
        Error e = body.take_error();
        for (auto& f : e.fields)
            if (!f.path.empty() && f.path.rfind("/query", 0) != 0)
                f.path = "/query" + f.path;
        if (e.code == ErrorCode::invalid_value || e.code == ErrorCode::schema_violation)
            return send_problem(res, Problem::of(ProblemCode::bad_request, e.message, e.fields));
        return send_error(res, e);
    }
    res.status = 200;
    res.set_content(*body, "application/json");
}

// The XDMF sidecar names the HDF5 file it describes; by default the name /trace downloads as.
bool plain_file_name(const std::string& name) {
    if (name.empty() || name.size() > 200 || name == "." || name == "..")
        return false;
    for (unsigned char c : name)
        if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.'))
            return false;
    return true;
}

void xdmf(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"replicate", "h5"}))
        return;
    if (!ctx.bridges.trace_xdmf)
        return send_problem(res,
                            Problem::of(ProblemCode::unsupported, "XDMF is not in this build"));
    auto replicate = int_param(req, res, "replicate", 0, 100000);
    if (!replicate)
        return;
    const std::string id = req.matches[1].str();
    std::string h5 = id + ".h5";
    if (auto name = query(req, "h5")) {
        if (!plain_file_name(*name))
            return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/h5",
                                                 "h5 must be a plain file name like run.h5"));
        h5 = *name;
    }
    auto path = trace_file(req, res, ctx, nullptr);
    if (!path)
        return;
    auto bytes = read_all(*path);
    if (!bytes)
        return send_problem(
            res, Problem::of(ProblemCode::io_error, "the trace file is missing on disk"));
    auto body = ctx.bridges.trace_xdmf(*bytes, h5, static_cast<int>(*replicate));
    if (!body) {
        Error e = body.take_error();
        for (auto& f : e.fields)
            if (!f.path.empty() && f.path.rfind("/query", 0) != 0)
                f.path = "/query" + f.path;
        return send_error(res, e);
    }
    res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".xdmf\"");
    res.status = 200;
    res.set_content(*body, "application/xml");
}

} // namespace

void add_trace_routes(std::vector<Route>& t) {
    t.push_back({"GET", "/v1/jobs/{id}/trace", Auth::none, BodyKind::none, "", "",
                 "The job's HDF5 trace file (layout in schemas/trace.md).", "application/x-hdf5",
                 "", download});
    t.push_back({"GET", "/v1/jobs/{id}/trace/datasets", Auth::none, BodyKind::none, "",
                 "service/trace_datasets", "Datasets in the trace: path, shape, dtype.",
                 "application/json", "", datasets});
    t.push_back({"GET", "/v1/jobs/{id}/trace/data", Auth::none, BodyKind::none, "",
                 "service/trace_data", "Rows [start, start+count) of one dataset as JSON.",
                 "application/json", "path,start,count", data});
    t.push_back({"GET", "/v1/jobs/{id}/trace.xdmf", Auth::none, BodyKind::none, "", "",
                 "XDMF 3 sidecar of a DEM trace: its particle frames as a temporal collection "
                 "of Polyvertex grids referencing NAME.h5:/dem/frames/<n>/... (h5: the HDF5 "
                 "file's name beside it, default <id>.h5); open in ParaView with the STL parts "
                 "of /geometry.",
                 "application/xml", "replicate,h5", xdmf});
}

} // namespace sowsim::api
