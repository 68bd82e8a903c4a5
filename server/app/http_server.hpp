// sowsim::app — the HTTP server's connection handling, hardened against slow and idle clients.
//
// cpp-httplib 0.11 (Debian) serves each connection on a fixed pool with a per-recv timeout and no
// overall deadline, and listens with a backlog of 5: forty clients trickling a header line every
// two seconds held every thread, and two hundred idle ones filled the queue. HttpServer keeps
// httplib's request parsing and routing (process_request) but owns the connection loop:
//  - every request has a deadline for its headers (from its first byte) and one for its body
//    (from the end of the headers), enforced by a Stream whose reads poll against the deadline;
//  - connections are bounded: up to max_connections are served, each on its own thread (threads
//    are started as needed and reused), and the next one is answered at once with
//    503 + Retry-After and problem JSON, never queued behind the others;
//  - the listen backlog is raised after bind (httplib's compiled-in 5 drops bursts of connects);
//  - optional TLS (OpenSSL): the handshake runs under the header deadline, then the same loop
//    reads and writes through the TLS session (httplib's SSLServer has its own loop without the
//    deadlines, so it is not used).
#pragma once

#include "sowsim/common/result.hpp"

#include <httplib.h>

#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <string>

struct ssl_ctx_st;

namespace sowsim::app {

struct HttpLimits {
    int max_connections = 512;     // connections served at once; the next gets 503
    int warm_threads = 8;          // threads started up front; more start on demand
    int header_timeout_ms = 10000; // from a request's first byte to the end of its headers
    int body_timeout_ms = 120000;  // from the end of the headers to the end of the body
    int write_timeout_ms = 30000;  // each write of the response
    int backlog = 1024;            // listen(2) backlog (the kernel caps it at somaxconn)
};

class HttpServer : public httplib::Server {
public:
    explicit HttpServer(HttpLimits limits);
    ~HttpServer() override;
    // Serves TLS 1.2+ with this PEM certificate chain and key; an error names the file.
    Result<void> enable_tls(const std::string& cert_file, const std::string& key_file);
    bool tls() const { return tls_ != nullptr; }
    // After bind_to_port / bind_to_any_port: re-listen with limits.backlog. false on failure.
    bool raise_backlog();
    // Closes the listening socket, whether or not the accept loop runs yet. httplib's stop() acts
    // only once listen_after_bind() has marked the server running, so a stop in the first
    // milliseconds of a process (a SIGTERM right after bind) was lost and the loop, starting
    // later, waited in accept for good; the loop tests the socket before each wait, so with it
    // closed here it returns at once, or wakes from its wait on the shut-down socket.
    void stop_listening() {
        const socket_t sock = svr_sock_.exchange(INVALID_SOCKET);
        if (sock != INVALID_SOCKET) {
            ::shutdown(sock, SHUT_RDWR);
            ::close(sock);
        }
    }
    std::size_t open_connections() const { return open_.load(); }
    std::uint64_t refused_connections() const { return refused_.load(); }
    std::uint64_t timed_out_requests() const { return timed_out_.load(); }
    const HttpLimits& limits() const { return limits_; }

private:
    bool process_and_close_socket(socket_t sock) override;
    void refuse(socket_t sock);
    HttpLimits limits_;
    ssl_ctx_st* tls_ = nullptr;
    std::atomic<std::size_t> open_{0};
    std::atomic<std::uint64_t> refused_{0};
    std::atomic<std::uint64_t> timed_out_{0};
};

} // namespace sowsim::app
