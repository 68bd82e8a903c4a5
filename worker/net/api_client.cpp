#include "api_client.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <random>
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

// A multipart/form-data body (RFC 7578) built in one buffer of its final size. cpp-httplib's
// own encoder appends to a growing string and copies the parts twice on the way: with batched
// completions (16 traces, ~1 MB) that was page faults and memmove in every worker request.
struct EncodedForm {
    std::string body;
    std::string content_type;
};

std::string form_boundary() {
    static constexpr char kAlphabet[] =
        "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
    thread_local std::mt19937_64 rng{std::random_device{}()};
    std::string out = "sowsim-form-";
    for (int i = 0; i < 24; ++i)
        out += kAlphabet[rng() % (sizeof kAlphabet - 1)];
    return out;
}

EncodedForm encode_form(const std::vector<FormPart>& parts) {
    EncodedForm form;
    const std::string boundary = form_boundary();
    form.content_type = "multipart/form-data; boundary=" + boundary;
    auto head = [&](const FormPart& p) {
        std::string h =
            "--" + boundary + "\r\nContent-Disposition: form-data; name=\"" + p.name + "\"";
        if (!p.filename.empty())
            h += "; filename=\"" + p.filename + "\"";
        h += "\r\n";
        if (!p.content_type.empty())
            h += "Content-Type: " + p.content_type + "\r\n";
        return h + "\r\n";
    };
    std::size_t size = boundary.size() + 6;
    for (const auto& p : parts)
        size += head(p).size() + p.data().size() + 2;
    form.body.reserve(size);
    for (const auto& p : parts) {
        form.body += head(p);
        form.body += p.data();
        form.body += "\r\n";
    }
    form.body += "--" + boundary + "--\r\n";
    return form;
}

// Streams the body from where it is instead of copying it into the request.
httplib::ContentProvider body_provider(const std::string& body) {
    return [&body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        return sink.write(body.data() + offset, std::min(length, body.size() - offset));
    };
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
    const auto form = encode_form(parts);
    return convert(
        http_->Post(path.c_str(), form.body.size(), body_provider(form.body), form.content_type));
}

Response ApiClient::put_form(const std::string& path, const std::vector<FormPart>& parts) {
    const auto form = encode_form(parts);
    return convert(
        http_->Put(path.c_str(), form.body.size(), body_provider(form.body), form.content_type));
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
