// sowsim::db internal — a thin RAII layer over the SQLite C API.
//
// Only the store (db::Store) uses this header. A Connection owns one sqlite3 handle and a cache of
// prepared statements keyed by their SQL text, so each statement is compiled once per connection.
// A Statement is a checked-out handle: while it lives, its cache entry is marked in use and the
// cache never finalizes it (eviction skips entries in use), and a second prepare of the same text
// gets its own one-off statement instead of sharing a half-stepped one. Releasing the handle
// resets the statement and returns it to the cache (a one-off is finalized). A Statement must not
// outlive its Connection. Failures come back as sowsim::Error (code io_error, or conflict for
// SQLITE_BUSY / constraint violations).
#pragma once

#include "sowsim/common/result.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <string>
#include <string_view>
#include <memory>
#include <unordered_map>
#include <variant>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace sowsim::db::sql {

// A value bound to or read from a column when the statement's shape is built at run time
// (filters from query parameters): NULL, integer, real or text.
using Value = std::variant<std::monostate, std::int64_t, double, std::string>;

// One cached prepared statement and whether a Statement handle currently holds it.
struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
};

class Statement {
public:
    // entry: the cache slot this handle checked out (returned on release); nullptr: a one-off
    // statement this handle owns and finalizes.
    Statement(sqlite3_stmt* stmt, CachedStatement* entry) : stmt_(stmt), entry_(entry) {}
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    Statement& operator=(Statement&&) = delete;
    Statement(Statement&& other) noexcept
        : stmt_(other.stmt_), entry_(other.entry_), failed_(other.failed_),
          last_rc_(other.last_rc_) {
        other.stmt_ = nullptr;
        other.entry_ = nullptr;
    }
    ~Statement();

    // Binding is 1-based like SQLite's own numbering.
    Statement& bind(int index, std::int64_t value);
    Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
    Statement& bind(int index, double value);
    Statement& bind(int index, std::string_view value);
    Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
    Statement& bind(int index, const std::string& value) {
        return bind(index, std::string_view(value));
    }
    Statement& bind(int index, const std::optional<std::string>& value);
    Statement& bind(int index, const std::optional<std::int64_t>& value);
    Statement& bind(int index, const std::optional<double>& value);
    Statement& bind(int index, std::nullptr_t) { return bind_null(index); }
    Statement& bind(int index, const Value& value);
    Statement& bind_null(int index);
    // Binds the arguments to parameters 1, 2, ... in order; a std::vector<Value> argument
    // binds each of its elements in turn (the arguments of a filter built at run time).
    template <class... Args> Statement& bind_all(const Args&... args) {
        [[maybe_unused]] int index = 1; // unused when there is nothing to bind
        (bind_next(index, args), ...);
        return *this;
    }

    // true: a row is available; false: done. Errors are reported through ok()/error().
    bool step();
    Result<void> run(); // step to completion, expecting no rows
    bool failed() const { return failed_; }
    Error error() const;

    bool is_null(int column) const;
    bool is_integer(int column) const;
    bool is_text(int column) const;
    std::int64_t int64(int column) const;
    double real(int column) const;
    std::string text(int column) const;
    std::optional<std::string> opt_text(int column) const;
    std::optional<std::int64_t> opt_int64(int column) const;
    std::optional<double> opt_real(int column) const;

private:
    template <class T> void bind_next(int& index, const T& value) { bind(index++, value); }
    void bind_next(int& index, const std::vector<Value>& values) {
        for (const Value& v : values)
            bind(index++, v);
    }

    sqlite3_stmt* stmt_;
    CachedStatement* entry_;
    bool failed_ = false;
    int last_rc_ = 0;
};

class Connection {
public:
    static Result<Connection> open(const std::string& path, bool read_only);
    Connection(Connection&& other) noexcept;
    Connection& operator=(Connection&&) = delete;
    Connection(const Connection&) = delete;
    ~Connection();

    // Prepared once per connection and SQL text; the returned Statement is checked out of the
    // cache until it is destroyed (then reset and returned).
    Result<Statement> prepare(std::string_view sql_text);
    // Filters assembled from query parameters have many shapes: past this many cached texts the
    // statements not in use are finalized (never one a caller holds).
    static constexpr std::size_t kDefaultCacheCapacity = 512;
    void set_cache_capacity(std::size_t capacity) { cache_capacity_ = capacity; }
    std::size_t cached_statements() const { return cache_.size(); }
    Result<void> exec(const std::string& sql_text); // for DDL and pragmas, never with user data

    // The one prepare / bind / step block of the store. Each prepares (cached) the text, binds
    // args to ?1, ?2, ... in order and steps; a failure at any stage comes back as the Error.
    //   run:   a statement that returns no rows (INSERT, UPDATE, DELETE).
    //   each:  row(stmt) for every row.
    //   first: row(stmt) of the first row, or nullopt when there is none; the statement is
    //          still stepped to its end (an UPDATE ... RETURNING has done all its work by then).
    template <class... Args> Result<void> run(std::string_view sql_text, const Args&... args) {
        auto st = prepare(sql_text);
        if (!st)
            return st.take_error();
        st->bind_all(args...);
        return st->run();
    }
    template <class Row, class... Args>
    Result<void> each(std::string_view sql_text, Row&& row, const Args&... args) {
        auto st = prepare(sql_text);
        if (!st)
            return st.take_error();
        st->bind_all(args...);
        while (st->step())
            row(static_cast<const Statement&>(*st));
        if (st->failed())
            return st->error();
        return {};
    }
    template <class Row, class... Args>
    auto first(std::string_view sql_text, Row&& row, const Args&... args)
        -> Result<std::optional<std::invoke_result_t<Row&, const Statement&>>> {
        using T = std::invoke_result_t<Row&, const Statement&>;
        auto st = prepare(sql_text);
        if (!st)
            return st.take_error();
        st->bind_all(args...);
        std::optional<T> out;
        if (st->step()) {
            out.emplace(row(static_cast<const Statement&>(*st)));
            while (st->step()) {
            }
        }
        if (st->failed())
            return st->error();
        return out;
    }
    std::int64_t last_insert_rowid() const;
    int changes() const;
    // false in autocommit mode: no BEGIN is open, or SQLite rolled it back after an error.
    bool in_transaction() const;
    sqlite3* handle() const { return db_; }

private:
    explicit Connection(sqlite3* db) : db_(db) {}
    sqlite3* db_ = nullptr;
    // unique_ptr: a held Statement points at its entry, which must not move when the map rehashes.
    std::unordered_map<std::string, std::unique_ptr<CachedStatement>> cache_;
    std::size_t cache_capacity_ = kDefaultCacheCapacity;
};

Error sqlite_error(sqlite3* db, int rc, std::string_view what);

} // namespace sowsim::db::sql
