#include "api/context.hpp"

#include "api/routes.hpp"
#include "sowsim/common/json_depth.hpp"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>

namespace sowsim::api {

ApiContext::ApiContext(db::Store& store_ref, ApiSettings s, Bridges b)
    : store(store_ref), settings(std::move(s)), bridges(std::move(b)),
      metrics(route_table().size()),
      tokens(store_ref, settings.client_token, settings.worker_token) {}

void send_json(httplib::Response& res, int status, const json& body) {
    res.status = status;
    res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void send_json_text(httplib::Response& res, int status, std::string body) {
    res.status = status;
    // set_content would copy the text once more.
    res.body = std::move(body);
    res.set_header("Content-Type", "application/json");
}

void send_problem(httplib::Response& res, const Problem& problem) {
    res.status = problem.status();
    res.set_content(problem.to_json(), "application/problem+json");
}

void send_error(httplib::Response& res, const Error& error) {
    send_problem(res, Problem::from(error));
}

std::optional<json> parse_json_body(const httplib::Request& req, httplib::Response& res) {
    // Handlers dump and copy what they parsed (a schedule's sweep template, error messages):
    // both recurse per level, and a 100,000-deep body crashed the server in dump().
    if (json_nesting_depth(req.body) > kMaxJsonDepth) {
        send_problem(res, Problem::at(ProblemCode::invalid_json, "",
                                      "the body nests deeper than " +
                                          std::to_string(kMaxJsonDepth) + " levels"));
        return std::nullopt;
    }
    json j = json::parse(req.body, nullptr, false);
    if (j.is_discarded()) {
        // Re-parse with exceptions only to learn where it broke; the cost is on the error path.
        std::string where = "the body is not valid JSON";
        try {
            json again = json::parse(req.body);
            where += again.is_null() ? "" : "";
        } catch (const json::parse_error& e) {
            where = "the body is not valid JSON (byte " + std::to_string(e.byte) + ")";
        }
        send_problem(res, Problem::at(ProblemCode::invalid_json, "", where));
        return std::nullopt;
    }
    return j;
}

ObjectReader::ObjectReader(const json& object, std::string base_path)
    : object_(object), base_(std::move(base_path)) {
    if (!object_.is_object()) {
        not_object_ = true;
        errors_.push_back({base_, "must be a JSON object"});
    }
}

const json* ObjectReader::field(const char* key, bool required) {
    seen_.emplace_back(key);
    if (not_object_)
        return nullptr;
    auto it = object_.find(key);
    if (it == object_.end()) {
        if (required)
            errors_.push_back({path(key), "is required"});
        return nullptr;
    }
    return &*it;
}

std::optional<std::string> ObjectReader::str(const char* key, bool required, std::size_t max_len) {
    const json* v = field(key, required);
    if (!v)
        return std::nullopt;
    if (!v->is_string()) {
        errors_.push_back({path(key), "must be a string"});
        return std::nullopt;
    }
    const auto& s = v->get_ref<const std::string&>();
    if (s.empty() || s.size() > max_len) {
        errors_.push_back({path(key), "must have 1 to " + std::to_string(max_len) + " characters"});
        return std::nullopt;
    }
    return s;
}

std::optional<std::int64_t> ObjectReader::integer(const char* key, bool required, std::int64_t min,
                                                  std::int64_t max) {
    const json* v = field(key, required);
    if (!v)
        return std::nullopt;
    if (!v->is_number_integer()) {
        errors_.push_back({path(key), "must be an integer"});
        return std::nullopt;
    }
    const auto x = v->get<std::int64_t>();
    if (x < min || x > max) {
        errors_.push_back(
            {path(key), "must be between " + std::to_string(min) + " and " + std::to_string(max)});
        return std::nullopt;
    }
    return x;
}

std::optional<double> ObjectReader::number(const char* key, bool required, double min, double max) {
    const json* v = field(key, required);
    if (!v)
        return std::nullopt;
    if (!v->is_number()) {
        errors_.push_back({path(key), "must be a number"});
        return std::nullopt;
    }
    const auto x = v->get<double>();
    if (!(x >= min && x <= max)) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "must be between %g and %g", min, max);
        errors_.push_back({path(key), buf});
        return std::nullopt;
    }
    return x;
}

std::optional<bool> ObjectReader::boolean(const char* key, bool required) {
    const json* v = field(key, required);
    if (!v)
        return std::nullopt;
    if (!v->is_boolean()) {
        errors_.push_back({path(key), "must be true or false"});
        return std::nullopt;
    }
    return v->get<bool>();
}

const json* ObjectReader::array(const char* key, bool required, std::size_t max_items) {
    const json* v = field(key, required);
    if (!v)
        return nullptr;
    if (!v->is_array()) {
        errors_.push_back({path(key), "must be an array"});
        return nullptr;
    }
    if (v->size() > max_items) {
        errors_.push_back({path(key), "must have at most " + std::to_string(max_items) + " items"});
        return nullptr;
    }
    return v;
}

const json* ObjectReader::object(const char* key, bool required) {
    const json* v = field(key, required);
    if (!v)
        return nullptr;
    if (!v->is_object()) {
        errors_.push_back({path(key), "must be an object"});
        return nullptr;
    }
    return v;
}

const json* ObjectReader::any(const char* key, bool required) {
    return field(key, required);
}

void ObjectReader::add_unknown_fields() {
    if (not_object_)
        return;
    for (auto it = object_.begin(); it != object_.end(); ++it) {
        bool known = false;
        for (const auto& s : seen_)
            known = known || s == it.key();
        if (!known)
            errors_.push_back({base_ + "/" + it.key(), "unknown field"});
    }
}

// One schema_violation problem naming the first field error and how many more: what the JSON
// body reader and the multipart form reader both answer.
static bool send_field_errors(httplib::Response& res, const std::vector<FieldError>& errors) {
    if (errors.empty())
        return true;
    std::string detail = errors.front().path + ": " + errors.front().message;
    if (errors.size() > 1)
        detail += " (and " + std::to_string(errors.size() - 1) + " more)";
    send_problem(res, Problem::of(ProblemCode::schema_violation, detail, errors));
    return false;
}

void ObjectReader::finish_into(ObjectReader& parent) {
    add_unknown_fields();
    for (auto& e : errors_)
        parent.errors_.push_back(std::move(e));
    errors_.clear();
}

bool ObjectReader::finish(httplib::Response& res) {
    add_unknown_fields();
    return send_field_errors(res, errors_);
}

FormReader::FormReader(const httplib::Request& req, std::initializer_list<const char*> fields,
                       std::initializer_list<const char*> repeated)
    : req_(req) {
    auto listed = [](const std::string& name, std::initializer_list<const char*> names) {
        return std::any_of(names.begin(), names.end(), [&](const char* f) { return name == f; });
    };
    for (auto it = req.files.begin(); it != req.files.end();
         it = req.files.upper_bound(it->first)) {
        const std::string& name = it->first;
        if (listed(name, repeated))
            continue;
        if (!listed(name, fields))
            errors_.push_back({"/" + name, "unknown form field"});
        else if (const auto n = req.files.count(name); n > 1)
            errors_.push_back({"/" + name, "sent " + std::to_string(n) + " times; send it once"});
    }
}

std::vector<const std::string*> FormReader::all(const char* name) const {
    std::vector<const std::string*> parts;
    for (auto [it, end] = req_.files.equal_range(name); it != end; ++it)
        parts.push_back(&it->second.content);
    return parts;
}

const std::string* FormReader::optional(const char* name) const {
    auto it = req_.files.find(name);
    return it == req_.files.end() ? nullptr : &it->second.content;
}

std::string FormReader::required(const char* name) {
    const std::string* v = optional(name);
    if (!v || v->empty()) {
        errors_.push_back({std::string("/") + name, "is required"});
        return {};
    }
    return *v;
}

std::optional<std::int64_t> FormReader::integer(const char* name, std::int64_t min,
                                                std::int64_t max, const char* what) {
    const std::string text = required(name);
    if (text.empty())
        return std::nullopt;
    // Digits only: strtol alone would take " 7", "+7" and "7 " as 7.
    const bool digits = text.size() <= 18 && std::all_of(text.begin(), text.end(), [](char ch) {
                            return ch >= '0' && ch <= '9';
                        });
    const std::int64_t v = digits ? std::stoll(text) : 0;
    if (!digits || v < min || v > max) {
        errors_.push_back({std::string("/") + name, std::string("must be ") + what});
        return std::nullopt;
    }
    return v;
}

std::optional<double> FormReader::number(const char* name, double min, double max,
                                         const char* what) {
    const std::string text = required(name);
    if (text.empty())
        return std::nullopt;
    // A JSON-style decimal: strtod alone also reads hexadecimal ("0x10" as 16), "inf" and
    // leading blanks.
    const bool decimal =
        text.find_first_not_of("0123456789.eE+-") == std::string::npos &&
        (std::isdigit(static_cast<unsigned char>(text.front())) || text.front() == '-');
    char* end = nullptr;
    const double v = decimal ? std::strtod(text.c_str(), &end) : 0.0;
    if (!decimal || *end != '\0' || !std::isfinite(v) || v < min || v > max) {
        errors_.push_back({std::string("/") + name, std::string("must be ") + what});
        return std::nullopt;
    }
    return v;
}

bool FormReader::finish(httplib::Response& res) {
    return send_field_errors(res, errors_);
}

json progress_json(const std::vector<std::pair<db::JobState, std::int64_t>>& by_state,
                   std::int64_t total) {
    json states = json::object();
    std::int64_t terminal = 0;
    for (const auto& [state, n] : by_state) {
        states[db::to_string(state)] = n;
        if (db::is_terminal(state))
            terminal += n;
    }
    return {
        {"total", total},
        {"terminal", terminal},
        {"by_state", states},
        {"fraction", total > 0 ? static_cast<double>(terminal) / static_cast<double>(total) : 1.0}};
}

std::string csv_cell(const json& v, int significant_digits) {
    if (v.is_null())
        return "";
    if (v.is_number_float()) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v.get<double>());
        return buf;
    }
    std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\r\n") == std::string::npos)
        return s;
    std::string q = "\"";
    for (char ch : s) {
        if (ch == '"')
            q += '"';
        q += ch;
    }
    return q + "\"";
}

std::string rfc3339(db::Millis ms) {
    const std::time_t secs = static_cast<std::time_t>(ms >= 0 ? ms / 1000 : (ms - 999) / 1000);
    const int milli = static_cast<int>(ms - static_cast<db::Millis>(secs) * 1000);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, milli);
    return buf;
}

std::optional<db::Millis> parse_rfc3339(std::string_view text) {
    int y, mo, d, h, mi, s;
    char tail[40] = {0};
    const std::string t(text);
    if (std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%39s", &y, &mo, &d, &h, &mi, &s, tail) < 6)
        return std::nullopt;
    std::string rest = tail;
    int milli = 0;
    if (!rest.empty() && rest[0] == '.') {
        size_t i = 1;
        int digits = 0;
        while (i < rest.size() && std::isdigit(static_cast<unsigned char>(rest[i]))) {
            if (digits < 3)
                milli = milli * 10 + (rest[i] - '0');
            ++digits;
            ++i;
        }
        if (digits == 0)
            return std::nullopt;
        for (int k = digits; k < 3; ++k)
            milli *= 10;
        rest = rest.substr(i);
    }
    if (rest != "Z" && rest != "z" && rest != "+00:00")
        return std::nullopt;
    if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || s > 60)
        return std::nullopt;
    std::tm tm{};
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = h;
    tm.tm_min = mi;
    tm.tm_sec = s;
    const std::time_t secs = timegm(&tm);
    return static_cast<db::Millis>(secs) * 1000 + milli;
}

json error_object_json(const std::optional<std::string>& error_json) {
    if (!error_json)
        return nullptr;
    json e = json::parse(*error_json, nullptr, false);
    if (e.is_discarded() || !e.is_object())
        return nullptr;
    const std::string code = e.value("code", std::string("internal"));
    json out;
    out["type"] = "urn:sowsim:problem:" + code;
    // A worker may report a code this server does not know (a newer worker): keep its name.
    const std::optional<ProblemCode> known = problem_code_named(code);
    out["title"] = known ? std::string(problem_kind(*known).title) : code;
    out["detail"] = e.value("message", std::string());
    out["errors"] = e.contains("errors") && e["errors"].is_array() ? e["errors"] : json::array();
    return out;
}

json job_json(const db::JobRecord& j, bool with_document) {
    auto opt_time = [](const std::optional<db::Millis>& t) -> json {
        return t ? json(rfc3339(*t)) : json(nullptr);
    };
    json o;
    o["id"] = j.id;
    o["state"] = db::to_string(j.state);
    o["device"] = j.device;
    o["fidelity"] = j.fidelity;
    o["name"] = j.name ? json(*j.name) : json(nullptr);
    json tags = json::parse(j.tags_json, nullptr, false);
    o["tags"] = tags.is_array() ? tags : json::array();
    o["priority"] = j.priority;
    o["attempts"] = j.attempts;
    o["max_attempts"] = j.max_attempts;
    o["progress"] = j.progress;
    o["stage"] = j.stage ? json(*j.stage) : json(nullptr);
    o["worker_id"] = j.worker_id ? json(*j.worker_id) : json(nullptr);
    o["error"] = error_object_json(j.error_json);
    o["cancel_requested"] = j.cancel_requested;
    o["created_at"] = rfc3339(j.created_at);
    o["updated_at"] = rfc3339(j.updated_at);
    o["started_at"] = opt_time(j.started_at);
    o["finished_at"] = opt_time(j.finished_at);
    o["sweep_id"] = j.sweep_id ? json(*j.sweep_id) : json(nullptr);
    if (with_document) {
        json doc = json::parse(j.document, nullptr, false);
        o["document"] = doc.is_discarded() ? json(nullptr) : doc;
    }
    const std::string base = "/v1/jobs/" + j.id;
    o["links"] = {
        {"self", base},
        {"result", j.state == db::JobState::succeeded ? json(base + "/result") : json(nullptr)},
        {"trace", j.has_trace ? json(base + "/trace") : json(nullptr)}};
    return o;
}

std::string job_json_text(const db::JobRecord& j, bool with_document) {
    std::string out = job_json(j, false).dump(-1, ' ', false, json::error_handler_t::replace);
    if (with_document) {
        out.back() = ','; // the object stays open for the document
        out += "\"document\":";
        out += j.document.empty() ? std::string_view("null") : std::string_view(j.document);
        out += '}';
    }
    return out;
}

namespace {
constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
}

std::string encode_cursor(const json& values) {
    const std::string in = values.dump();
    std::string out;
    size_t i = 0;
    while (i + 2 < in.size()) {
        const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                           (static_cast<unsigned char>(in[i + 1]) << 8) |
                           static_cast<unsigned char>(in[i + 2]);
        out += kB64[(v >> 18) & 63];
        out += kB64[(v >> 12) & 63];
        out += kB64[(v >> 6) & 63];
        out += kB64[v & 63];
        i += 3;
    }
    if (i < in.size()) {
        unsigned v = static_cast<unsigned char>(in[i]) << 16;
        if (i + 1 < in.size())
            v |= static_cast<unsigned char>(in[i + 1]) << 8;
        out += kB64[(v >> 18) & 63];
        out += kB64[(v >> 12) & 63];
        if (i + 1 < in.size())
            out += kB64[(v >> 6) & 63];
    }
    return out;
}

std::optional<json> decode_cursor(std::string_view cursor) {
    if (cursor.empty() || cursor.size() > 512)
        return std::nullopt;
    std::string out;
    unsigned acc = 0;
    int bits = 0;
    for (char ch : cursor) {
        const char* p = std::strchr(kB64, ch);
        if (!p || ch == '\0')
            return std::nullopt;
        acc = (acc << 6) | static_cast<unsigned>(p - kB64);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out += static_cast<char>((acc >> bits) & 0xff);
        }
    }
    json j = json::parse(out, nullptr, false);
    if (j.is_discarded() || !j.is_array())
        return std::nullopt;
    return j;
}

namespace {
thread_local bool t_close_connection = false;
}

void request_connection_close() {
    t_close_connection = true;
}

bool take_connection_close() {
    const bool close = t_close_connection;
    t_close_connection = false;
    return close;
}

bool is_job_id(std::string_view text) {
    static constexpr std::string_view kDigits = "0123456789abcdefghjkmnpqrstvwxyz";
    if (text.size() != 15 || text.substr(0, 2) != "j_")
        return false;
    for (char ch : text.substr(2))
        if (kDigits.find(ch) == std::string_view::npos)
            return false;
    return true;
}

std::optional<std::string> query(const httplib::Request& req, const char* name) {
    if (!req.has_param(name))
        return std::nullopt;
    return req.get_param_value(name);
}

std::optional<int> parse_limit(const httplib::Request& req, httplib::Response& res, int dflt,
                               int max) {
    auto v = query(req, "limit");
    if (!v)
        return dflt;
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || n < 1 || n > max) {
        send_problem(res, Problem::at(ProblemCode::bad_request, "/query/limit",
                                      "limit must be an integer from 1 to " + std::to_string(max)));
        return std::nullopt;
    }
    return static_cast<int>(n);
}

} // namespace sowsim::api
