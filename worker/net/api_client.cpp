#include "api_client.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>

namespace sowsim::net {
namespace {

std::string& ca_cert_override() {
    static std::string path;
    return path;
}

std::string ca_cert_path() {
    if (!ca_cert_override().empty())
        return ca_cert_override();
    const char* env = std::getenv("SOWSIM_CA_CERT");
    return env ? env : "";
}

Response convert(const httplib::Result& result) {
    Response out;
    if (!result) {
        out.transport_error = httplib::to_string(result.error());
        return out;
    }
    out.status = result->status;
    out.body = result->body;
    out.content_type = result->get_header_value("Content-Type");
    return out;
}

} // namespace

void set_ca_cert(std::string path) {
    ca_cert_override() = std::move(path);
}

ApiClient::ApiClient(const std::string& base_url, std::string token,
                     std::chrono::milliseconds read_timeout)
    : base_url_(base_url), token_(std::move(token)), read_timeout_(read_timeout) {
    while (!base_url_.empty() && base_url_.back() == '/')
        base_url_.pop_back();
    configure();
}

ApiClient::~ApiClient() = default;

void ApiClient::configure() {
    http_ = std::make_unique<httplib::Client>(base_url_);
    if (!http_->is_valid())
        return;
    http_->set_keep_alive(true);
    http_->set_connection_timeout(std::chrono::seconds(3));
    http_->set_read_timeout(read_timeout_);
    http_->set_write_timeout(std::chrono::seconds(30));
    // Small request/response pairs on one connection: Nagle would add 40 ms stalls.
    http_->set_tcp_nodelay(true);
    if (!token_.empty())
        http_->set_bearer_token_auth(token_.c_str());
    // Only an https:// client uses these; the server's name or address must match the
    // certificate.
    if (const std::string ca = ca_cert_path(); !ca.empty())
        http_->set_ca_cert_path(ca.c_str());
    http_->enable_server_certificate_verification(true);
}

bool ApiClient::valid() const {
    return http_ && http_->is_valid();
}

void ApiClient::set_read_timeout(std::chrono::milliseconds timeout) {
    read_timeout_ = timeout;
    if (http_)
        http_->set_read_timeout(timeout);
}

void ApiClient::reset_connection() {
    configure();
}

Response ApiClient::get(const std::string& path) {
    return convert(http_->Get(path.c_str()));
}

Response ApiClient::post_json(const std::string& path, const std::string& body,
                              const std::vector<std::pair<std::string, std::string>>& headers) {
    httplib::Headers h;
    for (const auto& [k, v] : headers)
        h.emplace(k, v);
    return convert(http_->Post(path.c_str(), h, body, "application/json"));
}

Response ApiClient::post_form(const std::string& path, const std::vector<FormPart>& parts) {
    httplib::MultipartFormDataItems items;
    items.reserve(parts.size());
    for (const auto& p : parts)
        items.push_back({p.name, p.content, p.filename, p.content_type});
    return convert(http_->Post(path.c_str(), items));
}

Response ApiClient::put_form(const std::string& path, const std::vector<FormPart>& parts) {
    httplib::MultipartFormDataItems items;
    items.reserve(parts.size());
    for (const auto& p : parts)
        items.push_back({p.name, p.content, p.filename, p.content_type});
    return convert(http_->Put(path.c_str(), items));
}

std::string read_token(const std::string& token_file, const std::string& role) {
    std::ifstream in(token_file);
    std::string line;
    const std::string prefix = role + "=";
    while (std::getline(in, line)) {
        while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
            line.pop_back();
        if (line.rfind(prefix, 0) == 0)
            return line.substr(prefix.size());
    }
    return {};
}

std::string describe_problem(const Response& response) {
    if (!response.answered())
        return "no answer from the server: " + response.transport_error;
    auto doc = nlohmann::json::parse(response.body, nullptr, false);
    if (doc.is_discarded() || !doc.is_object())
        return "HTTP " + std::to_string(response.status) +
               (response.body.empty() ? "" : ": " + response.body.substr(0, 500));
    std::string out = "HTTP " + std::to_string(response.status);
    if (doc.contains("title") && doc["title"].is_string())
        out += " " + doc["title"].get<std::string>();
    if (doc.contains("detail") && doc["detail"].is_string())
        out += ": " + doc["detail"].get<std::string>();
    if (doc.contains("type") && doc["type"].is_string())
        out += " (" + doc["type"].get<std::string>() + ")";
    if (doc.contains("errors") && doc["errors"].is_array()) {
        for (const auto& e : doc["errors"]) {
            const std::string path = e.value("path", std::string());
            out += "\n  " + (path.empty() ? std::string("(document)") : path) + ": " +
                   e.value("message", std::string());
        }
    }
    return out;
}

} // namespace sowsim::net
