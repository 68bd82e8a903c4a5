// Checkpoints of long DEM jobs (migration 7): the latest one per job, as base64 text in
// job_checkpoints. In the database rather than a file beside the traces so that the lease check
// and the replacement are one transaction (a worker whose lease lapsed cannot overwrite the new
// holder's checkpoint, and no half-written or orphaned file is left), the online backup carries
// it, and a trigger drops it when the job ends. Base64 because the statement layer binds text;
// it costs a third more bytes.
#include "db/store_impl.hpp"

#include <array>
#include <cstdio>

namespace sowsim::db {
namespace {

constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(std::string_view in) {
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const auto v = (static_cast<std::uint32_t>(static_cast<unsigned char>(in[i])) << 16) |
                       (static_cast<std::uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
        for (int s = 18; s >= 0; s -= 6)
            out += kB64[(v >> s) & 63u];
    }
    if (i < in.size()) {
        std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(in[i])) << 16;
        if (i + 1 < in.size())
            v |= static_cast<std::uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8;
        out += kB64[(v >> 18) & 63u];
        out += kB64[(v >> 12) & 63u];
        out += i + 1 < in.size() ? kB64[(v >> 6) & 63u] : '=';
        out += '=';
    }
    return out;
}

std::optional<std::string> base64_decode(std::string_view in) {
    static const std::array<int, 256> table = [] {
        std::array<int, 256> t{};
        t.fill(-1);
        for (int k = 0; k < 64; ++k)
            t[static_cast<unsigned char>(kB64[k])] = k;
        return t;
    }();
    if (in.size() % 4 != 0)
        return std::nullopt;
    std::string out;
    out.reserve(in.size() / 4 * 3);
    for (std::size_t i = 0; i < in.size(); i += 4) {
        int v[4];
        int pad = 0;
        for (int k = 0; k < 4; ++k) {
            const char ch = in[i + static_cast<std::size_t>(k)];
            if (ch == '=' && i + 4 == in.size() && k >= 2) {
                v[k] = 0;
                ++pad;
                continue;
            }
            v[k] = table[static_cast<unsigned char>(ch)];
            if (v[k] < 0 || pad > 0)
                return std::nullopt;
        }
        const std::uint32_t w =
            (static_cast<std::uint32_t>(v[0]) << 18) | (static_cast<std::uint32_t>(v[1]) << 12) |
            (static_cast<std::uint32_t>(v[2]) << 6) | static_cast<std::uint32_t>(v[3]);
        out += static_cast<char>((w >> 16) & 0xff);
        if (pad < 2)
            out += static_cast<char>((w >> 8) & 0xff);
        if (pad < 1)
            out += static_cast<char>(w & 0xff);
    }
    return out;
}

struct Holder {
    std::int64_t seq = 0;
    int attempt = 0;
};

// The job this lease token holds now (leased or running); conflict for a lapsed, released or
// foreign lease, not_found for an unknown job.
Result<Holder> lease_holder(sql::Connection& c, std::string_view job_id,
                            std::string_view lease_token) {
    auto st = c.prepare("SELECT seq, state, attempts, lease_token FROM jobs WHERE id = ?");
    if (!st)
        return st.take_error();
    st->bind(1, job_id);
    if (!st->step()) {
        if (st->failed())
            return st->error();
        return Error::at(ErrorCode::not_found, "/job_id",
                         "no job with id '" + std::string(job_id) + "'");
    }
    const std::string state = st->text(1);
    const auto token = st->opt_text(3);
    if ((state != "leased" && state != "running") || !token || lease_token.empty() ||
        *token != lease_token)
        return Error::at(ErrorCode::conflict, "/lease_token",
                         "job " + std::string(job_id) + " is not held under this lease (state " +
                             state + "): a checkpoint belongs to the job's current lease");
    return Holder{st->int64(0), static_cast<int>(st->int64(2))};
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

} // namespace

Result<CheckpointRecord> Store::save_job_checkpoint(const NewCheckpoint& cp) {
    const Millis now = this->now();
    const std::string data = base64_encode(cp.bytes);
    return impl_->write([&](sql::Connection& c) -> Result<CheckpointRecord> {
        auto holder = lease_holder(c, cp.job_id, cp.lease_token);
        if (!holder)
            return holder.take_error();
        auto st = c.prepare(
            "INSERT INTO job_checkpoints (job_seq, attempt, worker_id, simulated_s, replicate,"
            " replicates_finished, size_bytes, sha256, saved_at, data)"
            " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (job_seq) DO UPDATE SET"
            " attempt = excluded.attempt, worker_id = excluded.worker_id,"
            " simulated_s = excluded.simulated_s, replicate = excluded.replicate,"
            " replicates_finished = excluded.replicates_finished,"
            " size_bytes = excluded.size_bytes, sha256 = excluded.sha256,"
            " saved_at = excluded.saved_at, data = excluded.data");
        if (!st)
            return st.take_error();
        st->bind(1, holder->seq)
            .bind(2, holder->attempt)
            .bind(3, cp.worker_id)
            .bind(4, cp.simulated_s)
            .bind(5, cp.replicate)
            .bind(6, cp.replicates_finished)
            .bind(7, static_cast<std::int64_t>(cp.bytes.size()))
            .bind(8, cp.sha256)
            .bind(9, now)
            .bind(10, data);
        if (auto r = st->run(); !r)
            return r.take_error();
        const std::string detail =
            "{\"attempt\":" + std::to_string(holder->attempt) +
            ",\"worker_id\":" + json_quote(cp.worker_id) +
            ",\"replicate\":" + std::to_string(cp.replicate + 1) +
            ",\"replicates_finished\":" + std::to_string(cp.replicates_finished) +
            ",\"simulated_s\":" + number(cp.simulated_s) +
            ",\"bytes\":" + std::to_string(cp.bytes.size()) + ",\"message\":" +
            json_quote("checkpoint saved at t = " + number(cp.simulated_s) + " s of replicate " +
                       std::to_string(cp.replicate + 1) + " (" +
                       std::to_string(cp.replicates_finished) + " finished)") +
            "}";
        if (auto r = add_event(c, holder->seq, now, "checkpoint_saved", detail); !r)
            return r.take_error();
        CheckpointRecord rec;
        rec.job_id = cp.job_id;
        rec.attempt = holder->attempt;
        rec.worker_id = cp.worker_id;
        rec.simulated_s = cp.simulated_s;
        rec.replicate = cp.replicate;
        rec.replicates_finished = cp.replicates_finished;
        rec.size_bytes = static_cast<std::int64_t>(cp.bytes.size());
        rec.sha256 = cp.sha256;
        rec.saved_at = now;
        return rec;
    });
}

Result<std::optional<CheckpointRecord>>
Store::job_checkpoint(std::string_view job_id, bool with_bytes,
                      std::optional<std::string_view> lease_token) {
    return impl_->read([&](sql::Connection& c) -> Result<std::optional<CheckpointRecord>> {
        if (lease_token)
            if (auto holder = lease_holder(c, job_id, *lease_token); !holder)
                return holder.take_error();
        auto st = c.prepare(std::string("SELECT k.attempt, k.worker_id, k.simulated_s,"
                                        " k.replicate, k.replicates_finished, k.size_bytes,"
                                        " k.sha256, k.saved_at, ") +
                            (with_bytes ? "k.data" : "NULL") +
                            ", j.seq FROM jobs j LEFT JOIN job_checkpoints k ON k.job_seq = j.seq"
                            " WHERE j.id = ?");
        if (!st)
            return st.take_error();
        st->bind(1, job_id);
        if (!st->step()) {
            if (st->failed())
                return st->error();
            return Error::at(ErrorCode::not_found, "/job_id",
                             "no job with id '" + std::string(job_id) + "'");
        }
        if (st->is_null(0))
            return std::optional<CheckpointRecord>();
        CheckpointRecord rec;
        rec.job_id = std::string(job_id);
        rec.attempt = static_cast<int>(st->int64(0));
        rec.worker_id = st->text(1);
        rec.simulated_s = st->real(2);
        rec.replicate = static_cast<int>(st->int64(3));
        rec.replicates_finished = static_cast<int>(st->int64(4));
        rec.size_bytes = st->int64(5);
        rec.sha256 = st->text(6);
        rec.saved_at = st->int64(7);
        if (with_bytes) {
            auto bytes = base64_decode(st->text(8));
            if (!bytes || static_cast<std::int64_t>(bytes->size()) != rec.size_bytes)
                return Error{ErrorCode::internal,
                             "the stored checkpoint of job " + std::string(job_id) +
                                 " does not decode to its recorded size",
                             {}};
            rec.bytes = std::move(*bytes);
        }
        return std::optional<CheckpointRecord>(std::move(rec));
    });
}

Result<void> Store::record_checkpoint_resume(const CheckpointResume& resume) {
    const Millis now = this->now();
    return impl_->write([&](sql::Connection& c) -> Result<void> {
        auto holder = lease_holder(c, resume.job_id, resume.lease_token);
        if (!holder)
            return holder.take_error();
        int from_attempt = 0;
        {
            auto st = c.prepare("SELECT attempt FROM job_checkpoints WHERE job_seq = ?");
            if (!st)
                return st.take_error();
            st->bind(1, holder->seq);
            if (!st->step()) {
                if (st->failed())
                    return st->error();
                return Error::at(ErrorCode::not_found, "/job_id",
                                 "job " + resume.job_id + " has no checkpoint to resume from");
            }
            from_attempt = static_cast<int>(st->int64(0));
        }
        const std::string detail =
            "{\"attempt\":" + std::to_string(holder->attempt) +
            ",\"checkpoint_attempt\":" + std::to_string(from_attempt) +
            ",\"worker_id\":" + json_quote(resume.worker_id) +
            ",\"simulated_s\":" + number(resume.simulated_s) +
            ",\"replicates_finished\":" + std::to_string(resume.replicates_finished) +
            ",\"message\":" +
            json_quote("resumed from checkpoint at t = " + number(resume.simulated_s) + " s (" +
                       std::to_string(resume.replicates_finished) +
                       " replicates finished; saved by attempt " + std::to_string(from_attempt) +
                       ", attempt " + std::to_string(holder->attempt) + " goes on)") +
            "}";
        return add_event(c, holder->seq, now, "resumed_from_checkpoint", detail);
    });
}

} // namespace sowsim::db
