// Results and traces: one job's result document and trace record, and the cross-job query with
// filters on metrics (result_metrics, indexed by name and value) and on scene parameters
// (json_extract on the canonical document), keyset-paginated on (sort key, seq).
#include "db/store_impl.hpp"

namespace sowsim::db {
namespace {

SqlValue column_value(const sql::Statement& st, int column) {
    if (st.is_null(column))
        return std::monostate{};
    if (st.is_integer(column))
        return st.int64(column);
    if (st.is_text(column))
        return st.text(column);
    return st.real(column);
}

Result<std::int64_t> job_seq_of(sql::Connection& c, std::string_view id, JobState* state) {
    auto row = c.first(
        "SELECT seq, state FROM jobs WHERE id = ?",
        [](const sql::Statement& st) {
            return std::make_pair(st.int64(0),
                                  parse_job_state(st.text(1)).value_or(JobState::queued));
        },
        id);
    if (!row)
        return row.take_error();
    if (!*row)
        return Error{ErrorCode::not_found, "no job with id '" + std::string(id) + "'", {}};
    if (state)
        *state = (*row)->second;
    return (*row)->first;
}

} // namespace

Result<std::string> Store::get_result(std::string_view job_id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::string> {
        JobState state{};
        auto seq = job_seq_of(c, job_id, &state);
        if (!seq)
            return seq.take_error();
        auto result = c.first(
            "SELECT result FROM results WHERE job_seq = ?",
            [](const sql::Statement& st) { return st.text(0); }, *seq);
        if (!result)
            return result.take_error();
        if (*result)
            return std::move(**result);
        return Error{ErrorCode::not_found,
                     std::string("job ") + std::string(job_id) + " has no result (state " +
                         to_string(state) + ")",
                     {}};
    });
}

Result<TraceRecord> Store::get_trace(std::string_view job_id) {
    return impl_->read([&](sql::Connection& c) -> Result<TraceRecord> {
        JobState state{};
        auto seq = job_seq_of(c, job_id, &state);
        if (!seq)
            return seq.take_error();
        auto trace = c.first(
            "SELECT path, size, sha256 FROM traces WHERE job_seq = ?",
            [](const sql::Statement& st) {
                return TraceRecord{st.text(0), st.int64(1), st.opt_text(2)};
            },
            *seq);
        if (!trace)
            return trace.take_error();
        if (*trace)
            return std::move(**trace);
        return Error{ErrorCode::not_found,
                     std::string("job ") + std::string(job_id) + " has no trace (state " +
                         to_string(state) + ")",
                     {}};
    });
}

std::string results_sql(const ResultsQuery& q, std::vector<SqlValue>& args) {
    std::string key_expr;
    switch (q.sort.kind) {
    case ResultsSort::Kind::finished_at:
        key_expr = "j.finished_at";
        break;
    case ResultsSort::Kind::metric:
        key_expr = "(SELECT m.value FROM result_metrics m WHERE m.job_seq = j.seq AND m.name = ?)";
        args.emplace_back(q.sort.key);
        break;
    case ResultsSort::Kind::scene:
        key_expr = "json_extract(j.document, ?)";
        args.emplace_back(q.sort.key);
        break;
    }
    // By finished_at (the default) the page is read in index order from jobs_finished, from the
    // cursor on: no sort of every succeeded row per page. Other keys are computed per row.
    const bool by_finished = q.sort.kind == ResultsSort::Kind::finished_at;
    std::string inner =
        "SELECT j.seq AS seq, j.id, j.device, j.fidelity, j.finished_at, j.tags,"
        " json_extract(r.result, '$.metrics'), json_extract(j.document, '$.scene'), j.sweep_id, " +
        key_expr + " AS k FROM jobs j" + (by_finished ? " INDEXED BY jobs_finished" : "") +
        " JOIN results r ON r.job_seq = j.seq WHERE j.state = 'succeeded'";
    if (q.device) {
        inner += " AND j.device = ?";
        args.emplace_back(*q.device);
    }
    if (q.fidelity) {
        inner += " AND j.fidelity = ?";
        args.emplace_back(*q.fidelity);
    }
    if (q.sweep_id) {
        inner += " AND j.sweep_id = ?";
        args.emplace_back(*q.sweep_id);
    }
    if (q.tag) {
        inner += " AND j.seq IN (SELECT job_seq FROM job_tags WHERE tag = ?)";
        args.emplace_back(*q.tag);
    }
    if (q.finished_after) {
        inner += " AND j.finished_at >= ?";
        args.emplace_back(*q.finished_after);
    }
    if (q.finished_before) {
        inner += " AND j.finished_at < ?";
        args.emplace_back(*q.finished_before);
    }
    for (const MetricFilter& f : q.metric_filters) {
        inner +=
            std::string(" AND j.seq IN (SELECT m.job_seq FROM result_metrics m WHERE m.name = ?"
                        " AND m.value ") +
            sql_operator(f.op) + " ?)";
        args.emplace_back(f.name);
        args.emplace_back(f.value);
    }
    for (const SceneFilter& f : q.scene_filters) {
        inner += std::string(" AND json_extract(j.document, ?) ") + sql_operator(f.op) + " ?";
        args.emplace_back(f.json_path);
        args.emplace_back(f.value);
    }
    const char* cmp = q.sort.descending ? "<" : ">";
    const char* dir = q.sort.descending ? "DESC" : "ASC";
    std::string sql;
    if (by_finished) {
        // (finished_at, seq) compared as a row value: SQLite seeks the index to the cursor.
        sql = inner + " AND j.finished_at IS NOT NULL";
        if (q.after) {
            sql += std::string(" AND (j.finished_at, j.seq) ") + cmp + " (?, ?)";
            args.push_back(q.after->first);
            args.emplace_back(q.after->second);
        }
        sql += std::string(" ORDER BY j.finished_at ") + dir + ", j.seq " + dir + " LIMIT ?";
    } else {
        sql = "SELECT * FROM (" + inner + ") WHERE k IS NOT NULL";
        if (q.after) {
            sql += std::string(" AND (k ") + cmp + " ? OR (k = ? AND seq " + cmp + " ?))";
            args.push_back(q.after->first);
            args.push_back(q.after->first);
            args.emplace_back(q.after->second);
        }
        sql += std::string(" ORDER BY k ") + dir + ", seq " + dir + " LIMIT ?";
    }
    args.emplace_back(static_cast<std::int64_t>(q.limit + 1));
    return sql;
}

Result<ResultsPage> Store::query_results(const ResultsQuery& q) {
    std::vector<SqlValue> args;
    const std::string sql = results_sql(q, args);

    return impl_->read([&](sql::Connection& c) -> Result<ResultsPage> {
        ResultsPage page;
        auto listed = c.each(
            sql,
            [&](const sql::Statement& st) {
                ResultRow row;
                row.seq = st.int64(0);
                row.job_id = st.text(1);
                row.device = st.text(2);
                row.fidelity = st.text(3);
                row.finished_at = st.int64(4);
                row.tags_json = st.text(5);
                row.metrics_json = st.opt_text(6).value_or("{}");
                row.scene_json = st.opt_text(7).value_or("{}");
                row.sweep_id = st.opt_text(8);
                row.sort_key = column_value(st, 9);
                page.items.push_back(std::move(row));
            },
            args);
        if (!listed)
            return listed.take_error();
        if (static_cast<int>(page.items.size()) > q.limit) {
            page.items.pop_back();
            page.next = std::make_pair(page.items.back().sort_key, page.items.back().seq);
        }
        return page;
    });
}

} // namespace sowsim::db
