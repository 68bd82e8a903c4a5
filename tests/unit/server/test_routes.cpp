// The route table and the OpenAPI document generated from it (the problem table:
// test_problems.cpp).
#include "api/problem.hpp"
#include "api/routes.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>

using namespace sowsim;

TEST(RouteTable, OpenApiListsExactlyTheTableRoutes) {
    const auto doc = nlohmann::json::parse(api::openapi_json("http://127.0.0.1:1"));
    EXPECT_EQ(doc["openapi"], "3.1.0");
    std::set<std::pair<std::string, std::string>> from_doc, from_table;
    for (auto p = doc["paths"].begin(); p != doc["paths"].end(); ++p)
        for (auto m = p->begin(); m != p->end(); ++m)
            from_doc.insert({m.key(), p.key()});
    for (const auto& r : api::route_table()) {
        std::string method = r.method;
        for (auto& c : method)
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        EXPECT_TRUE(from_table.insert({method, api::openapi_path(r.path)}).second)
            << "duplicate route " << r.method << " " << r.path;
    }
    EXPECT_EQ(from_doc, from_table);
    EXPECT_GE(from_table.size(), 20u);
}

// Every operation declares its security (an empty list for the open ones), as the route's auth
// and the read scope of /v1 data say.
TEST(RouteTable, OpenApiDeclaresEveryOperationsSecurity) {
    const auto doc = nlohmann::json::parse(api::openapi_json("http://127.0.0.1:1"));
    auto scheme_of = [&](const char* method, const char* path) -> std::string {
        const auto& sec = doc["paths"][path][method].at("security");
        return sec.empty() ? "" : sec[0].begin().key();
    };
    for (auto p = doc["paths"].begin(); p != doc["paths"].end(); ++p)
        for (auto m = p->begin(); m != p->end(); ++m)
            EXPECT_TRUE(m->contains("security")) << m.key() << " " << p.key();
    EXPECT_EQ(scheme_of("get", "/v1/jobs"), "readToken");
    EXPECT_EQ(scheme_of("get", "/v1/jobs/{id}/trace"), "readToken");
    EXPECT_EQ(scheme_of("post", "/v1/jobs"), "clientToken");
    EXPECT_EQ(scheme_of("post", "/v1/tokens"), "adminToken");
    EXPECT_EQ(scheme_of("post", "/v1/workers/lease"), "workerToken");
    EXPECT_EQ(scheme_of("get", "/healthz"), "");
    EXPECT_EQ(scheme_of("get", "/v1/openapi.json"), "");
    EXPECT_TRUE(doc["components"]["securitySchemes"].contains("readToken"));
    EXPECT_TRUE(doc["components"]["securitySchemes"].contains("adminToken"));
}

// The document resolves on its own (a linter or generator reading the file has no server): every
// $ref is a pointer into the document that lands on an object.
TEST(RouteTable, OpenApiReferencesResolveInsideTheDocument) {
    const auto doc = nlohmann::json::parse(api::openapi_json("http://127.0.0.1:1"));
    int refs = 0;
    std::function<void(const nlohmann::json&, const std::string&)> walk =
        [&](const nlohmann::json& node, const std::string& where) {
            if (node.is_object()) {
                for (auto it = node.begin(); it != node.end(); ++it) {
                    const bool mapping = it.key() == "mapping" && where.ends_with("discriminator");
                    if (mapping) {
                        for (const auto& target : *it) {
                            ++refs;
                            const nlohmann::json::json_pointer pointer(
                                target.get<std::string>().substr(1));
                            EXPECT_TRUE(doc.contains(pointer)) << where << ": " << target;
                        }
                    } else if (it.key() == "$ref" && it->is_string()) {
                        ++refs;
                        const std::string ref = it->get<std::string>();
                        ASSERT_EQ(ref.rfind("#/", 0), 0u) << where << ": " << ref;
                        const nlohmann::json::json_pointer pointer(ref.substr(1));
                        ASSERT_TRUE(doc.contains(pointer)) << where << ": " << ref;
                        EXPECT_TRUE(doc.at(pointer).is_object()) << where << ": " << ref;
                    } else {
                        walk(*it, where + "/" + it.key());
                    }
                }
            } else if (node.is_array()) {
                for (const auto& item : node)
                    walk(item, where + "/[]");
            }
        };
    walk(doc, "");
    EXPECT_GT(refs, 50); // the scene's $defs alone give dozens
    for (const char* name : {"job", "scene", "result", "error", "sweep", "trade_study",
                             "service.job_list", "calibration"})
        EXPECT_TRUE(doc["components"]["schemas"].contains(name)) << name;
    // A route with a JSON body declares the 4XX answers the HTTP layer gives before its handler.
    const auto& post_jobs = doc["paths"]["/v1/jobs"]["post"]["responses"];
    for (const char* status : {"400", "401", "403", "413", "415", "422"})
        EXPECT_TRUE(post_jobs.contains(status)) << status;
    EXPECT_FALSE(doc["paths"]["/healthz"]["get"]["responses"].contains("401"));
}

// One source of truth for the wire: every JSON body and every JSON answer (worker protocol
// included) names its schema, so the OpenAPI document renders it and the integration tests
// validate each answer against it. The API description itself is the one exception.
TEST(RouteTable, EveryJsonBodyAndAnswerNamesItsSchema) {
    for (const auto& r : api::route_table()) {
        const std::string what = std::string(r.method) + " " + r.path;
        if (r.body != api::BodyKind::none) {
            EXPECT_NE(std::string(r.request_schema), "") << what << " takes a body";
        }
        if (std::string(r.produces) == "application/json" && what != "GET /v1/openapi.json" &&
            r.success != api::Success::no_content) {
            EXPECT_NE(std::string(r.response_schema), "") << what << " answers JSON";
        }
    }
}

TEST(RouteTable, EveryNamedSchemaExists) {
    const std::filesystem::path dir = std::filesystem::path(SOWSIM_SERVER_SOURCE_DIR) / "schemas";
    int named = 0;
    for (const auto& r : api::route_table()) {
        for (const char* name : {r.request_schema, r.response_schema}) {
            if (!*name)
                continue;
            ++named;
            const std::string text = name;
            const std::string file = text.substr(0, text.find('/'));
            const std::filesystem::path path = dir / (file + ".schema.json");
            ASSERT_TRUE(std::filesystem::exists(path))
                << r.method << " " << r.path << " names " << name;
            if (file != text) {
                std::ifstream in(path);
                const auto schema = nlohmann::json::parse(in);
                EXPECT_TRUE(schema["$defs"].contains(text.substr(file.size() + 1)))
                    << r.method << " " << r.path << " names " << name;
            }
        }
    }
    EXPECT_GE(named, 40); // every JSON body and answer of the service and worker protocol
    EXPECT_TRUE(std::filesystem::exists(dir / "error.schema.json")); // every error response
}

TEST(RouteTable, PathTemplatesCompileAndMatch) {
    EXPECT_EQ(api::path_regex("/v1/jobs/{id}"), "/v1/jobs/([^/]+)");
    EXPECT_EQ(api::openapi_path("/static/{path:.+}"), "/static/{path}");
    EXPECT_EQ(api::path_parameters("/v1/jobs/{id}/trace/{x}"),
              (std::vector<std::string>{"id", "x"}));
    const std::regex job(api::path_regex("/v1/jobs/{id}"));
    EXPECT_TRUE(std::regex_match("/v1/jobs/j_abc", job));
    EXPECT_FALSE(std::regex_match("/v1/jobs/j_abc/result", job));
    const std::regex schema(api::path_regex("/v1/schemas/{name:[a-z_]+\\.schema\\.json}"));
    EXPECT_TRUE(std::regex_match("/v1/schemas/job.schema.json", schema));
    EXPECT_FALSE(std::regex_match("/v1/schemas/..%2fx", schema));
    for (const auto& r : api::route_table()) {
        EXPECT_NO_THROW(std::regex(api::path_regex(r.path))) << r.path;
        EXPECT_TRUE(r.handler) << r.path;
        EXPECT_GT(std::string(r.summary).size(), 5u) << r.path;
    }
}

TEST(RouteTable, WritesNeedTokensAndWorkerRoutesTheWorkerToken) {
    for (const auto& r : api::route_table()) {
        const std::string path = r.path;
        if (path.rfind("/v1/workers/", 0) == 0)
            EXPECT_EQ(r.auth, api::Auth::worker) << path;
        else if (path.rfind("/v1/tokens", 0) == 0)
            EXPECT_EQ(r.auth, api::Auth::admin) << r.method << " " << path;
        else if (std::string(r.method) != "GET")
            EXPECT_EQ(r.auth, api::Auth::client) << r.method << " " << path;
        else
            EXPECT_EQ(r.auth, api::Auth::none) << path;
    }
}
