// Writes a TraceContent as an HDF5 file image in memory (core driver, no backing store).
#include "sowsim/trace/image.hpp"

#include "hdf5_handle.hpp"
#include "image_direct.hpp"

#include <algorithm>
#include <set>

namespace sowsim::trace {
namespace {

using detail::Handle;

// Below this many bytes a dataset lives in its object header: no separate allocation, fewest
// metadata writes. Above kChunkBytes it is chunked and compressed, where the saving pays for
// the deflate time.
constexpr std::uint64_t kCompactBytes = 8 * 1024;
constexpr std::uint64_t kChunkBytes = 64 * 1024;
constexpr std::uint64_t kTargetChunkBytes = 256 * 1024;

Error hdf5_error(const std::string& what, const std::string& path) {
    return Error{
        ErrorCode::io_error, "HDF5 trace writer: " + what + " failed for '" + path + "'", {}};
}

Handle vl_string_type() {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    return type;
}

// HDF5 allocates (and zeroes) a 1 MiB type-conversion buffer per H5Dwrite that converts, as
// the variable-length strings do; 64 KiB keeps that on the heap and out of page faults.
Handle small_buffer_transfer() {
    Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
    H5Pset_buffer(dxpl.get(), 64 * 1024, nullptr, nullptr);
    return dxpl;
}

Handle dataset_creation(H5D_layout_t layout) {
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_layout(dcpl.get(), layout);
    // Modification times would make two traces of the same run differ byte for byte and
    // cost an extra header message each.
    H5Pset_obj_track_times(dcpl.get(), false);
    return dcpl;
}

// Property lists and the scalar dataspace are made once per file: HDF5 looks every property up
// by a hashed name, so making them per dataset was a large share of the write time.
struct Writer {
    hid_t file;
    Handle string_type = vl_string_type();
    Handle transfer = small_buffer_transfer();
    Handle compact = dataset_creation(H5D_COMPACT);
    Handle contiguous = dataset_creation(H5D_CONTIGUOUS);
    Handle scalar = Handle(H5Screate(H5S_SCALAR), H5Sclose);
    Handle group_creation = [] {
        Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
        H5Pset_obj_track_times(gcpl.get(), false);
        return gcpl;
    }();
    std::set<std::string, std::less<>> groups{"/"};

    Result<void> write_attribute(hid_t owner, const Attribute& attribute) {
        hid_t file_type = H5I_INVALID_HID;
        hid_t mem_type = H5I_INVALID_HID;
        const void* buffer = nullptr;
        const char* text = nullptr;
        if (const auto* s = std::get_if<std::string>(&attribute.value)) {
            file_type = mem_type = string_type.get();
            text = s->c_str();
            buffer = &text;
        } else if (const auto* d = std::get_if<double>(&attribute.value)) {
            file_type = H5T_IEEE_F64LE;
            mem_type = H5T_NATIVE_DOUBLE;
            buffer = d;
        } else if (const auto* i = std::get_if<std::int64_t>(&attribute.value)) {
            file_type = H5T_STD_I64LE;
            mem_type = H5T_NATIVE_INT64;
            buffer = i;
        } else {
            file_type = H5T_STD_U64LE;
            mem_type = H5T_NATIVE_UINT64;
            buffer = &std::get<std::uint64_t>(attribute.value);
        }
        Handle attr(H5Acreate2(owner, attribute.name.c_str(), file_type, scalar.get(), H5P_DEFAULT,
                               H5P_DEFAULT),
                    H5Aclose);
        if (!attr.valid() || H5Awrite(attr.get(), mem_type, buffer) < 0)
            return hdf5_error("attribute write", attribute.name);
        return {};
    }

    Result<void> ensure_group(std::string_view path) {
        if (groups.contains(path))
            return {};
        const auto slash = path.rfind('/');
        if (slash != std::string_view::npos && slash > 0) {
            auto parent = ensure_group(path.substr(0, slash));
            if (!parent)
                return parent;
        }
        const std::string name(path);
        Handle group(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, group_creation.get(), H5P_DEFAULT),
                     H5Gclose);
        if (!group.valid())
            return hdf5_error("group create", name);
        groups.insert(name);
        return {};
    }

    Result<void> write_dataset(const DatasetSpec& spec) {
        if (spec.path.size() < 2 || spec.path.front() != '/' || spec.shape.empty() ||
            spec.shape.size() > 2)
            return Error::at(ErrorCode::internal, spec.path, "bad dataset path or shape");
        const auto slash = spec.path.rfind('/');
        if (slash > 0) {
            auto parent = ensure_group(std::string_view(spec.path).substr(0, slash));
            if (!parent)
                return parent;
        }

        std::uint64_t elements = 1;
        for (auto d : spec.shape)
            elements *= d;

        hid_t file_type = H5I_INVALID_HID;
        hid_t mem_type = H5I_INVALID_HID;
        const void* buffer = nullptr;
        std::size_t element_bytes = 8;
        std::size_t provided = 0;
        std::vector<const char*> string_pointers;
        std::visit(
            [&](const auto& values) {
                using V = std::decay_t<decltype(values)>;
                provided = values.size();
                if constexpr (std::is_same_v<V, std::span<const double>>) {
                    file_type = H5T_IEEE_F64LE;
                    mem_type = H5T_NATIVE_DOUBLE;
                    buffer = values.data();
                } else if constexpr (std::is_same_v<V, std::span<const std::int64_t>>) {
                    file_type = H5T_STD_I64LE;
                    mem_type = H5T_NATIVE_INT64;
                    buffer = values.data();
                } else if constexpr (std::is_same_v<V, std::span<const std::int32_t>>) {
                    file_type = H5T_STD_I32LE;
                    mem_type = H5T_NATIVE_INT32;
                    buffer = values.data();
                    element_bytes = 4;
                } else {
                    file_type = mem_type = string_type.get();
                    string_pointers.reserve(values.size());
                    for (const auto& s : values)
                        string_pointers.push_back(s.c_str());
                    buffer = string_pointers.data();
                    element_bytes = 0; // variable length: never compact or chunked
                }
            },
            spec.data);
        if (provided != elements)
            return Error::at(ErrorCode::internal, spec.path, "data size does not match shape");

        std::vector<hsize_t> dims(spec.shape.begin(), spec.shape.end());
        Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     H5Sclose);
        const std::uint64_t bytes = elements * element_bytes;
        hid_t dcpl = contiguous.get();
        Handle chunked;
        if (element_bytes > 0 && elements > 0 && bytes <= kCompactBytes) {
            dcpl = compact.get();
        } else if (element_bytes > 0 && (bytes > kChunkBytes || (spec.compress && elements > 0))) {
            chunked = dataset_creation(H5D_CHUNKED);
            std::vector<hsize_t> chunk = dims;
            const std::uint64_t row_bytes = bytes / dims[0];
            chunk[0] = std::clamp<hsize_t>(
                kTargetChunkBytes / std::max<std::uint64_t>(row_bytes, 1), 1, dims[0]);
            H5Pset_chunk(chunked.get(), static_cast<int>(chunk.size()), chunk.data());
            H5Pset_shuffle(chunked.get());
            H5Pset_deflate(chunked.get(), 1);
            dcpl = chunked.get();
        }
        Handle dataset(H5Dcreate2(file, spec.path.c_str(), file_type, space.get(), H5P_DEFAULT,
                                  dcpl, H5P_DEFAULT),
                       H5Dclose);
        if (!dataset.valid())
            return hdf5_error("dataset create", spec.path);
        if (elements > 0 &&
            H5Dwrite(dataset.get(), mem_type, H5S_ALL, H5S_ALL, transfer.get(), buffer) < 0)
            return hdf5_error("dataset write", spec.path);

        // Every numeric dataset says its units, "" for codes and flags, so readers need not guess.
        if (element_bytes > 0 || !spec.units.empty()) {
            auto r = write_attribute(dataset.get(), {"units", spec.units});
            if (!r)
                return r;
        }
        if (!spec.description.empty()) {
            auto r = write_attribute(dataset.get(), {"description", spec.description});
            if (!r)
                return r;
        }
        for (const auto& attribute : spec.attributes) {
            auto r = write_attribute(dataset.get(), attribute);
            if (!r)
                return r;
        }
        return {};
    }
};

} // namespace

const char* dtype_name(DType dtype) {
    switch (dtype) {
    case DType::f64:
        return "float64";
    case DType::i64:
        return "int64";
    case DType::i32:
        return "int32";
    case DType::str:
        return "string";
    }
    return "float64";
}

DatasetSpec DatasetSpec::f64(std::string path, std::span<const double> values, std::string units,
                             std::string description) {
    return {std::move(path),
            {values.size()},
            values,
            std::move(units),
            std::move(description),
            {},
            false};
}

DatasetSpec DatasetSpec::i64(std::string path, std::span<const std::int64_t> values,
                             std::string units, std::string description) {
    return {std::move(path),
            {values.size()},
            values,
            std::move(units),
            std::move(description),
            {},
            false};
}

DatasetSpec DatasetSpec::i32(std::string path, std::span<const std::int32_t> values,
                             std::string units, std::string description) {
    return {std::move(path),
            {values.size()},
            values,
            std::move(units),
            std::move(description),
            {},
            false};
}

DatasetSpec DatasetSpec::strings(std::string path, std::vector<std::string> values,
                                 std::string description) {
    const std::uint64_t n = values.size();
    return {std::move(path), {n}, std::move(values), {}, std::move(description), {}, false};
}

DatasetSpec DatasetSpec::f64_matrix(std::string path, std::span<const double> values,
                                    std::uint64_t rows, std::uint64_t cols, std::string units,
                                    std::string description) {
    return {std::move(path),        {rows, cols}, values, std::move(units),
            std::move(description), {},           false};
}

Result<std::string> write_image(const TraceContent& content, ImageEncoder encoder) {
    if (encoder != ImageEncoder::library) {
        // Past kChunkBytes the library would chunk and deflate: only it can write that.
        if (detail::direct_writer_fits(content, kChunkBytes))
            return detail::write_image_direct(content);
        if (encoder == ImageEncoder::direct)
            return Error{ErrorCode::invalid_value,
                         "direct HDF5 encoder: the content has a compressed dataset, one over " +
                             std::to_string(kChunkBytes) + " bytes or too many strings",
                         {}};
    }
    detail::silence_hdf5_errors();
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    // 64 KiB growth steps: an analytic trace fits in one or two, so the image is rarely copied.
    H5Pset_fapl_core(fapl.get(), 64 * 1024, 0);
    // The earliest format: HDF5 1.10.8's H5Fget_file_image leaves a stale checksum in the
    // version-2 superblock that newer bounds select (the copy's status flags are cleared after
    // the checksum was taken), so such images do not reopen. Version 0 carries no checksum, and
    // every HDF5 tool reads it.
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18);
    const std::string name = detail::unique_image_name();
    Handle file(H5Fcreate(name.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!file.valid())
        return hdf5_error("file create", name);

    Writer writer{file.get()};
    for (const auto& attribute : content.root_attributes) {
        auto r = writer.write_attribute(file.get(), attribute);
        if (!r)
            return r.take_error();
    }
    for (const auto& spec : content.datasets) {
        auto r = writer.write_dataset(spec);
        if (!r)
            return r.take_error();
    }
    for (const auto& group : content.group_descriptions) {
        auto made = writer.ensure_group(group.name);
        if (!made)
            return made.take_error();
        Handle g(H5Gopen2(file.get(), group.name.c_str(), H5P_DEFAULT), H5Gclose);
        if (!g.valid())
            return hdf5_error("group open", group.name);
        auto r = writer.write_attribute(g.get(), {"description", group.value});
        if (!r)
            return r.take_error();
    }

    for (const auto& ga : content.group_attributes) {
        auto made = writer.ensure_group(ga.group);
        if (!made)
            return made.take_error();
        Handle g(H5Gopen2(file.get(), ga.group.c_str(), H5P_DEFAULT), H5Gclose);
        if (!g.valid())
            return hdf5_error("group open", ga.group);
        auto r = writer.write_attribute(g.get(), ga.attribute);
        if (!r)
            return r.take_error();
    }

    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0)
        return hdf5_error("flush", name);
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size <= 0)
        return hdf5_error("file image size", name);
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size)
        return hdf5_error("file image copy", name);
    return bytes;
}

} // namespace sowsim::trace
