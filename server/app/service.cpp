#include "app/service.hpp"

#include "api/job_end.hpp"
#include "api/routes.hpp"
#include "api/sweeps.hpp"
#include "app/http_server.hpp"

#include <httplib.h>

#include <unistd.h>

#include <cctype>
#include <condition_variable>
#include <fstream>
#include <filesystem>
#include <algorithm>
#include <mutex>
#include <thread>

namespace sowsim::app {

struct Service::Impl {
    Options options;
    std::unique_ptr<db::Store> store;
    std::unique_ptr<api::ApiContext> ctx;
    std::unique_ptr<HttpServer> http;
    int port = 0;
    std::thread reaper;
    std::thread scheduler;
    std::mutex mu;
    std::condition_variable cv;
    bool stopping = false;
    bool stopped = false;

    void reap_loop() {
        // Leases also lapse inside lease and heartbeat transactions, which answer no group:
        // any lapse counted since the last pass (one that failed a job past its attempts among
        // them) is followed by a settle pass.
        std::uint64_t lapses_seen = store->lease_expiries_total();
        std::unique_lock lock(mu);
        while (!stopping) {
            cv.wait_for(lock, std::chrono::milliseconds(500));
            if (stopping)
                break;
            lock.unlock();
            (void)store->reap_expired_leases();
            if (const std::uint64_t lapses = store->lease_expiries_total(); lapses != lapses_seen) {
                lapses_seen = lapses;
                api::settle_running_groups(*ctx);
            }
            lock.lock();
        }
    }

    void schedule_loop() {
        std::unique_lock lock(mu);
        while (!stopping) {
            cv.wait_for(lock, std::chrono::milliseconds(1000));
            if (stopping)
                break;
            lock.unlock();
            api::run_due_schedules(*ctx);
            lock.lock();
        }
    }
};

Result<std::unique_ptr<Service>> Service::create(const Options& options, api::Bridges bridges,
                                                 db::Clock clock) {
    namespace fs = std::filesystem;
    auto impl = std::make_unique<Impl>();
    impl->options = options;
    std::error_code ec;
    const fs::path data = options.data_dir;
    fs::create_directories(data / "traces" / ".tmp", ec);
    if (ec)
        return Error{ErrorCode::io_error,
                     "cannot create " + (data / "traces").string() + ": " + ec.message(),
                     {}};
    // Uploads that never finished (a crash mid-write) are garbage: no row points at them.
    for (const auto& entry : fs::directory_iterator(data / "traces" / ".tmp", ec))
        fs::remove(entry.path(), ec);

    auto tokens = load_or_create_tokens(options.token_file);
    if (!tokens)
        return tokens.take_error();

    db::StoreOptions so;
    so.synchronous_full = options.sync_full;
    so.retry_backoff_base_ms = options.retry_backoff_ms;
    so.clock = std::move(clock);
    so.read_connections = 6;
    auto store = db::Store::open((data / "sowsim.db").string(), so);
    if (!store)
        return store.take_error();
    impl->store = std::move(*store);

    api::ApiSettings s;
    s.lease_ms = static_cast<db::Millis>(options.lease_seconds) * 1000;
    s.max_attempts = options.max_attempts;
    s.trace_dir = (data / "traces").string();
    s.static_dir = options.static_dir;
    s.schema_dir = options.schema_dir;
    s.client_token = tokens->client;
    s.worker_token = tokens->worker;
    s.public_read = options.public_read;
    // Trace files follow the database's durability: with synchronous=NORMAL a commit is not
    // fsync'd either, and an fsync per upload (~13 ms on this machine's disk) would cap the
    // completion rate; temp file + rename still never shows a half-written trace.
    s.durable_traces = options.sync_full;
    impl->ctx = std::make_unique<api::ApiContext>(*impl->store, std::move(s), std::move(bridges));
    // Jobs that ended while no server was running (or whose group's settle failed) would
    // otherwise leave their sweep, trade study or calibration running for good.
    api::settle_running_groups(*impl->ctx);

    HttpLimits limits;
    limits.max_connections = options.max_connections;
    limits.warm_threads = std::min(options.http_threads, options.max_connections);
    limits.header_timeout_ms = options.header_timeout_ms;
    limits.body_timeout_ms = options.body_timeout_ms;
    impl->http = std::make_unique<HttpServer>(limits);
    auto& http = *impl->http;
    if (!options.tls_cert.empty())
        if (auto ok = http.enable_tls(options.tls_cert, options.tls_key); !ok)
            return ok.take_error();
    // Workers keep their connections; closing them every 5 requests (httplib's default) costs a
    // TCP handshake per few jobs.
    http.set_keep_alive_max_count(100000);
    http.set_keep_alive_timeout(5);
    http.set_tcp_nodelay(true);
    http.set_read_timeout(30);
    http.set_write_timeout(30);
    http.set_payload_max_length(impl->ctx->settings.upload_body_limit);
    api::register_routes(http, *impl->ctx);
    return std::unique_ptr<Service>(new Service(std::move(impl)));
}

Service::Service(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Service::~Service() {
    stop();
}

Result<int> Service::bind() {
    auto& o = impl_->options;
    int port = 0;
    if (o.listen_port == 0) {
        port = impl_->http->bind_to_any_port(o.listen_host);
    } else {
        port = impl_->http->bind_to_port(o.listen_host, o.listen_port) ? o.listen_port : -1;
    }
    if (port > 0 && !impl_->http->raise_backlog())
        port = -1;
    if (port <= 0)
        return Error{ErrorCode::io_error,
                     "cannot listen on " + o.listen_host + ":" + std::to_string(o.listen_port),
                     {}};
    impl_->port = port;
    impl_->ctx->public_url = url();
    impl_->reaper = std::thread([this] { impl_->reap_loop(); });
    impl_->scheduler = std::thread([this] { impl_->schedule_loop(); });
    return port;
}

void Service::serve() {
    impl_->http->listen_after_bind();
}

void Service::stop() {
    {
        std::lock_guard lock(impl_->mu);
        if (impl_->stopped)
            return;
        impl_->stopped = true;
        impl_->stopping = true;
    }
    impl_->cv.notify_all();
    // Long-polls return at once; httplib stops accepting and joins its threads after the
    // requests in flight have been answered.
    impl_->ctx->shutting_down.store(true);
    impl_->store->wake_all();
    impl_->http->stop_listening();
    if (impl_->reaper.joinable())
        impl_->reaper.join();
    if (impl_->scheduler.joinable())
        impl_->scheduler.join();
    (void)impl_->store->checkpoint();
}

std::string Service::url() const {
    std::string host = impl_->options.listen_host;
    if (host == "0.0.0.0" || host == "*")
        host = "127.0.0.1";
    if (host.find(':') != std::string::npos)
        host = "[" + host + "]";
    return std::string(impl_->http->tls() ? "https://" : "http://") + host + ":" +
           std::to_string(impl_->port);
}

db::Store& Service::store() {
    return *impl_->store;
}
api::ApiContext& Service::context() {
    return *impl_->ctx;
}

db::Clock file_clock(const std::string& path) {
    struct State {
        std::mutex mu;
        std::filesystem::file_time_type mtime{};
        db::Millis value = 0;
        bool valid = false;
    };
    auto state = std::make_shared<State>();
    return [path, state]() -> db::Millis {
        std::error_code ec;
        const auto mtime = std::filesystem::last_write_time(path, ec);
        std::lock_guard lock(state->mu);
        if (ec)
            return db::system_clock_ms();
        if (!state->valid || mtime != state->mtime) {
            std::ifstream in(path);
            std::string text;
            std::getline(in, text);
            while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
                text.pop_back();
            char* end = nullptr;
            const long long ms = std::strtoll(text.c_str(), &end, 10);
            if (!text.empty() && *end == '\0') {
                state->value = ms;
                state->valid = true;
            } else if (auto t = api::parse_rfc3339(text)) {
                state->value = *t;
                state->valid = true;
            } else {
                state->valid = false;
            }
            state->mtime = mtime;
        }
        return state->valid ? state->value : db::system_clock_ms();
    };
}

std::string executable_dir() {
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
        return ".";
    return p.parent_path().string();
}

} // namespace sowsim::app
