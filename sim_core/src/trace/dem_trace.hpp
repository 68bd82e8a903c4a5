// Private to the trace module: the /dem group of a job trace (dem_trace.cpp).
#pragma once

#include "sowsim/trace/image.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace sowsim::meters {
struct MeterRunRecord;
}

namespace sowsim::trace::detail {

// Owns the columns the DatasetSpecs borrow until write_image has copied them (deques: earlier
// columns stay where they are as more are added).
struct DemColumns {
    std::deque<std::vector<double>> f64;
    std::deque<std::vector<std::int32_t>> i32;
    std::deque<std::vector<std::int64_t>> i64;
    std::vector<double>& new_f64(std::size_t reserve) {
        f64.emplace_back().reserve(reserve);
        return f64.back();
    }
    std::vector<std::int32_t>& new_i32(std::size_t reserve) {
        i32.emplace_back().reserve(reserve);
        return i32.back();
    }
    std::vector<std::int64_t>& new_i64(std::size_t reserve) {
        i64.emplace_back().reserve(reserve);
        return i64.back();
    }
};

// The record's settings as one JSON object {name: text}.
std::string settings_json(const meters::MeterRunRecord& record);

// Adds /dem (attributes, runs, series, events, readings, peaks, frames) for the replicates whose
// record is not null; nothing when all are. replicate_ids[i] is the replicate of records[i].
void add_dem_group(DemColumns& columns, TraceContent& content,
                   const std::vector<const meters::MeterRunRecord*>& records,
                   const std::vector<std::int32_t>& replicate_ids,
                   std::uint64_t frame_budget_bytes);

} // namespace sowsim::trace::detail
