#include "bench_scenes.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

namespace sowsim::bench {

const std::vector<SceneSpec>& scene_table() {
    // dt = 0.2 T_R (mono d = 4.0 mm; poly d_min = 3.5 mm) and step counts exactly as run.sh passes
    // them.
    static const std::vector<SceneSpec> table = {
        {"settle_mono_5000", SceneKind::settle, "settle_mono_5000.csv", "", 1.1687e-5, 17113, 68448,
         0.084, 0.084},
        {"settle_mono_20000", SceneKind::settle, "settle_mono_20000.csv", "", 1.1687e-5, 17113,
         17113, 0.084, 0.336},
        {"settle_poly_5000", SceneKind::settle, "settle_poly_5000.csv", "", 1.0226e-5, 19557, 78227,
         0.084, 0.084},
        {"drum_5000", SceneKind::drum, "drum_5000.csv", "drum_5000.stl", 1.1687e-5, 21390, 64171,
         0.084, 0.084},
        {"drum_20000", SceneKind::drum, "drum_20000.csv", "drum_20000.stl", 1.1687e-5, 21390, 21390,
         0.084, 0.336},
        // settle_mono_5000's state with 4-sphere clumps (20000 spheres): dt = 0.2 T_R of the 1 mm
        // component (T_R = 2.921884e-5 s, half that of the 2 mm sphere), 0.2 s of fall and 0.1 s
        // of bed; run_vs_liggghts.sh shortens both with STEPS1/STEPS2 like the other scenes
        {"settle_clump_5000", SceneKind::settle, "settle_mono_5000.csv", "", 5.8438e-6, 34226,
         17113, 0.084, 0.084, 4},
    };
    return table;
}

std::optional<SceneSpec> find_scene(std::string_view name) {
    for (const auto& s : scene_table())
        if (s.name == name)
            return s;
    return std::nullopt;
}

namespace {
bool parse_double(std::string_view field, double& v) {
    const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
    return r.ec == std::errc{} && r.ptr == field.data() + field.size();
}
} // namespace

bool parse_initial_csv(std::string_view text, std::vector<InitialParticle>& out,
                       std::string& error) {
    out.clear();
    std::size_t pos = 0;
    long line_no = 0;
    bool header = true;
    while (pos < text.size()) {
        auto end = text.find('\n', pos);
        if (end == std::string_view::npos)
            end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
        if (line.empty())
            continue;
        if (header) {
            header = false;
            if (line.rfind("id,", 0) == 0)
                continue;
        }
        double v[6];
        std::size_t start = 0;
        for (int k = 0; k < 6; ++k) {
            const auto comma = line.find(',', start);
            const auto field = line.substr(
                start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
            if (!parse_double(field, v[k]) || (k < 5 && comma == std::string_view::npos)) {
                error = "line " + std::to_string(line_no) + ": expected id,diameter,density,x,y,z";
                return false;
            }
            start = comma + 1;
        }
        out.push_back({static_cast<long>(v[0]), v[1], v[2], v[3], v[4], v[5]});
    }
    if (out.empty()) {
        error = "no particles";
        return false;
    }
    return true;
}

bool read_file(const std::string& path, std::string& bytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return false;
    std::ostringstream buf;
    buf << in.rdbuf();
    bytes = buf.str();
    return true;
}

} // namespace sowsim::bench
