#include "db/sqlite.hpp"

#include <sqlite3.h>

namespace sowsim::db::sql {

Error sqlite_error(sqlite3* db, int rc, std::string_view what) {
    std::string message(what);
    message += ": ";
    message += db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    const int primary = rc & 0xff;
    // SQLite says "database or disk is full" without saying which disk; an operator needs the
    // path to know what to free.
    if (primary == SQLITE_FULL) {
        const char* file = db ? sqlite3_db_filename(db, "main") : nullptr;
        message += std::string(" (no space left on the disk holding ") +
                   (file && *file ? file : "the database") + ")";
    }
    // A full disk is its own code (HTTP 507): the client can retry once space is freed, and
    // nothing of the refused transaction was kept.
    const ErrorCode code =
        (primary == SQLITE_BUSY || primary == SQLITE_LOCKED || primary == SQLITE_CONSTRAINT)
            ? ErrorCode::conflict
        : primary == SQLITE_FULL ? ErrorCode::storage_full
                                 : ErrorCode::io_error;
    return Error{code, std::move(message), {}};
}

Statement::~Statement() {
    if (!stmt_)
        return;
    if (!entry_) {
        sqlite3_finalize(stmt_);
        return;
    }
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    entry_->in_use = false;
}

Statement& Statement::bind(int index, std::int64_t value) {
    sqlite3_bind_int64(stmt_, index, value);
    return *this;
}
Statement& Statement::bind(int index, double value) {
    sqlite3_bind_double(stmt_, index, value);
    return *this;
}
Statement& Statement::bind(int index, std::string_view value) {
    sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    return *this;
}
Statement& Statement::bind(int index, const std::optional<std::string>& value) {
    return value ? bind(index, std::string_view(*value)) : bind_null(index);
}
Statement& Statement::bind(int index, const std::optional<std::int64_t>& value) {
    return value ? bind(index, *value) : bind_null(index);
}
Statement& Statement::bind(int index, const std::optional<double>& value) {
    return value ? bind(index, *value) : bind_null(index);
}
Statement& Statement::bind(int index, const Value& value) {
    if (const auto* i = std::get_if<std::int64_t>(&value))
        return bind(index, *i);
    if (const auto* d = std::get_if<double>(&value))
        return bind(index, *d);
    if (const auto* t = std::get_if<std::string>(&value))
        return bind(index, std::string_view(*t));
    return bind_null(index);
}
Statement& Statement::bind_null(int index) {
    sqlite3_bind_null(stmt_, index);
    return *this;
}

bool Statement::step() {
    last_rc_ = sqlite3_step(stmt_);
    if (last_rc_ == SQLITE_ROW)
        return true;
    if (last_rc_ != SQLITE_DONE)
        failed_ = true;
    return false;
}

Result<void> Statement::run() {
    while (step()) {
    }
    if (failed_)
        return error();
    return {};
}

Error Statement::error() const {
    return sqlite_error(sqlite3_db_handle(stmt_), last_rc_, "statement failed");
}

bool Statement::is_null(int column) const {
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
bool Statement::is_integer(int column) const {
    return sqlite3_column_type(stmt_, column) == SQLITE_INTEGER;
}
bool Statement::is_text(int column) const {
    return sqlite3_column_type(stmt_, column) == SQLITE_TEXT;
}
std::int64_t Statement::int64(int column) const {
    return sqlite3_column_int64(stmt_, column);
}
double Statement::real(int column) const {
    return sqlite3_column_double(stmt_, column);
}
std::string Statement::text(int column) const {
    const auto* p = sqlite3_column_text(stmt_, column);
    const int n = sqlite3_column_bytes(stmt_, column);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(n))
             : std::string();
}
std::optional<std::string> Statement::opt_text(int column) const {
    if (is_null(column))
        return std::nullopt;
    return text(column);
}
std::optional<std::int64_t> Statement::opt_int64(int column) const {
    if (is_null(column))
        return std::nullopt;
    return int64(column);
}
std::optional<double> Statement::opt_real(int column) const {
    if (is_null(column))
        return std::nullopt;
    return real(column);
}

Result<Connection> Connection::open(const std::string& path, bool read_only) {
    sqlite3* db = nullptr;
    const int flags =
        (read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) |
        SQLITE_OPEN_NOMUTEX;
    const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
    if (rc != SQLITE_OK) {
        Error e = sqlite_error(db, rc, "cannot open database " + path);
        sqlite3_close(db);
        return e;
    }
    sqlite3_extended_result_codes(db, 1);
    Connection conn(db);
    // Writers wait for each other instead of failing at once; 5 s is far above any transaction.
    sqlite3_busy_timeout(db, 5000);
    if (auto r = conn.exec("PRAGMA foreign_keys = ON"); !r)
        return r.take_error();
    return conn;
}

Connection::Connection(Connection&& other) noexcept
    : db_(other.db_), cache_(std::move(other.cache_)), cache_capacity_(other.cache_capacity_) {
    other.db_ = nullptr;
    other.cache_.clear();
}

Connection::~Connection() {
    for (auto& [text, entry] : cache_)
        sqlite3_finalize(entry->stmt);
    if (db_)
        sqlite3_close_v2(db_);
}

Result<Statement> Connection::prepare(std::string_view sql_text) {
    std::string key(sql_text);
    auto it = cache_.find(key);
    if (it != cache_.end() && !it->second->in_use) {
        it->second->in_use = true;
        return Statement(it->second->stmt, it->second.get());
    }
    const bool cache_it = it == cache_.end();
    if (cache_it && cache_.size() >= cache_capacity_) {
        // Only statements nobody holds may go: a held one is mid-step in some caller's frame.
        for (auto e = cache_.begin(); e != cache_.end();) {
            if (e->second->in_use) {
                ++e;
                continue;
            }
            sqlite3_finalize(e->second->stmt);
            e = cache_.erase(e);
        }
    }
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, key.c_str(), static_cast<int>(key.size()),
                                      cache_it ? SQLITE_PREPARE_PERSISTENT : 0, &stmt, nullptr);
    if (rc != SQLITE_OK)
        return sqlite_error(db_, rc, "cannot prepare statement");
    // The same text already checked out (a nested use) or every slot held: a one-off handle.
    if (!cache_it || cache_.size() >= cache_capacity_)
        return Statement(stmt, nullptr);
    auto entry = std::make_unique<CachedStatement>();
    entry->stmt = stmt;
    entry->in_use = true;
    CachedStatement* raw = entry.get();
    cache_.emplace(std::move(key), std::move(entry));
    return Statement(stmt, raw);
}

Result<void> Connection::exec(const std::string& sql_text) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db_, sql_text.c_str(), nullptr, nullptr, &message);
    if (rc != SQLITE_OK) {
        // sqlite3_exec's message is the connection's error message, which sqlite_error reads
        // together with the database file a full disk must name.
        sqlite3_free(message);
        return sqlite_error(db_, rc, "exec failed");
    }
    return {};
}

std::int64_t Connection::last_insert_rowid() const {
    return sqlite3_last_insert_rowid(db_);
}
int Connection::changes() const {
    return sqlite3_changes(db_);
}
bool Connection::in_transaction() const {
    return sqlite3_get_autocommit(db_) == 0;
}

} // namespace sowsim::db::sql
