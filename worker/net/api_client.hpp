// worker::net — the HTTP side shared by sowsim-worker and the sowsim client.
//
// One ApiClient holds one keep-alive connection to the server (cpp-httplib reconnects on its own
// when the server closed it) and adds the bearer token to every request. It never throws and
// never retries: callers decide, because a lease may be retried but a submit without an
// idempotency key may not.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace httplib {
class Client;
}

namespace sowsim::net {

struct Response {
    int status = 0; // 0: no HTTP answer at all (connection refused, timeout, ...)
    std::string body;
    std::string content_type;
    std::string transport_error; // set when status == 0

    bool answered() const { return status > 0; }
    bool ok() const { return status >= 200 && status < 300; }
};

struct FormPart {
    std::string name;
    std::string content;
    std::string filename;     // empty for a plain field
    std::string content_type; // empty for a plain field
    // Sent instead of `content` when set: a large upload (a trace) the caller keeps alive until
    // the request returns, so it is copied once, into the request body.
    const std::string* borrowed = nullptr;
    std::string_view data() const { return borrowed ? std::string_view(*borrowed) : content; }
};

class ApiClient {
public:
    // base_url like "http://127.0.0.1:8080"; token may be empty (GETs need none).
    ApiClient(const std::string& base_url, std::string token,
              std::chrono::milliseconds read_timeout = std::chrono::seconds(30));
    ~ApiClient();
    ApiClient(const ApiClient&) = delete;
    ApiClient& operator=(const ApiClient&) = delete;

    bool valid() const; // false when the URL could not be understood
    Response get(const std::string& path);
    Response post_json(const std::string& path, const std::string& body,
                       const std::vector<std::pair<std::string, std::string>>& headers = {});
    Response post_form(const std::string& path, const std::vector<FormPart>& parts);
    Response put_form(const std::string& path, const std::vector<FormPart>& parts);
    void set_read_timeout(std::chrono::milliseconds timeout);
    // Drops the connection so the next request opens a fresh one (after a server restart).
    void reset_connection();

private:
    std::string base_url_;
    std::string token_;
    std::chrono::milliseconds read_timeout_;
    std::unique_ptr<httplib::Client> http_;
    void configure();
};

// HTTPS servers: the CA certificate (PEM) to trust (a self-signed server's own certificate);
// without it SOWSIM_CA_CERT, else the system's CAs. Applies to clients configured afterwards.
void set_ca_cert(std::string path);

// Reads `role=<token>` from a token file of `client=...` / `worker=...` lines; empty on failure.
std::string read_token(const std::string& token_file, const std::string& role);

// "urn:sowsim:problem:schema_violation: scene.x ..." — a problem+json body as lines a user can
// act on: title/detail, then one line per errors[] entry with its path. Falls back to the raw
// body when it is not problem JSON.
std::string describe_problem(const Response& response);

} // namespace sowsim::net
