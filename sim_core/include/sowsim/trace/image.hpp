// sowsim::trace — HDF5 traces held as in-memory file images.
//
// This layer knows HDF5 but nothing about seed meters: it turns a list of typed datasets and
// attributes into the bytes of an HDF5 file (core driver, no backing store, so sim_core never
// touches the file system) and reads such bytes back. trace.hpp maps a job's output onto it;
// schemas/trace.md documents the resulting layout. All functions are thread-safe (the Debian
// HDF5 is built thread-safe; calls serialise inside the library).
#pragma once

#include "sowsim/common/result.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sowsim::trace {

// Element types a trace uses. Names are numpy's, so h5py users see what the API says.
enum class DType : std::uint8_t { f64, i64, i32, str };
const char* dtype_name(DType dtype);

using AttributeValue = std::variant<std::string, double, std::int64_t, std::uint64_t>;

struct Attribute {
    std::string name;
    AttributeValue value;
};

// One dataset to write. Numeric data is borrowed (the caller keeps it alive until write_image
// returns); strings are owned. Row-major; `shape` has one or two dimensions.
struct DatasetSpec {
    std::string path; // absolute, e.g. "/spacings/spacing_m"; parent groups are created
    std::vector<std::uint64_t> shape;
    std::variant<std::span<const double>, std::span<const std::int64_t>,
                 std::span<const std::int32_t>, std::vector<std::string>>
        data;
    std::string units;       // attribute "units" (always on numeric data; "" = code or flag)
    std::string description; // attribute "description" when not empty
    std::vector<Attribute> attributes; // further attributes (e.g. "columns" of a matrix)
    // Chunked with shuffle + deflate whenever it is larger than a compact dataset (particle
    // frames: many mid-sized datasets that would otherwise be stored raw).
    bool compress = false;

    static DatasetSpec f64(std::string path, std::span<const double> values, std::string units,
                           std::string description);
    static DatasetSpec i64(std::string path, std::span<const std::int64_t> values,
                           std::string units, std::string description);
    static DatasetSpec i32(std::string path, std::span<const std::int32_t> values,
                           std::string units, std::string description);
    static DatasetSpec strings(std::string path, std::vector<std::string> values,
                               std::string description);
    // rows x cols matrix of doubles, values row-major (values.size() == rows * cols).
    static DatasetSpec f64_matrix(std::string path, std::span<const double> values,
                                  std::uint64_t rows, std::uint64_t cols, std::string units,
                                  std::string description);
};

// An attribute of a group other than the root (the group is created when missing).
struct GroupAttribute {
    std::string group; // absolute path, e.g. "/dem/frames/000003"
    Attribute attribute;
};

struct TraceContent {
    std::vector<Attribute> root_attributes;
    std::vector<Attribute> group_descriptions; // name = group path, value = description string
    std::vector<GroupAttribute> group_attributes;
    std::vector<DatasetSpec> datasets;
};

// How write_image encodes. library: the HDF5 library on the core driver (datasets up to a few
// KiB compact in their object header, mid-sized ones contiguous, large or `compress` ones chunked
// with shuffle + deflate level 1). direct: the same content encoded byte by byte in the earliest
// file format (contiguous datasets, no library calls; an order of magnitude less CPU for the
// small analytic traces); refuses compressed or large datasets. automatic: direct when it fits.
enum class ImageEncoder : std::uint8_t { automatic, library, direct };

// Writes the content as an HDF5 file image.
Result<std::string> write_image(const TraceContent& content,
                                ImageEncoder encoder = ImageEncoder::automatic);

struct DatasetInfo {
    std::string path;
    std::vector<std::uint64_t> shape;
    DType dtype = DType::f64;
};

// Every dataset in the image, depth first in name order.
Result<std::vector<DatasetInfo>> list_datasets(std::string_view image);

// Rows [start, start + count) along the first dimension. count is clamped to what exists; a
// start past the end is invalid_value with FieldError path "/start", a missing dataset
// not_found with path "/path" (the query parameters, written as pointers). Integers come back
// in i64, floats in f64, strings in str; row_width is the product of the remaining dimensions
// (1 for a vector).
struct DatasetSlice {
    std::string path;
    DType dtype = DType::f64;
    std::vector<std::uint64_t> shape;
    std::uint64_t start = 0;
    std::uint64_t count = 0;
    std::uint64_t row_width = 1;
    std::vector<double> f64;
    std::vector<std::int64_t> i64;
    std::vector<std::string> str;
};

Result<DatasetSlice> read_dataset_slice(std::string_view image, std::string_view path,
                                        std::uint64_t start, std::uint64_t count);

// Attributes of the root group (run metadata), in name order.
Result<std::vector<Attribute>> read_root_attributes(std::string_view image);
// Scalar attributes of any group or dataset, in name order; a missing object is not_found.
Result<std::vector<Attribute>> read_attributes(std::string_view image, std::string_view path);

// JSON bodies of GET /v1/jobs/{id}/trace/datasets and .../trace/data, so the server does not
// need to know the element types: {"datasets": [{"path", "shape", "dtype"}]} and
// {"path", "shape", "dtype", "start", "count", "data": [...]} (rows as arrays for 2-D data,
// NaN as null).
std::string datasets_json(const std::vector<DatasetInfo>& datasets);
std::string slice_json(const DatasetSlice& slice);

} // namespace sowsim::trace
