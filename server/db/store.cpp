// Opening the store, enum names, observability queries and the long-poll signal.
#include "db/store_impl.hpp"

#include <chrono>
#include <cstring>

namespace sowsim::db {

Millis system_clock_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

const char* to_string(JobState state) {
    switch (state) {
    case JobState::queued:
        return "queued";
    case JobState::leased:
        return "leased";
    case JobState::running:
        return "running";
    case JobState::succeeded:
        return "succeeded";
    case JobState::failed:
        return "failed";
    case JobState::cancelled:
        return "cancelled";
    }
    return "queued";
}

std::optional<JobState> parse_job_state(std::string_view text) {
    for (JobState s : kAllJobStates)
        if (text == to_string(s))
            return s;
    return std::nullopt;
}

bool is_terminal(JobState state) {
    return state == JobState::succeeded || state == JobState::failed ||
           state == JobState::cancelled;
}

const char* to_string(HeartbeatAction action) {
    switch (action) {
    case HeartbeatAction::continue_running:
        return "continue";
    case HeartbeatAction::cancel:
        return "cancel";
    case HeartbeatAction::lost:
        return "lost";
    }
    return "lost";
}

std::optional<CompareOp> parse_compare_op(std::string_view text) {
    if (text == "eq")
        return CompareOp::eq;
    if (text == "ne")
        return CompareOp::ne;
    if (text == "lt")
        return CompareOp::lt;
    if (text == "lte")
        return CompareOp::lte;
    if (text == "gt")
        return CompareOp::gt;
    if (text == "gte")
        return CompareOp::gte;
    return std::nullopt;
}

const char* sql_operator(CompareOp op) {
    switch (op) {
    case CompareOp::eq:
        return "=";
    case CompareOp::ne:
        return "<>";
    case CompareOp::lt:
        return "<";
    case CompareOp::lte:
        return "<=";
    case CompareOp::gt:
        return ">";
    case CompareOp::gte:
        return ">=";
    }
    return "=";
}

Result<std::unique_ptr<Store>> Store::open(const std::string& path, StoreOptions options) {
    auto writer = sql::Connection::open(path, false);
    if (!writer)
        return writer.take_error();
    // WAL lets the readers run beside the one writer; NORMAL skips the fsync per commit (see the
    // header for what that means for durability).
    {
        auto mode = writer->prepare("PRAGMA journal_mode = WAL");
        if (!mode)
            return mode.take_error();
        if (!mode->step() || mode->text(0) != "wal")
            return Error{ErrorCode::io_error, "cannot switch " + path + " to WAL mode", {}};
    }
    if (auto r = writer->exec(options.synchronous_full ? "PRAGMA synchronous = FULL"
                                                       : "PRAGMA synchronous = NORMAL");
        !r)
        return r.take_error();
    if (auto r = writer->exec("PRAGMA temp_store = MEMORY"); !r)
        return r.take_error();
    auto version = migrate(*writer, options.clock());
    if (!version)
        return version.take_error();

    std::vector<sql::Connection> readers;
    const int n = options.read_connections < 1 ? 1 : options.read_connections;
    for (int i = 0; i < n; ++i) {
        auto reader = sql::Connection::open(path, true);
        if (!reader)
            return reader.take_error();
        readers.push_back(std::move(*reader));
    }
    auto impl = std::make_unique<Impl>(std::move(*writer), std::move(readers));
    if (auto r = impl->start_wal_checkpointer(path, options.synchronous_full); !r)
        return r.take_error();
    std::unique_ptr<Store> store(new Store(std::move(options), std::move(impl)));
    store->schema_version_ = *version;
    return store;
}

Store::Store(StoreOptions options, std::unique_ptr<Impl> impl)
    : options_(std::move(options)), impl_(std::move(impl)) {}

Store::~Store() {
    wake_all();
    impl_->stop_wal_checkpointer();
    (void)checkpoint();
}

Result<std::vector<std::pair<JobState, std::int64_t>>> Store::count_by_state() {
    return impl_->read([&](sql::Connection& c) {
        return count_states(c, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
    });
}

Result<void> Store::ping() {
    return impl_->read([&](sql::Connection& c) -> Result<void> {
        auto one = c.first("SELECT 1", [](const sql::Statement& st) { return st.int64(0); });
        if (!one)
            return one.take_error();
        return {};
    });
}

Result<void> Store::checkpoint() {
    return impl_->with_writer([](sql::Connection& c) -> Result<void> {
        return c.exec("PRAGMA wal_checkpoint(TRUNCATE)");
    });
}

void Store::bump_queue() {
    {
        std::lock_guard lock(queue_mu_);
        queue_generation_.fetch_add(1);
    }
    queue_cv_.notify_all();
}

void Store::wait_for_queue_change(std::uint64_t seen, Millis timeout_ms) {
    std::unique_lock lock(queue_mu_);
    queue_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                       [&] { return queue_generation_.load() != seen; });
}

void Store::wake_all() {
    bump_queue();
}

} // namespace sowsim::db
