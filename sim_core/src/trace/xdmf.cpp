// The XDMF 3 sidecar of a trace's particle frames, generated from the HDF5 image itself.
#include "sowsim/trace/xdmf.hpp"

#include "hdf5_handle.hpp"

#include <cstdio>
#include <vector>

namespace sowsim::trace {
namespace {

using detail::Handle;

std::string xml_escape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
}

struct DatasetShape {
    bool present = false;
    std::vector<hsize_t> dims;
    H5T_class_t type_class = H5T_NO_CLASS;
    std::size_t type_size = 0;
};

DatasetShape shape_of(hid_t file, const std::string& path) {
    DatasetShape s;
    if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0)
        return s;
    Handle dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset.valid())
        return s;
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1)
        return s;
    s.dims.resize(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), s.dims.data(), nullptr);
    s.type_class = H5Tget_class(type.get());
    s.type_size = H5Tget_size(type.get());
    s.present = true;
    return s;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
    std::string out;
    for (std::size_t i = 0; i < dims.size(); ++i) {
        if (i > 0)
            out += ' ';
        out += std::to_string(dims[i]);
    }
    return out;
}

// One HDF DataItem: XDMF names the element type as NumberType + Precision (bytes).
std::string data_item(const std::string& h5_ref, const DatasetShape& s, const char* indent) {
    const char* number = s.type_class == H5T_FLOAT ? "Float" : "Int";
    return std::string(indent) + "<DataItem Dimensions=\"" + dims_text(s.dims) +
           "\" NumberType=\"" + number + "\" Precision=\"" + std::to_string(s.type_size) +
           "\" Format=\"HDF\">" + xml_escape(h5_ref) + "</DataItem>\n";
}

double number_of(const std::vector<Attribute>& attributes, const char* name, double fallback) {
    for (const auto& a : attributes) {
        if (a.name != name)
            continue;
        if (const auto* d = std::get_if<double>(&a.value))
            return *d;
        if (const auto* i = std::get_if<std::int64_t>(&a.value))
            return static_cast<double>(*i);
        if (const auto* u = std::get_if<std::uint64_t>(&a.value))
            return static_cast<double>(*u);
    }
    return fallback;
}

std::string format_time(double t) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", t);
    return buf;
}

} // namespace

Result<std::string> write_xdmf(std::string_view image, const XdmfOptions& options) {
    auto file = detail::open_image(image);
    if (!file)
        return file.take_error();
    const hid_t f = file->get();
    if (H5Lexists(f, "/dem", H5P_DEFAULT) <= 0 || H5Lexists(f, "/dem/frames", H5P_DEFAULT) <= 0)
        return Error{ErrorCode::not_found,
                     "this trace has no particle frames (/dem/frames): the job ran at a level "
                     "without DEM or recorded no snapshots",
                     {}};
    Handle frames(H5Gopen2(f, "/dem/frames", H5P_DEFAULT), H5Gclose);
    std::vector<std::string> names;
    hsize_t index = 0;
    if (!frames.valid() ||
        H5Literate(frames.get(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, &names) < 0)
        return Error{ErrorCode::io_error, "could not list /dem/frames of the trace", {}};

    const std::string h5 = options.h5_file.empty() ? std::string("trace.h5") : options.h5_file;
    std::string grids;
    int frames_written = 0;
    for (const auto& name : names) {
        const std::string g = "/dem/frames/" + name;
        auto attributes = detail::object_attributes(f, g);
        if (!attributes)
            continue; // not a group of ours
        if (static_cast<int>(number_of(*attributes, "replicate", -1.0)) != options.replicate)
            continue;
        const DatasetShape pos = shape_of(f, g + "/positions_m");
        if (!pos.present || pos.dims.size() != 2 || pos.dims[1] != 3 || pos.dims[0] == 0)
            continue; // an empty frame has nothing to draw (XDMF cannot size a 0-point grid)
        const std::string n = std::to_string(pos.dims[0]);
        grids += "      <Grid Name=\"frame_" + xml_escape(name) + "\" GridType=\"Uniform\">\n";
        grids += "        <Time Value=\"" + format_time(number_of(*attributes, "time_s", 0.0)) +
                 "\"/>\n";
        grids += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n +
                 "\" NodesPerElement=\"1\"/>\n";
        grids += "        <Geometry GeometryType=\"XYZ\">\n";
        grids += data_item(h5 + ":" + g + "/positions_m", pos, "          ");
        grids += "        </Geometry>\n";
        // Per-seed attributes of the same length; a vector needs 3 columns.
        struct Field {
            const char* dataset;
            const char* name;
            const char* type;
            std::size_t columns;
        };
        for (const Field& field : {Field{"velocities_m_s", "velocity_m_s", "Vector", 3},
                                   Field{"radius_m", "radius_m", "Scalar", 0},
                                   Field{"clump_template", "clump_template", "Scalar", 0},
                                   Field{"body", "body", "Scalar", 0}}) {
            const DatasetShape s = shape_of(f, g + "/" + field.dataset);
            if (!s.present || s.dims[0] != pos.dims[0])
                continue;
            if (field.columns == 0 ? s.dims.size() != 1
                                   : (s.dims.size() != 2 || s.dims[1] != field.columns))
                continue;
            grids += std::string("        <Attribute Name=\"") + field.name +
                     "\" AttributeType=\"" + field.type + "\" Center=\"Node\">\n";
            grids += data_item(h5 + ":" + g + "/" + field.dataset, s, "          ");
            grids += "        </Attribute>\n";
        }
        grids += "      </Grid>\n";
        ++frames_written;
    }
    if (frames_written == 0)
        return Error::at(ErrorCode::not_found, "/replicate",
                         "the trace has no non-empty particle frame of replicate " +
                             std::to_string(options.replicate));

    std::string out = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
                      "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
                      "  <Domain>\n";
    out += "    <Grid Name=\"seeds_replicate_" + std::to_string(options.replicate) +
           "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    out += grids;
    out += "    </Grid>\n  </Domain>\n</Xdmf>\n";
    return out;
}

} // namespace sowsim::trace
