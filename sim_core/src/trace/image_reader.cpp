// Reads HDF5 file images written by write_image (or any HDF5 file held in memory).
#include "sowsim/trace/image.hpp"

#include "hdf5_handle.hpp"

#include <algorithm>
#include <cstring>

namespace sowsim::trace {
namespace detail {

Result<Handle> open_image(std::string_view image) {
    detail::silence_hdf5_errors();
    if (image.size() < 8)
        return Error{ErrorCode::invalid_value, "trace is not an HDF5 file", {}};
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_fapl_core(fapl.get(), 64 * 1024, 0);
    // HDF5 copies the buffer here; the const_cast only satisfies the C signature.
    H5Pset_file_image(fapl.get(), const_cast<char*>(image.data()), image.size());
    const std::string name = detail::unique_image_name();
    Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
    if (!file.valid())
        return Error{ErrorCode::invalid_value, "trace is not an HDF5 file", {}};
    return file;
}

} // namespace detail

namespace {

using detail::Handle;
using detail::open_image;

Result<DType> classify(hid_t type, const std::string& path) {
    switch (H5Tget_class(type)) {
    case H5T_FLOAT:
        return DType::f64;
    case H5T_INTEGER:
        return H5Tget_size(type) <= 4 ? DType::i32 : DType::i64;
    case H5T_STRING:
        return DType::str;
    default:
        return Error::at(ErrorCode::unsupported, "/path",
                         "dataset '" + path + "' has an element type the API does not serve");
    }
}

struct Visit {
    std::vector<DatasetInfo> datasets;
    bool failed = false;
};

herr_t visit_object(hid_t root, const char* name, const H5O_info_t* info, void* data) {
    auto* visit = static_cast<Visit*>(data);
    if (info->type != H5O_TYPE_DATASET)
        return 0;
    Handle dataset(H5Dopen2(root, name, H5P_DEFAULT), H5Dclose);
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    if (!dataset.valid() || !space.valid() || !type.valid()) {
        visit->failed = true;
        return -1;
    }
    DatasetInfo out;
    out.path = std::string("/") + name;
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    if (rank > 0)
        H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    out.shape.assign(dims.begin(), dims.end());
    auto dtype = classify(type.get(), out.path);
    if (!dtype)
        return 0; // listed types only: an odd dataset is skipped, not fatal
    out.dtype = *dtype;
    visit->datasets.push_back(std::move(out));
    return 0;
}

struct AttributeVisit {
    std::vector<Attribute> attributes;
};

herr_t visit_attribute(hid_t owner, const char* name, const H5A_info_t*, void* data) {
    auto* visit = static_cast<AttributeVisit*>(data);
    Handle attr(H5Aopen(owner, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (!attr.valid() || !type.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
        return 0;
    switch (H5Tget_class(type.get())) {
    case H5T_FLOAT: {
        double v = 0;
        if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) >= 0)
            visit->attributes.push_back({name, v});
        break;
    }
    case H5T_INTEGER: {
        if (H5Tget_sign(type.get()) == H5T_SGN_NONE && H5Tget_size(type.get()) == 8) {
            std::uint64_t v = 0;
            if (H5Aread(attr.get(), H5T_NATIVE_UINT64, &v) >= 0)
                visit->attributes.push_back({name, v});
        } else {
            std::int64_t v = 0;
            if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) >= 0)
                visit->attributes.push_back({name, v});
        }
        break;
    }
    case H5T_STRING: {
        if (H5Tis_variable_str(type.get()) > 0) {
            Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
            H5Tset_size(mem.get(), H5T_VARIABLE);
            H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
            char* text = nullptr;
            if (H5Aread(attr.get(), mem.get(), &text) >= 0 && text != nullptr) {
                visit->attributes.push_back({name, std::string(text)});
                H5free_memory(text);
            }
        } else {
            std::string text(H5Tget_size(type.get()), '\0');
            if (H5Aread(attr.get(), type.get(), text.data()) >= 0) {
                text.resize(std::strlen(text.c_str()));
                visit->attributes.push_back({name, std::move(text)});
            }
        }
        break;
    }
    default:
        break;
    }
    return 0;
}

} // namespace

Result<std::vector<DatasetInfo>> list_datasets(std::string_view image) {
    auto file = open_image(image);
    if (!file)
        return file.take_error();
    Visit visit;
    if (H5Ovisit(file->get(), H5_INDEX_NAME, H5_ITER_INC, visit_object, &visit) < 0 || visit.failed)
        return Error{ErrorCode::io_error, "could not list the datasets of the trace", {}};
    return std::move(visit.datasets);
}

Result<std::vector<Attribute>> read_root_attributes(std::string_view image) {
    return read_attributes(image, "/");
}

Result<std::vector<Attribute>> read_attributes(std::string_view image, std::string_view path) {
    auto file = open_image(image);
    if (!file)
        return file.take_error();
    return detail::object_attributes(file->get(), path);
}

namespace detail {

Result<std::vector<Attribute>> object_attributes(hid_t file, std::string_view path) {
    const std::string p(path);
    if (p.empty() || p.front() != '/')
        return Error::at(ErrorCode::invalid_value, "/path", "object path must be absolute");
    Handle object(H5Oopen(file, p.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid())
        return Error::at(ErrorCode::not_found, "/path", "no object '" + p + "' in this trace");
    AttributeVisit visit;
    hsize_t index = 0;
    if (H5Aiterate2(object.get(), H5_INDEX_NAME, H5_ITER_INC, &index, visit_attribute, &visit) < 0)
        return Error{ErrorCode::io_error, "could not read the attributes of '" + p + "'", {}};
    return std::move(visit.attributes);
}

} // namespace detail

Result<DatasetSlice> read_dataset_slice(std::string_view image, std::string_view path,
                                        std::uint64_t start, std::uint64_t count) {
    const std::string p(path);
    if (p.size() < 2 || p.front() != '/' || p.find("//") != std::string::npos ||
        p.find('.') != std::string::npos)
        return Error::at(ErrorCode::invalid_value, "/path",
                         "dataset path must be absolute like /spacings/spacing_m");
    auto file = open_image(image);
    if (!file)
        return file.take_error();
    // H5Dopen2 on a path whose group is missing fails cleanly; H5Lexists would need each level.
    Handle dataset(H5Dopen2(file->get(), p.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset.valid())
        return Error::at(ErrorCode::not_found, "/path", "no dataset '" + p + "' in this trace");
    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    auto dtype = classify(type.get(), p);
    if (!dtype)
        return dtype.take_error();

    DatasetSlice slice;
    slice.path = p;
    slice.dtype = *dtype;
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1)
        return Error::at(ErrorCode::unsupported, "/path", "dataset '" + p + "' is a scalar");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    slice.shape.assign(dims.begin(), dims.end());
    for (std::size_t i = 1; i < dims.size(); ++i)
        slice.row_width *= dims[i];
    if (start > dims[0])
        return Error::at(ErrorCode::invalid_value, "/start",
                         "start " + std::to_string(start) + " is past the dataset's " +
                             std::to_string(dims[0]) + " rows");
    slice.start = start;
    slice.count = std::min<std::uint64_t>(count, dims[0] - start);
    const std::uint64_t elements = slice.count * slice.row_width;
    if (elements == 0)
        return slice;

    std::vector<hsize_t> offset(dims.size(), 0);
    std::vector<hsize_t> extent = dims;
    offset[0] = start;
    extent[0] = slice.count;
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, offset.data(), nullptr, extent.data(),
                        nullptr);
    const hsize_t mem_elements = elements;
    Handle mem_space(H5Screate_simple(1, &mem_elements, nullptr), H5Sclose);

    herr_t status = 0;
    if (slice.dtype == DType::f64) {
        slice.f64.resize(elements);
        status = H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, mem_space.get(), space.get(),
                         H5P_DEFAULT, slice.f64.data());
    } else if (slice.dtype == DType::str) {
        Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mem.get(), H5T_VARIABLE);
        H5Tset_cset(mem.get(), H5T_CSET_UTF8);
        if (H5Tis_variable_str(type.get()) <= 0)
            return Error::at(ErrorCode::unsupported, "/path",
                             "fixed-length string dataset '" + p + "' is not served");
        std::vector<char*> texts(elements, nullptr);
        status = H5Dread(dataset.get(), mem.get(), mem_space.get(), space.get(), H5P_DEFAULT,
                         texts.data());
        if (status >= 0) {
            slice.str.reserve(elements);
            for (char* t : texts)
                slice.str.emplace_back(t != nullptr ? t : "");
            H5Dvlen_reclaim(mem.get(), mem_space.get(), H5P_DEFAULT, texts.data());
        }
    } else {
        slice.i64.resize(elements);
        status = H5Dread(dataset.get(), H5T_NATIVE_INT64, mem_space.get(), space.get(), H5P_DEFAULT,
                         slice.i64.data());
    }
    if (status < 0)
        return Error::at(ErrorCode::io_error, "/path", "could not read dataset '" + p + "'");
    return slice;
}

} // namespace sowsim::trace
