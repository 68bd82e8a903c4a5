// The OpenAPI 3.1 document, generated from the route table (nothing here lists routes by hand).
// Request and response bodies point at components/schemas, which hold the wire schemas of
// schemas/ as embedded at build time (the same text /v1/schemas/ serves), so the document resolves
// on its own: a linter or client generator reading the file has no server to fetch them from.
// Errors point at the error schema.
#include "api/context.hpp"
#include "api/routes.hpp"
#include "sowsim/schema/validator.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace sowsim::api {
namespace {

// "job.schema.json#/$defs/x" -> "job", "/$defs/x"; "#/$defs/x" -> "", "/$defs/x".
std::pair<std::string, std::string> split_ref(const std::string& ref) {
    const std::size_t hash = ref.find('#');
    std::string file = ref.substr(0, hash);
    std::string pointer = hash == std::string::npos ? "" : ref.substr(hash + 1);
    if (const std::size_t dot = file.find(".schema.json"); dot != std::string::npos)
        file.resize(dot);
    return {file, pointer};
}

// A catalogue is a schema file that is only a list of $defs (service.schema.json): its defs become
// components of their own ("service.job_list"), since the file as a whole is no body's shape.
bool is_catalogue(const std::string& file) {
    static const std::set<std::string> names = [] {
        std::set<std::string> out;
        for (schema::SchemaId id : {
#define SOWSIM_OPENAPI_SCHEMA_ID(id, file) schema::SchemaId::id,
                 SOWSIM_SCHEMA_FILES(SOWSIM_OPENAPI_SCHEMA_ID)
#undef SOWSIM_OPENAPI_SCHEMA_ID
             }) {
            const json s = json::parse(schema::embedded_schema_text(id));
            if (s.contains("$defs") && !s.contains("properties"))
                out.insert(split_ref(std::string(schema::schema_file_name(id))).first);
        }
        return out;
    }();
    return names.count(file) > 0;
}

// "job" -> the job schema's component; "service/job_list" -> the catalogue's def as its own
// component; a pointer into a file ("job", "/$defs/x") -> into that file's component.
std::string schema_ref(const std::string& name, const std::string& pointer = "") {
    const std::size_t slash = name.find('/');
    if (slash != std::string::npos)
        return "#/components/schemas/" + name.substr(0, slash) + "." + name.substr(slash + 1);
    constexpr std::string_view defs = "/$defs/";
    if (is_catalogue(name) && pointer.rfind(defs, 0) == 0) {
        const std::string rest = pointer.substr(defs.size());
        const std::size_t end = rest.find('/');
        return "#/components/schemas/" + name + "." + rest.substr(0, end) +
               (end == std::string::npos ? "" : rest.substr(end));
    }
    return "#/components/schemas/" + name + pointer;
}

std::string repointed(const std::string& ref, const std::string& owner) {
    const auto [file, pointer] = split_ref(ref);
    return schema_ref(file.empty() ? owner : file, pointer);
}

// A schema's references (each $ref and each discriminator mapping) re-pointed into
// components/schemas: its own "#/..." pointers under its component, a sibling file to that
// file's component.
void repoint_refs(json& node, const std::string& owner) {
    if (node.is_array()) {
        for (json& item : node)
            repoint_refs(item, owner);
        return;
    }
    if (!node.is_object())
        return;
    for (auto it = node.begin(); it != node.end(); ++it) {
        if (it.key() == "$ref" && it->is_string()) {
            *it = repointed(it->get<std::string>(), owner);
        } else if (it.key() == "discriminator" && it->contains("mapping")) {
            for (auto& target : (*it)["mapping"])
                if (target.is_string())
                    target = repointed(target.get<std::string>(), owner);
        } else {
            repoint_refs(*it, owner);
        }
    }
}

json embedded_components() {
    json out = json::object();
    for (schema::SchemaId id : {
#define SOWSIM_OPENAPI_SCHEMA_ID(id, file) schema::SchemaId::id,
             SOWSIM_SCHEMA_FILES(SOWSIM_OPENAPI_SCHEMA_ID)
#undef SOWSIM_OPENAPI_SCHEMA_ID
         }) {
        json s = json::parse(schema::embedded_schema_text(id));
        const std::string name = split_ref(std::string(schema::schema_file_name(id))).first;
        // $id would rebase every reference inside on the file's name; the component is reached
        // by its pointer instead (the served file under /v1/schemas/ keeps both).
        s.erase("$id");
        s.erase("$schema");
        repoint_refs(s, name);
        if (is_catalogue(name)) {
            for (auto& [def, schema] : s["$defs"].items())
                out[name + "." + def] = std::move(schema);
        } else {
            out[name] = std::move(s);
        }
    }
    return out;
}

// The 4XX answers a route can give, from what the HTTP layer checks before and around its
// handler (route_table.cpp's gate): every request can be malformed (400 from the parser); a token
// is checked on routes with an auth kind or the read scope; path parameters name something that
// may not exist; bodies have a size limit, a media type and a schema.
std::vector<std::pair<int, const char*>> client_errors(const Route& r) {
    std::vector<std::pair<int, const char*>> out = {{400, "Malformed request"}};
    if (r.auth != Auth::none || needs_read_scope(r)) {
        out.emplace_back(401, "Missing or unknown token");
        out.emplace_back(403, "The token lacks the scope this route needs");
    }
    if (!path_parameters(r.path).empty())
        out.emplace_back(404, "No such resource");
    if (r.body != BodyKind::none) {
        out.emplace_back(413, "Body over the route's size limit");
        out.emplace_back(415, "Wrong Content-Type");
    }
    if (r.body == BodyKind::json_doc)
        out.emplace_back(422, "The document fails its schema or the scene checks");
    if (r.success == Success::created_or_replayed)
        out.emplace_back(409, "The Idempotency-Key was used with another document");
    return out;
}

std::string operation_id(const Route& r) {
    std::string id = r.method;
    std::transform(id.begin(), id.end(), id.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    for (char ch : openapi_path(r.path)) {
        if (std::isalnum(static_cast<unsigned char>(ch)))
            id += ch;
        else if (id.back() != '_')
            id += '_';
    }
    while (!id.empty() && id.back() == '_')
        id.pop_back();
    return id;
}

std::vector<std::pair<int, const char*>> success_statuses(const Route& r) {
    switch (r.success) {
    case Success::created:
        return {{201, "Created"}};
    case Success::created_or_replayed:
        return {{201, "Created"}, {200, "An earlier request with the same Idempotency-Key"}};
    case Success::no_content:
        return {{204, "Done"}};
    case Success::ok:
        break;
    }
    return {{200, "Success"}};
}

// The problem table (problem.hpp) as the document's list of codes: a client can switch on the
// type URN knowing every value it may see and the status each comes with.
json problem_codes_json() {
    json out = json::array();
    for (const ProblemKind& k : problem_kinds())
        out.push_back({{"type", std::string("urn:sowsim:problem:") + k.name},
                       {"code", k.name},
                       {"status", k.status},
                       {"title", k.title}});
    return out;
}

std::string problem_codes_description() {
    std::string text =
        "Problem details. The type is urn:sowsim:problem:<code>, the code one of:\n\n"
        "| code | status | title |\n|---|---|---|\n";
    for (const ProblemKind& k : problem_kinds())
        text += std::string("| ") + k.name + " | " + std::to_string(k.status) + " | " + k.title +
                " |\n";
    return text;
}

} // namespace

std::string openapi_json(const std::string& server_url) {
    json doc;
    doc["openapi"] = "3.1.0";
    doc["components"]["schemas"] = embedded_components();
    doc["info"] = {{"title", "sowsim batch service"},
                   {"version", "1"},
                   {"description", "Seed-metering simulation jobs, sweeps, results and traces. "
                                   "Errors are application/problem+json (error.schema.json)."}};
    if (!server_url.empty())
        doc["servers"] = json::array({{{"url", server_url}}});
    doc["components"]["securitySchemes"] = {
        {"clientToken",
         {{"type", "http"},
          {"scheme", "bearer"},
          {"description", "client= line of the token file"}}},
        {"workerToken",
         {{"type", "http"},
          {"scheme", "bearer"},
          {"description", "worker= line of the token file"}}},
        {"readToken",
         {{"type", "http"},
          {"scheme", "bearer"},
          {"description", "a token with the read scope (the client token "
                          "has it); not needed when the server runs with "
                          "--public-read"}}},
        {"adminToken",
         {{"type", "http"},
          {"scheme", "bearer"},
          {"description", "a token with the admin scope (sowsim-server "
                          "token create --scopes admin)"}}}};
    doc["components"]["responses"]["Problem"] = {
        {"description", problem_codes_description()},
        {"x-problem-codes", problem_codes_json()},
        {"content", {{"application/problem+json", {{"schema", {{"$ref", schema_ref("error")}}}}}}}};
    json paths = json::object();
    for (const Route& r : route_table()) {
        json op;
        op["operationId"] = operation_id(r);
        op["summary"] = r.summary;
        json params = json::array();
        for (const auto& name : path_parameters(r.path))
            params.push_back({{"name", name},
                              {"in", "path"},
                              {"required", true},
                              {"schema", {{"type", "string"}}}});
        std::stringstream qs(r.query);
        std::string q;
        while (std::getline(qs, q, ','))
            if (!q.empty())
                params.push_back({{"name", q},
                                  {"in", "query"},
                                  {"required", false},
                                  {"schema", {{"type", "string"}}}});
        if (r.success == Success::created_or_replayed)
            params.push_back({{"name", "Idempotency-Key"},
                              {"in", "header"},
                              {"required", false},
                              {"schema", {{"type", "string"}}}});
        if (!params.empty())
            op["parameters"] = params;
        op["security"] = json::array(); // open: /healthz, /readyz, /metrics, the API description
        if (r.auth == Auth::client)
            op["security"] = json::array({{{"clientToken", json::array()}}});
        if (r.auth == Auth::worker)
            op["security"] = json::array({{{"workerToken", json::array()}}});
        if (r.auth == Auth::admin)
            op["security"] = json::array({{{"adminToken", json::array()}}});
        if (needs_read_scope(r))
            op["security"] = json::array({{{"readToken", json::array()}}});
        if (r.body == BodyKind::json_doc) {
            json schema = *r.request_schema ? json{{"$ref", schema_ref(r.request_schema)}}
                                            : json{{"type", "object"}};
            op["requestBody"] = {{"required", true},
                                 {"content", {{"application/json", {{"schema", schema}}}}}};
        } else if (r.body == BodyKind::multipart) {
            // Parts that are documents or files get their own media type; the rest are text.
            json encoding = json::object();
            const json form = json::parse(schema::embedded_schema_text(schema::SchemaId::service));
            const std::string name = r.request_schema;
            const std::string def = name.substr(name.find('/') + 1);
            if (form["$defs"].contains(def))
                for (const auto& [part, spec] : form["$defs"][def]["properties"].items()) {
                    if (spec.contains("$ref"))
                        encoding[part] = {{"contentType", "application/json"}};
                    else if (spec.contains("contentMediaType"))
                        encoding[part] = {{"contentType", spec["contentMediaType"]}};
                }
            json media = {{"schema", *r.request_schema
                                         ? json{{"$ref", schema_ref(r.request_schema)}}
                                         : json{{"type", "object"}}}};
            if (!encoding.empty())
                media["encoding"] = encoding;
            op["requestBody"] = {{"required", true}, {"content", {{"multipart/form-data", media}}}};
        }
        json ok_content;
        if (*r.response_schema)
            ok_content[r.produces] = {{"schema", {{"$ref", schema_ref(r.response_schema)}}}};
        else
            ok_content[r.produces] = json::object();
        for (const auto& [status, why] : success_statuses(r)) {
            json answer = {{"description", why}};
            if (status != 204)
                answer["content"] = ok_content;
            op["responses"][std::to_string(status)] = std::move(answer);
        }
        for (const auto& [status, why] : client_errors(r))
            op["responses"][std::to_string(status)] = {{"$ref", "#/components/responses/Problem"},
                                                       {"description", why}};
        op["responses"]["default"] = {{"$ref", "#/components/responses/Problem"}};
        std::string method = r.method;
        std::transform(method.begin(), method.end(), method.begin(),
                       [](unsigned char c) { return std::tolower(c); });
        paths[openapi_path(r.path)][method] = std::move(op);
    }
    doc["paths"] = std::move(paths);
    return doc.dump(2);
}

} // namespace sowsim::api
