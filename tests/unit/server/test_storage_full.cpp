// A full disk is storage_full (HTTP 507), not a generic storage error (500): SQLite's
// SQLITE_FULL maps to it with the database path in the message, and the refused statement left
// the rows before it intact. PRAGMA max_page_count makes SQLite answer SQLITE_FULL exactly as a
// full filesystem does, without needing root and a small mount (tests/integration/disk_full_test.py
// does that end to end).
#include "api/problem.hpp"
#include "db/sqlite.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>
#include <string>

using namespace sowsim;

TEST(StorageFull, SqliteFullIsStorageFullNamingTheDatabaseAndKeepsEarlierRows) {
    test::TempDir dir;
    const std::string path = (dir.path / "full.db").string();
    auto conn = db::sql::Connection::open(path, false);
    ASSERT_TRUE(conn) << conn.error().message;
    ASSERT_TRUE(conn->exec("CREATE TABLE t(x BLOB)"));
    // A few pages past what the schema takes: room for some rows, then full.
    ASSERT_TRUE(conn->exec("PRAGMA max_page_count = 40"));
    const std::string row(20'000, 'x');
    int stored = 0;
    std::optional<Error> refusal;
    for (int i = 0; i < 100 && !refusal; ++i) {
        auto r = conn->run("INSERT INTO t VALUES (?1)", std::string_view(row));
        if (r)
            ++stored;
        else
            refusal = r.error();
    }
    ASSERT_TRUE(refusal.has_value()) << "100 rows of 20 kB fit in 40 pages";
    EXPECT_GT(stored, 0);
    EXPECT_EQ(refusal->code, ErrorCode::storage_full) << refusal->message;
    EXPECT_NE(refusal->message.find("no space left on the disk holding"), std::string::npos)
        << refusal->message;
    EXPECT_NE(refusal->message.find("full.db"), std::string::npos) << refusal->message;

    const api::ProblemKind& kind = api::problem_kind(api::problem_code(refusal->code));
    EXPECT_EQ(kind.status, 507);
    EXPECT_STREQ(kind.name, "storage_full");

    auto count = conn->first("SELECT count(*) FROM t",
                             [](const db::sql::Statement& s) { return s.int64(0); });
    ASSERT_TRUE(count) << count.error().message;
    ASSERT_TRUE(count->has_value());
    EXPECT_EQ(**count, stored);
}

TEST(StorageFull, OtherSqliteFailuresStayIoError) {
    // SQLITE_CANTOPEN: a directory where the database file should be.
    test::TempDir dir;
    auto conn = db::sql::Connection::open(dir.path.string(), false);
    ASSERT_FALSE(conn);
    EXPECT_EQ(conn.error().code, ErrorCode::io_error) << conn.error().message;
}

TEST(StorageFull, ErrorSchemaNamesEveryErrorCode) {
    std::ifstream in(std::string(SOWSIM_SERVER_SOURCE_DIR) + "/schemas/error.schema.json");
    ASSERT_TRUE(in) << "schemas/error.schema.json";
    std::stringstream text;
    text << in.rdbuf();
    const auto schema = nlohmann::json::parse(text.str());
    const std::string description = schema["properties"]["type"]["description"];
    for (int c = 0; c < error_code_count; ++c) {
        const std::string name = to_string(static_cast<ErrorCode>(c));
        // The list reads "(invalid_json, ..., internal)": each name ends in ',' or ')'.
        const bool listed = description.find(" " + name + ",") != std::string::npos ||
                            description.find(" " + name + ")") != std::string::npos ||
                            description.find("(" + name + ",") != std::string::npos;
        EXPECT_TRUE(listed) << "/properties/type/description does not list " << name;
    }
}
