// /v1/jobs/{id}/result and /v1/results: one result document, and the query across jobs with
// filters metric.<name>.<op>=v and scene.<dot.path>.<op>=v, sorting and CSV export.
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <cmath>
#include <map>
#include <set>

namespace sowsim::api {
namespace {

void get_result(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto result = ctx.store.get_result(req.matches[1].str());
    if (!result)
        return send_error(res, result.error());
    res.status = 200;
    res.set_content(*result, "application/json");
}

bool valid_name(std::string_view s) {
    if (s.empty() || s.size() > 64)
        return false;
    for (char ch : s)
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
            return false;
    return true;
}

// "operating.planter_speed_kmh" -> "$.scene.operating.planter_speed_kmh"; digits index arrays.
std::optional<std::string> scene_json_path(std::string_view dotted) {
    std::string out = "$.scene";
    size_t i = 0;
    int segments = 0;
    while (i <= dotted.size()) {
        const size_t dot = dotted.find('.', i);
        const std::string_view seg =
            dotted.substr(i, dot == std::string_view::npos ? std::string_view::npos : dot - i);
        if (!valid_name(seg))
            return std::nullopt;
        const bool index = std::all_of(seg.begin(), seg.end(), [](char c) {
            return std::isdigit(static_cast<unsigned char>(c));
        });
        out += index ? '[' : '.';
        out.append(seg.data(), seg.size());
        if (index)
            out += ']';
        ++segments;
        if (dot == std::string_view::npos)
            break;
        i = dot + 1;
    }
    if (segments == 0)
        return std::nullopt;
    return out;
}

std::optional<double> parse_number(const std::string& s) {
    if (s.empty())
        return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v))
        return std::nullopt;
    return v;
}

db::SqlValue scene_value(const std::string& s) {
    if (auto v = parse_number(s))
        return *v;
    if (s == "true")
        return std::int64_t{1}; // json_extract yields 1/0 for JSON booleans
    if (s == "false")
        return std::int64_t{0};
    return s;
}

json sql_to_json(const db::SqlValue& v) {
    if (std::holds_alternative<std::int64_t>(v))
        return std::get<std::int64_t>(v);
    if (std::holds_alternative<double>(v))
        return std::get<double>(v);
    if (std::holds_alternative<std::string>(v))
        return std::get<std::string>(v);
    return nullptr;
}

std::optional<db::SqlValue> json_to_sql(const json& j) {
    if (j.is_number_integer())
        return db::SqlValue(j.get<std::int64_t>());
    if (j.is_number())
        return db::SqlValue(j.get<double>());
    if (j.is_string())
        return db::SqlValue(j.get<std::string>());
    return std::nullopt;
}

// Splits "metric.qualified_pct.gte" into ("qualified_pct", "gte").
bool split_filter(const std::string& key, size_t prefix, std::string& path, std::string& op) {
    const size_t last = key.rfind('.');
    if (last == std::string::npos || last <= prefix)
        return false;
    path = key.substr(prefix, last - prefix);
    op = key.substr(last + 1);
    return true;
}

// Enough significant digits that every double in the export reads back as the stored value.
constexpr int kExactDigits = 17;

void flatten(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten(*it, prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else if (j.is_array()) {
        for (size_t i = 0; i < j.size(); ++i)
            flatten(j[i], prefix + "." + std::to_string(i), out);
    } else {
        out[prefix] = j;
    }
}

void query_results(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    db::ResultsQuery q;
    std::string format = "json";
    for (const auto& [key, value] : req.params) {
        const std::string where = "/query/" + key;
        std::string path, op_text;
        if (key == "device")
            q.device = value;
        else if (key == "fidelity")
            q.fidelity = value;
        else if (key == "tag")
            q.tag = value;
        else if (key == "sweep_id")
            q.sweep_id = value;
        else if (key == "limit" || key == "cursor" || key == "sort")
            continue;
        else if (key == "format") {
            format = value;
            if (format != "json" && format != "csv")
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "format must be json or csv"));
        } else if (key == "finished_after" || key == "finished_before") {
            auto t = parse_rfc3339(value);
            if (!t)
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "must be an RFC 3339 UTC time"));
            (key == "finished_after" ? q.finished_after : q.finished_before) = *t;
        } else if (key.rfind("metric.", 0) == 0) {
            if (!split_filter(key, 7, path, op_text) || !valid_name(path))
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "expected metric.<name>.<op>"));
            auto op = db::parse_compare_op(op_text);
            if (!op)
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "op must be eq, ne, lt, lte, gt or gte"));
            auto v = parse_number(value);
            if (!v)
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "metric filters compare with a number"));
            q.metric_filters.push_back({path, *op, *v});
        } else if (key.rfind("scene.", 0) == 0) {
            if (!split_filter(key, 6, path, op_text))
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "expected scene.<dot.path>.<op>"));
            auto json_path = scene_json_path(path);
            if (!json_path)
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "scene path segments are [A-Za-z0-9_]+"));
            auto op = db::parse_compare_op(op_text);
            if (!op)
                return send_problem(res, Problem::at(ProblemCode::bad_request, where,
                                                     "op must be eq, ne, lt, lte, gt or gte"));
            q.scene_filters.push_back({*json_path, *op, scene_value(value)});
        } else {
            return send_problem(
                res, Problem::at(ProblemCode::bad_request, where, "unknown query parameter"));
        }
    }
    if (auto s = query(req, "sort")) {
        std::string key = *s;
        q.sort.descending = !key.empty() && key[0] == '-';
        if (!key.empty() && (key[0] == '-' || key[0] == '+'))
            key = key.substr(1);
        if (key == "finished_at") {
            q.sort.kind = db::ResultsSort::Kind::finished_at;
        } else if (key.rfind("metric.", 0) == 0 && valid_name(key.substr(7))) {
            q.sort.kind = db::ResultsSort::Kind::metric;
            q.sort.key = key.substr(7);
        } else if (key.rfind("scene.", 0) == 0 && scene_json_path(key.substr(6))) {
            q.sort.kind = db::ResultsSort::Kind::scene;
            q.sort.key = *scene_json_path(key.substr(6));
        } else {
            return send_problem(
                res,
                Problem::at(ProblemCode::bad_request, "/query/sort",
                            "sort by [-]finished_at, [-]metric.<name> or [-]scene.<dot.path>"));
        }
    }
    const bool csv = format == "csv";
    auto limit = parse_limit(req, res, csv ? 10000 : 50, csv ? 100000 : 500);
    if (!limit)
        return;
    q.limit = *limit;
    // The cursor remembers the sort it was issued for, so it cannot be replayed under another.
    const std::string sort_tag = std::to_string(static_cast<int>(q.sort.kind)) + q.sort.key +
                                 (q.sort.descending ? "-" : "+");
    if (auto c = query(req, "cursor")) {
        auto v = decode_cursor(*c);
        std::optional<db::SqlValue> key;
        if (v && v->size() == 4 && (*v)[0] == "results" && (*v)[1] == sort_tag &&
            (*v)[3].is_number_integer())
            key = json_to_sql((*v)[2]);
        if (!key)
            return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/cursor",
                                                 "not a cursor this query issued"));
        q.after = std::make_pair(*key, (*v)[3].get<std::int64_t>());
    }
    auto page = ctx.store.query_results(q);
    if (!page)
        return send_error(res, page.error());
    std::optional<std::string> next;
    if (page->next)
        next = encode_cursor(
            json::array({"results", sort_tag, sql_to_json(page->next->first), page->next->second}));

    if (!csv) {
        json items = json::array();
        for (const auto& r : page->items) {
            json metrics = json::parse(r.metrics_json, nullptr, false);
            json scene = json::parse(r.scene_json, nullptr, false);
            json tags = json::parse(r.tags_json, nullptr, false);
            items.push_back({{"job_id", r.job_id},
                             {"device", r.device},
                             {"fidelity", r.fidelity},
                             {"finished_at", rfc3339(r.finished_at)},
                             {"sweep_id", r.sweep_id ? json(*r.sweep_id) : json(nullptr)},
                             {"tags", tags.is_discarded() ? json::array() : tags},
                             {"metrics", metrics.is_discarded() ? json::object() : metrics},
                             {"scene", scene.is_discarded() ? json::object() : scene}});
        }
        send_json(
            res, 200,
            {{"items", std::move(items)}, {"next_cursor", next ? json(*next) : json(nullptr)}});
        return;
    }
    // CSV: fixed columns, then one column per metric and per scene leaf seen on this page.
    std::vector<std::map<std::string, json>> metric_rows, scene_rows;
    std::set<std::string> metric_cols, scene_cols;
    for (const auto& r : page->items) {
        std::map<std::string, json> m, s;
        json metrics = json::parse(r.metrics_json, nullptr, false);
        if (metrics.is_object())
            for (auto it = metrics.begin(); it != metrics.end(); ++it)
                m[it.key()] = *it;
        json scene = json::parse(r.scene_json, nullptr, false);
        if (!scene.is_discarded())
            flatten(scene, "", s);
        for (const auto& [k, v] : m)
            metric_cols.insert(k);
        for (const auto& [k, v] : s)
            scene_cols.insert(k);
        metric_rows.push_back(std::move(m));
        scene_rows.push_back(std::move(s));
    }
    std::string out = "job_id,device,fidelity,finished_at,sweep_id,tags";
    for (const auto& c : metric_cols) {
        out += ',' + csv_cell(c);
    }
    for (const auto& c : scene_cols) {
        out += ',' + csv_cell("scene." + c);
    }
    out += "\r\n";
    for (size_t i = 0; i < page->items.size(); ++i) {
        const auto& r = page->items[i];
        std::string tags;
        json tj = json::parse(r.tags_json, nullptr, false);
        if (tj.is_array())
            for (const auto& t : tj) {
                if (!tags.empty())
                    tags += ';';
                if (t.is_string())
                    tags += t.get_ref<const std::string&>();
            }
        out += csv_cell(r.job_id) + ',' + csv_cell(r.device) + ',' + csv_cell(r.fidelity) + ',' +
               rfc3339(r.finished_at) + ',' + csv_cell(r.sweep_id.value_or("")) + ',' +
               csv_cell(tags);
        for (const auto& c : metric_cols) {
            out += ',';
            auto it = metric_rows[i].find(c);
            if (it != metric_rows[i].end())
                out += csv_cell(it->second, kExactDigits);
        }
        for (const auto& c : scene_cols) {
            out += ',';
            auto it = scene_rows[i].find(c);
            if (it != scene_rows[i].end())
                out += csv_cell(it->second, kExactDigits);
        }
        out += "\r\n";
    }
    if (next)
        res.set_header("X-Next-Cursor", *next);
    res.status = 200;
    res.set_content(out, "text/csv; charset=utf-8");
}

} // namespace

void add_result_routes(std::vector<Route>& t) {
    t.push_back({"GET", "/v1/jobs/{id}/result", Auth::none, BodyKind::none, "", "result",
                 "The result document of a succeeded job (404 until then).", "application/json", "",
                 get_result});
    t.push_back(
        {"GET", "/v1/results", Auth::none, BodyKind::none, "", "service/results_page",
         "Query results across jobs: filters metric.<name>.<op>=v and scene.<path>.<op>=v "
         "(op eq ne lt lte gt gte), sort=[-]finished_at|metric.<name>|scene.<path>, "
         "format=json|csv (CSV: next page cursor in X-Next-Cursor).",
         "application/json",
         "device,fidelity,tag,sweep_id,finished_after,finished_before,sort,limit,cursor,format",
         query_results});
}

} // namespace sowsim::api
