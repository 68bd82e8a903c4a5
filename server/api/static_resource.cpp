// The dashboard: GET / serves index.html, /static/<path> and /<file> serve files of the static
// directory with their content type. Paths are checked segment by segment (no "..", no hidden
// files) and the resolved file must lie inside the static directory.
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <filesystem>
#include <fstream>

namespace sowsim::api {
namespace {

const char* content_type(const std::filesystem::path& p) {
    const std::string ext = p.extension().string();
    if (ext == ".html")
        return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs")
        return "text/javascript; charset=utf-8";
    if (ext == ".css")
        return "text/css; charset=utf-8";
    if (ext == ".json")
        return "application/json";
    if (ext == ".svg")
        return "image/svg+xml";
    if (ext == ".png")
        return "image/png";
    if (ext == ".ico")
        return "image/x-icon";
    if (ext == ".woff2")
        return "font/woff2";
    if (ext == ".map")
        return "application/json";
    if (ext == ".txt")
        return "text/plain; charset=utf-8";
    return "application/octet-stream";
}

bool safe_relative(const std::string& rel) {
    if (rel.empty() || rel.size() > 256 || rel.front() == '/')
        return false;
    size_t i = 0;
    while (i <= rel.size()) {
        const size_t slash = rel.find('/', i);
        const std::string seg =
            rel.substr(i, slash == std::string::npos ? std::string::npos : slash - i);
        if (seg.empty() || seg[0] == '.' || seg.find('\\') != std::string::npos ||
            seg.find('\0') != std::string::npos)
            return false;
        if (slash == std::string::npos)
            break;
        i = slash + 1;
    }
    return true;
}

void serve(const std::string& rel, httplib::Response& res, const ApiContext& ctx) {
    namespace fs = std::filesystem;
    if (!safe_relative(rel))
        return send_problem(res, Problem::at(ProblemCode::not_found, "", "no such file"));
    std::error_code ec;
    const fs::path root = fs::weakly_canonical(ctx.settings.static_dir, ec);
    const fs::path file = fs::weakly_canonical(root / rel, ec);
    const std::string r = root.string() + "/";
    if (ec || file.string().compare(0, r.size(), r) != 0 || !fs::is_regular_file(file, ec))
        return send_problem(res, Problem::at(ProblemCode::not_found, "", "no such file"));
    std::ifstream in(file, std::ios::binary);
    if (!in)
        return send_problem(res, Problem::at(ProblemCode::not_found, "", "no such file"));
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content(
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()),
        content_type(file));
}

void index(const httplib::Request&, httplib::Response& res, ApiContext& ctx) {
    serve("index.html", res, ctx);
}
void static_file(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    serve(req.matches[1].str(), res, ctx);
}

} // namespace

void add_static_routes(std::vector<Route>& t) {
    t.push_back(
        {"GET", "/", Auth::none, BodyKind::none, "", "", "The dashboard.", "text/html", "", index});
    t.push_back({"GET", "/static/{path:.+}", Auth::none, BodyKind::none, "", "",
                 "Dashboard assets.", "application/octet-stream", "", static_file});
    t.push_back({"GET",
                 "/{file:[A-Za-z0-9_-]+\\.(?:html|js|mjs|css|svg|png|ico|json|map|txt|woff2)}",
                 Auth::none, BodyKind::none, "", "",
                 "Dashboard assets at the root (index.html's siblings).",
                 "application/octet-stream", "", static_file});
}

} // namespace sowsim::api
