// The problem table (api/problem.hpp): every ErrorCode has its row, the rows are well formed, the
// OpenAPI document lists them all, and no handler names a code as free text any more (the old
// Problem::of("bad_requst", ...) compiled and became a 500 at run time).
#include "api/context.hpp"
#include "api/problem.hpp"
#include "api/routes.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

using namespace sowsim;

TEST(ProblemTable, EveryErrorCodeHasTheRowOfItsName) {
    ASSERT_GT(error_code_count, 0);
    for (int c = 0; c < error_code_count; ++c) {
        const auto code = static_cast<ErrorCode>(c);
        const api::ProblemKind& kind = api::problem_kind(api::problem_code(code));
        EXPECT_STREQ(kind.name, to_string(code));
    }
}

TEST(ProblemTable, RowsAreInEnumOrderUniqueAndErrorStatuses) {
    std::set<std::string> names;
    std::size_t index = 0;
    for (const api::ProblemKind& k : api::problem_kinds()) {
        EXPECT_EQ(static_cast<std::size_t>(k.code), index++) << k.name;
        EXPECT_TRUE(names.insert(k.name).second) << k.name;
        EXPECT_TRUE(std::regex_match(k.name, std::regex("[a-z_]+"))) << k.name;
        EXPECT_GE(k.status, 400) << k.name;
        EXPECT_LT(k.status, 600) << k.name;
        EXPECT_GT(std::string(k.title).size(), 3u) << k.name;
        ASSERT_TRUE(api::problem_code_named(k.name).has_value()) << k.name;
        EXPECT_EQ(*api::problem_code_named(k.name), k.code);
    }
    EXPECT_FALSE(api::problem_code_named("bad_requst").has_value());
    EXPECT_EQ(api::problem_kind(api::ProblemCode::not_found).status, 404);
    EXPECT_EQ(api::problem_kind(api::ProblemCode::invalid_json).status, 400);
    EXPECT_EQ(api::problem_kind(api::ProblemCode::schema_violation).status, 422);
    EXPECT_EQ(api::problem_kind(api::ProblemCode::payload_too_large).status, 413);
    EXPECT_EQ(api::Problem::of(api::ProblemCode::lease_expired, "x").status(), 409);
}

TEST(ProblemTable, ProblemJsonHasTheContractShape) {
    Error e = Error::at(ErrorCode::invalid_value, "/scene/operating/planter_speed_kmh",
                        "must be positive");
    const auto j = nlohmann::json::parse(api::Problem::from(e).to_json());
    EXPECT_EQ(j["type"], "urn:sowsim:problem:invalid_value");
    EXPECT_EQ(j["status"], 422);
    EXPECT_EQ(j["title"], "Invalid value");
    EXPECT_EQ(j["detail"], "must be positive");
    ASSERT_EQ(j["errors"].size(), 1u);
    EXPECT_EQ(j["errors"][0]["path"], "/scene/operating/planter_speed_kmh");
    const auto h = nlohmann::json::parse(
        api::Problem::at(api::ProblemCode::unsupported_media_type, "/header/Content-Type", "json")
            .to_json());
    EXPECT_EQ(h["type"], "urn:sowsim:problem:unsupported_media_type");
    EXPECT_EQ(h["status"], 415);
}

TEST(ProblemTable, OpenApiListsEveryRow) {
    const auto doc = nlohmann::json::parse(api::openapi_json("http://127.0.0.1:1"));
    const auto& listed = doc["components"]["responses"]["Problem"]["x-problem-codes"];
    ASSERT_EQ(listed.size(), api::problem_kinds().size());
    std::size_t i = 0;
    for (const api::ProblemKind& k : api::problem_kinds()) {
        EXPECT_EQ(listed[i]["code"], k.name);
        EXPECT_EQ(listed[i]["type"], std::string("urn:sowsim:problem:") + k.name);
        EXPECT_EQ(listed[i]["status"], k.status);
        EXPECT_EQ(listed[i]["title"], k.title);
        ++i;
    }
    const std::string text = doc["components"]["responses"]["Problem"]["description"];
    EXPECT_NE(text.find("| idempotency_conflict | 409 |"), std::string::npos) << text;
}

TEST(ProblemTable, StoredErrorsKeepAnUnknownCodeAndTitleAKnownOne) {
    const auto known = api::error_object_json(
        std::string(R"({"code":"unstable_time_step","message":"dt too large"})"));
    EXPECT_EQ(known["type"], "urn:sowsim:problem:unstable_time_step");
    EXPECT_EQ(known["title"], "Time step above the stability limit");
    const auto unknown =
        api::error_object_json(std::string(R"({"code":"newer_code","message":"m"})"));
    EXPECT_EQ(unknown["type"], "urn:sowsim:problem:newer_code");
    EXPECT_EQ(unknown["title"], "newer_code");
}

// The enum makes a misspelt code a compile error; this guards the other door, a code written as
// text where a handler builds a problem.
TEST(ProblemTable, NoHandlerNamesACodeAsText) {
    namespace fs = std::filesystem;
    const fs::path root = fs::path(SOWSIM_SERVER_SOURCE_DIR) / "server";
    const std::regex text_code(R"(Problem::(of|at)\(\s*")");
    int files = 0;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.path().extension() != ".cpp" && entry.path().extension() != ".hpp")
            continue;
        ++files;
        std::ifstream in(entry.path());
        std::stringstream text;
        text << in.rdbuf();
        const std::string body = text.str();
        EXPECT_FALSE(std::regex_search(body, text_code)) << entry.path();
    }
    EXPECT_GT(files, 20);
}
