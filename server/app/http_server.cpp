#include "app/http_server.hpp"

#include "api/context.hpp"
#include "api/problem.hpp"

#include <openssl/err.h>
#include <openssl/ssl.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace sowsim::app {
namespace {

using SteadyClock = std::chrono::steady_clock;

// Set on the thread that answers connections over the bound: its tasks only refuse.
thread_local bool t_refusing = false;

// One thread per connection in service, started on demand and reused, never more than
// max_connections; a connection over the bound goes to one refusing thread that answers 503 at
// once, so it is never queued behind slow clients.
class ConnectionQueue : public httplib::TaskQueue {
public:
    ConnectionQueue(std::size_t max_in_service, std::size_t warm,
                    std::atomic<std::uint64_t>& refused)
        : max_(max_in_service), refused_(refused) {
        std::lock_guard lock(mu_);
        for (std::size_t i = 0; i < warm && i < max_; ++i)
            workers_.emplace_back([this] { work(); });
    }
    ~ConnectionQueue() override { shutdown(); }

    void enqueue(std::function<void()> fn) override {
        std::unique_lock lock(mu_);
        if (in_service_ >= max_) {
            refused_.fetch_add(1);
            refusals_.push_back(std::move(fn));
            if (!refuser_.joinable())
                refuser_ = std::thread([this] { refuse_loop(); });
            lock.unlock();
            refusal_cv_.notify_one();
            return;
        }
        ++in_service_;
        jobs_.push_back(std::move(fn));
        if (idle_ < jobs_.size())
            workers_.emplace_back([this] { work(); });
        lock.unlock();
        cv_.notify_one();
    }

    void shutdown() override {
        {
            std::lock_guard lock(mu_);
            if (shut_)
                return;
            shut_ = true;
        }
        cv_.notify_all();
        refusal_cv_.notify_all();
        for (auto& t : workers_)
            t.join();
        if (refuser_.joinable())
            refuser_.join();
    }

private:
    void work() {
        std::unique_lock lock(mu_);
        for (;;) {
            ++idle_;
            cv_.wait(lock, [&] { return shut_ || !jobs_.empty(); });
            --idle_;
            if (jobs_.empty())
                return; // shut down with nothing left to serve
            auto fn = std::move(jobs_.front());
            jobs_.pop_front();
            lock.unlock();
            fn();
            lock.lock();
            --in_service_;
        }
    }

    void refuse_loop() {
        t_refusing = true;
        std::unique_lock lock(mu_);
        for (;;) {
            refusal_cv_.wait(lock, [&] { return shut_ || !refusals_.empty(); });
            if (refusals_.empty())
                return;
            auto fn = std::move(refusals_.front());
            refusals_.pop_front();
            lock.unlock();
            fn();
            lock.lock();
        }
    }

    const std::size_t max_;
    std::atomic<std::uint64_t>& refused_;
    std::mutex mu_;
    std::condition_variable cv_;
    std::condition_variable refusal_cv_;
    std::deque<std::function<void()>> jobs_;
    std::deque<std::function<void()>> refusals_;
    std::vector<std::thread> workers_;
    std::thread refuser_;
    std::size_t in_service_ = 0;
    std::size_t idle_ = 0;
    bool shut_ = false;
};

// A socket stream whose reads honour an overall deadline per request: headers must arrive within
// header_ms of the request's first byte, the body within body_ms of the headers' end. One stream
// per connection, so bytes read ahead are never lost between keep-alive requests. With a TLS
// session (non-blocking socket) reads and writes go through it, waiting on the socket as the
// session asks.
class DeadlineStream : public httplib::Stream {
public:
    DeadlineStream(socket_t sock, const HttpLimits& limits, SSL* ssl = nullptr)
        : sock_(sock), limits_(limits), ssl_(ssl) {}

    void start_request() {
        in_headers_ = true;
        prev_ = prev2_ = 0;
        timed_out_ = false;
        deadline_ = SteadyClock::now() + std::chrono::milliseconds(limits_.header_timeout_ms);
    }
    bool timed_out() const { return timed_out_; }
    bool has_buffered() const { return off_ < len_ || (ssl_ && SSL_pending(ssl_) > 0); }

    bool is_readable() const override { return has_buffered() || wait(POLLIN, remaining_ms()); }
    bool is_writable() const override { return wait(POLLOUT, limits_.write_timeout_ms); }

    ssize_t read(char* ptr, size_t size) override {
        if (off_ >= len_) {
            const ssize_t n = ssl_ ? fill_tls() : fill_plain();
            if (n <= 0)
                return n;
            off_ = 0;
            len_ = static_cast<size_t>(n);
        }
        const size_t n = std::min(size, len_ - off_);
        std::memcpy(ptr, buf_ + off_, n);
        off_ += n;
        if (in_headers_)
            watch_header_end(ptr, n);
        return static_cast<ssize_t>(n);
    }

    ssize_t write(const char* ptr, size_t size) override {
        if (ssl_) {
            for (;;) {
                const int n =
                    SSL_write(ssl_, ptr, static_cast<int>(std::min<size_t>(size, 1 << 30)));
                if (n > 0)
                    return n;
                const int err = SSL_get_error(ssl_, n);
                if (err == SSL_ERROR_WANT_WRITE && wait(POLLOUT, limits_.write_timeout_ms))
                    continue;
                if (err == SSL_ERROR_WANT_READ && wait(POLLIN, limits_.write_timeout_ms))
                    continue;
                return -1;
            }
        }
        if (!is_writable())
            return -1;
        ssize_t n;
        do {
            n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
        } while (n < 0 && errno == EINTR);
        return n;
    }

    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        sockaddr_storage addr{};
        socklen_t len = sizeof addr;
        if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
            describe(addr, ip, port);
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        sockaddr_storage addr{};
        socklen_t len = sizeof addr;
        if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
            describe(addr, ip, port);
    }
    socket_t socket() const override { return sock_; }

private:
    ssize_t fill_plain() {
        const int left = remaining_ms();
        if (left <= 0 || !wait(POLLIN, left)) {
            timed_out_ = timed_out_ || SteadyClock::now() >= deadline_;
            return -1;
        }
        ssize_t n;
        do {
            n = ::recv(sock_, buf_, sizeof buf_, 0);
        } while (n < 0 && errno == EINTR);
        return n;
    }
    // A TLS record may arrive in pieces: wait (under the same deadline) until the session has
    // plaintext, or fails.
    ssize_t fill_tls() {
        for (;;) {
            const int n = SSL_read(ssl_, buf_, sizeof buf_);
            if (n > 0)
                return n;
            const int err = SSL_get_error(ssl_, n);
            if (err == SSL_ERROR_ZERO_RETURN)
                return 0;
            if (err != SSL_ERROR_WANT_READ && err != SSL_ERROR_WANT_WRITE)
                return -1;
            const int left = remaining_ms();
            if (left <= 0 || !wait(err == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT, left)) {
                timed_out_ = timed_out_ || SteadyClock::now() >= deadline_;
                return -1;
            }
        }
    }

    // The headers end at the first empty line (CRLF CRLF, or a bare LF LF): from there the body
    // deadline runs.
    void watch_header_end(const char* p, size_t n) {
        for (size_t i = 0; i < n && in_headers_; ++i) {
            const char ch = p[i];
            if (ch == '\n' && (prev_ == '\n' || (prev_ == '\r' && prev2_ == '\n'))) {
                in_headers_ = false;
                deadline_ = SteadyClock::now() + std::chrono::milliseconds(limits_.body_timeout_ms);
            }
            prev2_ = prev_;
            prev_ = ch;
        }
    }
    int remaining_ms() const {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - SteadyClock::now())
                .count();
        return left <= 0 ? 0 : static_cast<int>(std::min<long long>(left, 1 << 30));
    }
    bool wait(short events, int timeout_ms) const {
        pollfd p{sock_, events, 0};
        int rc;
        do {
            rc = ::poll(&p, 1, timeout_ms);
        } while (rc < 0 && errno == EINTR);
        return rc > 0 && (p.revents & (events | POLLHUP | POLLERR)) != 0;
    }
    static void describe(const sockaddr_storage& addr, std::string& ip, int& port) {
        char text[INET6_ADDRSTRLEN] = {0};
        if (addr.ss_family == AF_INET) {
            const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
            ::inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
            port = ntohs(a->sin_port);
        } else if (addr.ss_family == AF_INET6) {
            const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
            ::inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
            port = ntohs(a->sin6_port);
        }
        ip = text;
    }

    socket_t sock_;
    const HttpLimits& limits_;
    SSL* ssl_;
    char buf_[4096];
    size_t off_ = 0;
    size_t len_ = 0;
    bool in_headers_ = true;
    char prev_ = 0;
    char prev2_ = 0;
    bool timed_out_ = false;
    SteadyClock::time_point deadline_{};
};

void send_all(socket_t sock, const std::string& data, int timeout_ms) {
    size_t done = 0;
    while (done < data.size()) {
        pollfd p{sock, POLLOUT, 0};
        if (::poll(&p, 1, timeout_ms) <= 0)
            return;
        const ssize_t n = ::send(sock, data.data() + done, data.size() - done, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return;
        done += static_cast<size_t>(n);
    }
}

// After an answer sent before the body was read: stop sending, then read and discard what the
// client is still sending (bounded in time, never buffered) so that it gets to read the answer
// instead of a connection reset in the middle of its upload.
void discard_until_closed(socket_t sock, int budget_ms) {
    ::shutdown(sock, SHUT_WR);
    const auto until = SteadyClock::now() + std::chrono::milliseconds(budget_ms);
    char sink[16384];
    for (;;) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(until - SteadyClock::now())
                .count();
        if (left <= 0)
            return;
        pollfd p{sock, POLLIN, 0};
        const int rc = ::poll(&p, 1, static_cast<int>(left));
        if (rc < 0 && errno == EINTR)
            continue;
        if (rc <= 0)
            return;
        const ssize_t n = ::recv(sock, sink, sizeof sink, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return;
    }
}

std::string problem_response(int status, const char* reason, const api::Problem& problem,
                             const char* extra_headers) {
    const std::string body = problem.to_json();
    return "HTTP/1.1 " + std::to_string(status) + " " + reason +
           "\r\nContent-Type: application/problem+json\r\nConnection: close\r\n" + extra_headers +
           "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::string openssl_error() {
    char text[256] = {0};
    const unsigned long e = ERR_get_error();
    if (e == 0)
        return "unknown OpenSSL error";
    ERR_error_string_n(e, text, sizeof text);
    ERR_clear_error();
    return text;
}

// The TLS handshake of a new connection, bounded by the header deadline (a client that opens a
// connection and never speaks TLS holds a thread no longer than one that never sends headers).
SSL* accept_tls(ssl_ctx_st* ctx, socket_t sock, int timeout_ms) {
    const int flags = ::fcntl(sock, F_GETFL, 0);
    if (flags < 0 || ::fcntl(sock, F_SETFL, flags | O_NONBLOCK) != 0)
        return nullptr;
    SSL* ssl = SSL_new(ctx);
    if (!ssl)
        return nullptr;
    SSL_set_fd(ssl, sock);
    const auto until = SteadyClock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
        const int r = SSL_accept(ssl);
        if (r == 1)
            return ssl;
        const int err = SSL_get_error(ssl, r);
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(until - SteadyClock::now())
                .count();
        if ((err != SSL_ERROR_WANT_READ && err != SSL_ERROR_WANT_WRITE) || left <= 0)
            break;
        pollfd p{sock, static_cast<short>(err == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT), 0};
        if (::poll(&p, 1, static_cast<int>(left)) <= 0 && errno != EINTR)
            break;
    }
    ERR_clear_error();
    SSL_free(ssl);
    return nullptr;
}

} // namespace

HttpServer::~HttpServer() {
    if (tls_)
        SSL_CTX_free(tls_);
}

Result<void> HttpServer::enable_tls(const std::string& cert_file, const std::string& key_file) {
    SSL_CTX* ctx = SSL_CTX_new(TLS_server_method());
    if (!ctx)
        return Error{ErrorCode::internal, "cannot create a TLS context: " + openssl_error(), {}};
    SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION);
    SSL_CTX_set_mode(ctx, SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_ACCEPT_MOVING_WRITE_BUFFER);
    // An encrypted key would make OpenSSL prompt on the terminal; the server refuses it instead.
    SSL_CTX_set_default_passwd_cb(ctx, [](char*, int, int, void*) { return 0; });
    auto fail = [&](const std::string& field, const std::string& what) -> Result<void> {
        const std::string why = openssl_error();
        SSL_CTX_free(ctx);
        return Error::at(ErrorCode::invalid_value, field, what + ": " + why);
    };
    if (SSL_CTX_use_certificate_chain_file(ctx, cert_file.c_str()) != 1)
        return fail("/tls-cert", "--tls-cert " + cert_file + " is not a readable PEM certificate");
    if (SSL_CTX_use_PrivateKey_file(ctx, key_file.c_str(), SSL_FILETYPE_PEM) != 1)
        return fail("/tls-key", "--tls-key " + key_file + " is not a readable PEM private key");
    if (SSL_CTX_check_private_key(ctx) != 1)
        return fail("/tls-key",
                    "--tls-key " + key_file + " does not match --tls-cert " + cert_file);
    if (tls_)
        SSL_CTX_free(tls_);
    tls_ = ctx;
    return {};
}

HttpServer::HttpServer(HttpLimits limits) : limits_(limits) {
    new_task_queue = [this] {
        return new ConnectionQueue(static_cast<std::size_t>(limits_.max_connections),
                                   static_cast<std::size_t>(limits_.warm_threads), refused_);
    };
}

bool HttpServer::raise_backlog() {
    const socket_t sock = svr_sock_;
    return sock != INVALID_SOCKET && ::listen(sock, limits_.backlog) == 0;
}

void HttpServer::refuse(socket_t sock) {
    static const std::string reply =
        problem_response(503, "Service Unavailable",
                         api::Problem::of(api::ProblemCode::too_many_connections,
                                          "the server is serving its limit of " +
                                              std::to_string(limits_.max_connections) +
                                              " connections; retry after a second"),
                         "Retry-After: 1\r\n");
    send_all(sock, reply, 1000);
    // Briefly: one thread answers every refused connection.
    discard_until_closed(sock, 50);
}

bool HttpServer::process_and_close_socket(socket_t sock) {
    if (t_refusing) {
        // A TLS client could not read a plain 503; it gets the connection closed instead.
        if (!tls_)
            refuse(sock);
        ::close(sock);
        return false;
    }
    SSL* ssl = nullptr;
    if (tls_) {
        ssl = accept_tls(tls_, sock, limits_.header_timeout_ms);
        if (!ssl) {
            ::close(sock);
            return false;
        }
    }
    open_.fetch_add(1);
    DeadlineStream strm(sock, limits_, ssl);
    bool ret = false;
    size_t count = keep_alive_max_count_;
    const auto idle_limit = std::chrono::seconds(keep_alive_timeout_sec_);
    while (count > 0 && svr_sock_ != INVALID_SOCKET) {
        // Wait for the next request in short slices, so stop() is not held up by idle clients.
        const auto idle_until = SteadyClock::now() + idle_limit;
        bool readable = strm.has_buffered();
        while (!readable && svr_sock_ != INVALID_SOCKET && SteadyClock::now() < idle_until) {
            pollfd p{sock, POLLIN, 0};
            const int rc = ::poll(&p, 1, 100);
            if (rc < 0 && errno != EINTR)
                break;
            readable = rc > 0;
        }
        if (!readable)
            break;
        strm.start_request();
        bool connection_closed = false;
        ret = process_request(strm, count == 1, connection_closed, nullptr);
        if (strm.timed_out())
            timed_out_.fetch_add(1);
        // The gate answered without reading the body: what is left on the wire is not a request.
        if (api::take_connection_close()) {
            discard_until_closed(sock, 2000);
            connection_closed = true;
        }
        if (!ret || connection_closed || strm.timed_out())
            break;
        --count;
    }
    if (ssl) {
        SSL_shutdown(ssl); // close_notify, best effort: the socket closes next either way
        SSL_free(ssl);
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    open_.fetch_sub(1);
    return ret;
}

} // namespace sowsim::app
