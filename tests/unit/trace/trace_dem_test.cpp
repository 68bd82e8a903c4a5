// The /dem group of a job trace and its XDMF sidecar, from a JobOutput whose replicates carry
// hand-built DEM run records (meters::MeterRunRecord): every documented dataset present with its
// documented shape, values read back through sowsim::trace, frame thinning under the budget, and
// an XDMF whose every HDF DataItem names a dataset of the file with the stated dimensions.
#include "sowsim/analytic/simulate.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/trace/trace.hpp"
#include "sowsim/trace/xdmf.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace sowsim::trace {
namespace {

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Documented /dem dataset paths ("<n>" stands for a frame number).
std::set<std::string> documented_dem_datasets() {
    const std::string md = read_text(std::string(SOWSIM_SOURCE_DIR) + "/schemas/trace.md");
    std::set<std::string> out;
    const std::regex row(R"(^\| `(/dem/[^`]+)` \|)", std::regex::multiline);
    for (auto it = std::sregex_iterator(md.begin(), md.end(), row); it != std::sregex_iterator();
         ++it)
        out.insert((*it)[1]);
    return out;
}

std::string generic(const std::string& path) {
    static const std::regex frame(R"(^/dem/frames/[0-9]{6}/)");
    return std::regex_replace(path, frame, "/dem/frames/<n>/");
}

using Vec3 = dem::Vec3;

Vec3 v3(double x, double y, double z) {
    return Vec3(x, y, z);
}

// A record whose every number is a function of (replicate, row), so read-back can check it.
meters::MeterRunRecord make_record(int rep, int frames = 3, int particles = 4) {
    meters::MeterRunRecord m;
    const int n_events = 5 + rep;
    for (int k = 0; k < n_events; ++k) {
        meters::SeedEvent e;
        e.kind = k % 4 == 3 ? meters::SeedEventKind::removed : meters::SeedEventKind::released;
        e.time_s = 0.1 * (k + 1) + 0.01 * rep;
        e.body = static_cast<std::uint32_t>(10 + k + 100 * rep);
        e.pocket = k % 3;
        e.pocket_pass = k / 3;
        e.position_m = v3(1e-3 * k, 2e-3 * k, -1e-3 * k - rep);
        e.velocity_m_s = v3(0.1 * k, 0.0, -1.0 - rep);
        e.zone_angle_rad = 0.25 * k + rep;
        if (k == 1) { // crushed against a part; k == 2: against another seed
            e.kind = meters::SeedEventKind::crushed;
            e.partner_part = 1;
            e.partner_overlap = 0.26;
        } else if (k == 2) {
            e.kind = meters::SeedEventKind::crushed;
            e.partner_body = 7 + rep;
            e.partner_overlap = 0.251;
        }
        m.events.push_back(e);
    }
    for (int k = 0; k < 6; ++k)
        m.readings.push_back({0.05 * k, k % 3, k / 3, (k + rep) % 3});
    for (int k = 0; k < 4; ++k)
        m.peaks.push_back({static_cast<std::uint32_t>(10 + k), 0.5 * (k + 1)});
    m.damage_force_threshold_n = 1.2;
    m.seeds_over_damage_threshold = 2;
    for (int k = 0; k < 10; ++k) {
        meters::SeriesSample s;
        s.time_s = 0.01 * k;
        s.seeds_in_box = 20 - k;
        s.seeds_total = 25 - k;
        s.shaft_torque_nm = 0.01 * k + rep;
        s.shaft_power_w = 0.02 * k;
        s.kinetic_energy_j = 1e-4 * k;
        s.rotor_omega_rad_s = 2.5;
        m.series.push_back(s);
    }
    for (int f = 0; f < frames; ++f) {
        meters::ParticleFrame fr;
        fr.time_s = 0.2 * f + 0.001 * rep;
        const int n = particles + f;
        for (int i = 0; i < n; ++i) {
            fr.body.push_back(static_cast<std::uint32_t>(i + 1000 * rep));
            fr.clump_template.push_back(i % 2);
            fr.x.push_back(1e-3 * i);
            fr.y.push_back(2e-3 * i + f);
            fr.z.push_back(-3e-3 * i);
            const double a = 0.1 * i;
            fr.qw.push_back(std::cos(a));
            fr.qx.push_back(0.0);
            fr.qy.push_back(0.0);
            fr.qz.push_back(std::sin(a));
            fr.vx.push_back(0.5);
            fr.vy.push_back(-0.25 * f);
            fr.vz.push_back(static_cast<double>(i));
            fr.radius_m.push_back(4e-3 + 1e-5 * i);
        }
        meters::PartPose disc{"disc", v3(0, 0, 0),
                              dem::Quat(Eigen::AngleAxisd(0.3 * f, Vec3::UnitZ()))};
        meters::PartPose hopper{"hopper", v3(0, 0, 0.001 * f), dem::Quat::Identity()};
        fr.parts = {disc, hopper};
        m.frames.push_back(std::move(fr));
    }
    m.seeds_inserted = 30 + rep;
    m.seeds_released = 4;
    m.seeds_removed = 1;
    m.seeds_in_box_at_end = m.seeds_inserted - 5;
    m.simulated_s = 1.5;
    m.steps = 150000 + rep;
    m.particle_steps = 3000000;
    m.max_particles = 31;
    m.dt_s = 1e-5;
    m.rayleigh_time_s = 5e-5;
    m.cpu_s = 2.0;
    m.wall_s = 1.1;
    m.settings = {{"spheres_per_seed", "1"}, {"left_out", "frame: carries no seed"}};
    return m;
}

struct DemJob {
    scene::JobSpec spec;
    runner::JobOutput output;
    std::string result;
};

// A hand-built JobOutput as the worker hands it to write_trace: real analytic replicates of the
// example (the analytic-shaped tables) with a DEM run record on each.
DemJob dem_job(int frames = 3, int particles = 4) {
    const auto doc =
        read_text(std::string(SOWSIM_SOURCE_DIR) + "/schemas/examples/cell_wheel_ginseng.json");
    auto spec = scene::parse_job_document(doc);
    EXPECT_TRUE(spec.ok());
    DemJob job{std::move(*spec), {}, "{\"schema_version\":1}"};
    runner::JobOutput& out = job.output;
    out.device = job.spec.device;
    out.device_name = job.spec.device_name;
    out.fidelity_name = job.spec.fidelity_name;
    out.seed = job.spec.seed;
    out.replicates = 2;
    for (int r = 0; r < 2; ++r) {
        auto rep = analytic::simulate_replicate(job.spec.scene.analytic, job.spec.seed, r);
        EXPECT_TRUE(rep.ok()) << (rep.ok() ? "" : rep.error().message);
        runner::ReplicateResult result;
        result.output = std::move(*rep);
        result.dem = make_record(r, frames, particles);
        out.replicate_results.push_back(std::move(result));
    }
    out.theoretical_spacing_m = out.replicate_results[0].output.theoretical_spacing_m;
    out.level_settings = {{"spheres_per_seed", "", 1.0}, {"parts_modelled", "rotor, hopper", 0.0}};
    return job;
}

std::map<std::string, DatasetInfo> datasets_of(const std::string& image) {
    auto list = list_datasets(image);
    EXPECT_TRUE(list.ok());
    std::map<std::string, DatasetInfo> out;
    if (list.ok())
        for (const auto& d : *list)
            out[d.path] = d;
    return out;
}

std::map<std::string, AttributeValue> attributes_of(const std::string& image,
                                                    const std::string& path) {
    auto a = read_attributes(image, path);
    EXPECT_TRUE(a.ok()) << path;
    std::map<std::string, AttributeValue> out;
    if (a.ok())
        for (const auto& x : *a)
            out[x.name] = x.value;
    return out;
}

DatasetSlice slice(const std::string& image, const std::string& path) {
    auto s = read_dataset_slice(image, path, 0, 1u << 30);
    EXPECT_TRUE(s.ok()) << path << ": " << (s.ok() ? "" : s.error().message);
    return s.ok() ? *s : DatasetSlice{};
}

TEST(TraceDem, EveryDocumentedDemDatasetIsWrittenAndNothingElse) {
    const auto job = dem_job();
    auto image = write_trace(job.spec, job.output, job.result);
    ASSERT_TRUE(image.ok()) << image.error().message;
    const auto present = datasets_of(*image);
    const auto documented = documented_dem_datasets();
    ASSERT_GE(documented.size(), 45u);
    std::set<std::string> seen;
    for (const auto& [path, info] : present) {
        if (path.rfind("/dem/", 0) != 0)
            continue;
        const std::string g = generic(path);
        EXPECT_TRUE(documented.contains(g)) << "undocumented " << path;
        seen.insert(g);
    }
    for (const auto& p : documented)
        EXPECT_TRUE(seen.contains(p)) << "documented but not written: " << p;
    // 3 frames per replicate, 2 replicates, numbered 000000..000005.
    for (int n = 0; n < 6; ++n) {
        char g[64];
        std::snprintf(g, sizeof g, "/dem/frames/%06d/positions_m", n);
        EXPECT_TRUE(present.contains(g)) << g;
    }
    EXPECT_FALSE(present.contains("/dem/frames/000006/positions_m"));
}

TEST(TraceDem, ValuesReadBackAsRecorded) {
    const auto job = dem_job();
    auto image = write_trace(job.spec, job.output, job.result);
    ASSERT_TRUE(image.ok()) << image.error().message;
    const auto& r0 = *job.output.replicate_results[0].dem;
    const auto& r1 = *job.output.replicate_results[1].dem;
    const std::size_t n_ev = r0.events.size() + r1.events.size();
    const auto present = datasets_of(*image);
    ASSERT_EQ(present.at("/dem/events/position_m").shape, (std::vector<std::uint64_t>{n_ev, 3}));
    EXPECT_EQ(present.at("/dem/events/kind").dtype, DType::i32);
    EXPECT_EQ(present.at("/dem/events/body").dtype, DType::i64);

    const auto kind = slice(*image, "/dem/events/kind");
    const auto time = slice(*image, "/dem/events/time_s");
    const auto body = slice(*image, "/dem/events/body");
    const auto pass = slice(*image, "/dem/events/pass");
    const auto pos = slice(*image, "/dem/events/position_m");
    const auto vel = slice(*image, "/dem/events/velocity_m_s");
    const auto rep = slice(*image, "/dem/events/replicate");
    const auto zone = slice(*image, "/dem/events/zone_angle_rad");
    const auto partner_part = slice(*image, "/dem/events/partner_part");
    const auto partner_body = slice(*image, "/dem/events/partner_body");
    const auto partner_overlap = slice(*image, "/dem/events/partner_overlap");
    ASSERT_EQ(kind.count, n_ev);
    ASSERT_EQ(partner_part.count, n_ev);
    ASSERT_EQ(pos.row_width, 3u);
    std::size_t row = 0;
    for (const auto* rec : {&r0, &r1})
        for (const auto& e : rec->events) {
            EXPECT_EQ(kind.i64[row], static_cast<std::int64_t>(e.kind));
            EXPECT_EQ(time.f64[row], e.time_s);
            EXPECT_EQ(body.i64[row], static_cast<std::int64_t>(e.body));
            EXPECT_EQ(pass.i64[row], e.pocket_pass);
            for (int c = 0; c < 3; ++c) {
                EXPECT_EQ(pos.f64[3 * row + c], e.position_m[c]);
                EXPECT_EQ(vel.f64[3 * row + c], e.velocity_m_s[c]);
            }
            EXPECT_EQ(rep.i64[row], rec == &r0 ? 0 : 1);
            EXPECT_EQ(zone.f64[row], e.zone_angle_rad);
            EXPECT_EQ(partner_part.i64[row], e.partner_part);
            EXPECT_EQ(partner_body.i64[row], e.partner_body);
            EXPECT_EQ(partner_overlap.f64[row], e.partner_overlap);
            ++row;
        }

    const auto torque = slice(*image, "/dem/series/shaft_torque_nm");
    ASSERT_EQ(torque.count, r0.series.size() + r1.series.size());
    EXPECT_EQ(torque.f64[r0.series.size() + 3], r1.series[3].shaft_torque_nm);
    const auto seeds = slice(*image, "/dem/readings/seeds");
    ASSERT_EQ(seeds.count, 12u);
    EXPECT_EQ(seeds.i64[7], r1.readings[1].seeds);

    // Peaks: forces 0.5, 1, 1.5, 2 N against 1.2 N -> the last two are over.
    const auto over = slice(*image, "/dem/peaks/over_threshold");
    ASSERT_EQ(over.count, 8u);
    EXPECT_EQ((std::vector<std::int64_t>(over.i64.begin(), over.i64.begin() + 4)),
              (std::vector<std::int64_t>{0, 0, 1, 1}));
    auto peak_attributes = attributes_of(*image, "/dem/peaks/max_contact_force_n");
    EXPECT_EQ(std::get<double>(peak_attributes["damage_force_threshold_n"]), 1.2);
    EXPECT_EQ(std::get<std::string>(peak_attributes["units"]), "N");

    // Totals on /dem; the per-replicate table.
    auto dem = attributes_of(*image, "/dem");
    EXPECT_EQ(std::get<std::int64_t>(dem["seeds_inserted"]), 61);
    EXPECT_EQ(std::get<std::int64_t>(dem["seeds_released"]), 8);
    EXPECT_EQ(std::get<std::int64_t>(dem["seeds_conserved"]), 1);
    EXPECT_EQ(std::get<std::int64_t>(dem["steps"]), 300001);
    EXPECT_EQ(std::get<std::int64_t>(dem["replicates"]), 2);
    EXPECT_EQ(std::get<double>(dem["dt_s"]), 1e-5);
    EXPECT_EQ(std::get<std::string>(dem["settings"]),
              "{\"left_out\":\"frame: carries no seed\",\"spheres_per_seed\":\"1\"}");
    const auto steps = slice(*image, "/dem/runs/steps");
    EXPECT_EQ(steps.i64, (std::vector<std::int64_t>{150000, 150001}));
    const auto settings = slice(*image, "/dem/runs/settings");
    ASSERT_EQ(settings.str.size(), 2u);
    EXPECT_NE(settings.str[1].find("carries no seed"), std::string::npos);

    // Frame 4 is replicate 1's second frame: 5 particles, its time, positions and the rotor pose.
    auto frame = attributes_of(*image, "/dem/frames/000004");
    EXPECT_EQ(std::get<double>(frame["time_s"]), r1.frames[1].time_s);
    EXPECT_EQ(std::get<std::int64_t>(frame["replicate"]), 1);
    EXPECT_EQ(std::get<std::int64_t>(frame["particles"]), 5);
    const auto fpos = slice(*image, "/dem/frames/000004/positions_m");
    ASSERT_EQ(fpos.shape, (std::vector<std::uint64_t>{5, 3}));
    EXPECT_EQ(fpos.f64[3 * 2 + 1], r1.frames[1].y[2]);
    const auto quat = slice(*image, "/dem/frames/000004/orientations");
    ASSERT_EQ(quat.shape, (std::vector<std::uint64_t>{5, 4}));
    EXPECT_EQ(quat.f64[4 * 3 + 3], r1.frames[1].qz[3]);
    const auto fbody = slice(*image, "/dem/frames/000004/body");
    EXPECT_EQ(fbody.i64[4], 1004);
    const auto names = slice(*image, "/dem/frames/000004/parts/name");
    EXPECT_EQ(names.str, (std::vector<std::string>{"disc", "hopper"}));
    const auto rot = slice(*image, "/dem/frames/000004/parts/rotation");
    EXPECT_NEAR(rot.f64[3], std::sin(0.15), 1e-15); // disc: 0.3 rad about z, w x y z
    auto frames = attributes_of(*image, "/dem/frames");
    EXPECT_EQ(std::get<std::int64_t>(frames["count"]), 6);
    EXPECT_EQ(std::get<std::int64_t>(frames["stride"]), 1);
}

TEST(TraceDem, AnalyticTraceHasNoDemGroup) {
    auto job = dem_job();
    for (auto& r : job.output.replicate_results)
        r.dem.reset();
    auto image = write_trace(job.spec, job.output, job.result);
    ASSERT_TRUE(image.ok());
    for (const auto& [path, info] : datasets_of(*image))
        EXPECT_NE(path.rfind("/dem", 0), 0u) << path;
    auto xdmf = write_xdmf(*image);
    ASSERT_FALSE(xdmf.ok());
    EXPECT_EQ(xdmf.error().code, ErrorCode::not_found);
}

TEST(TraceDem, FramesAreThinnedUniformlyUnderTheBudget) {
    auto job = dem_job(10, 100);
    TraceInput in;
    in.spec = &job.spec;
    for (const auto& r : job.output.replicate_results) {
        in.replicates.push_back(&r.output);
        in.dem.push_back(&*r.dem);
    }
    // 20 frames of ~100 particles at 100 bytes each ~ 210 kB; a 60 kB budget keeps every 4th.
    in.frame_budget_bytes = 60000;
    auto image = write_trace(in);
    ASSERT_TRUE(image.ok()) << image.error().message;
    auto frames = attributes_of(*image, "/dem/frames");
    EXPECT_EQ(std::get<std::int64_t>(frames["recorded"]), 20);
    EXPECT_EQ(std::get<std::int64_t>(frames["stride"]), 4);
    EXPECT_EQ(std::get<std::int64_t>(frames["count"]), 6); // frames 0, 4, 8 of each replicate
    auto third = attributes_of(*image, "/dem/frames/000002");
    EXPECT_EQ(std::get<double>(third["time_s"]),
              job.output.replicate_results[0].dem->frames[8].time_s);
}

struct DataItem {
    std::vector<std::uint64_t> dims;
    std::string file, path, number_type;
    int precision = 0;
};

std::vector<DataItem> data_items(const std::string& xml) {
    std::vector<DataItem> out;
    const std::regex item(
        R"re(<DataItem Dimensions="([0-9 ]+)" NumberType="(\w+)" Precision="([0-9]+)" Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator();
         ++it) {
        DataItem d;
        std::istringstream dims((*it)[1].str());
        for (std::uint64_t v; dims >> v;)
            d.dims.push_back(v);
        d.number_type = (*it)[2];
        d.precision = std::stoi((*it)[3]);
        d.file = (*it)[4];
        d.path = (*it)[5];
        out.push_back(d);
    }
    return out;
}

TEST(TraceDem, XdmfNamesExistingDatasetsWithTheirDimensions) {
    const auto job = dem_job();
    auto image = write_trace(job.spec, job.output, job.result);
    ASSERT_TRUE(image.ok());
    const auto present = datasets_of(*image);
    for (int replicate = 0; replicate < 2; ++replicate) {
        auto xdmf = write_xdmf(*image, {"run 7.h5", replicate});
        ASSERT_TRUE(xdmf.ok()) << xdmf.error().message;
        EXPECT_NE(xdmf->find("CollectionType=\"Temporal\""), std::string::npos);
        const auto items = data_items(*xdmf);
        // 3 frames x (positions, velocities, radius, clump template, body).
        ASSERT_EQ(items.size(), 15u) << *xdmf;
        for (const auto& d : items) {
            EXPECT_EQ(d.file, "run 7.h5");
            ASSERT_TRUE(present.contains(d.path)) << d.path;
            const auto& info = present.at(d.path);
            EXPECT_EQ(info.shape, d.dims) << d.path;
            EXPECT_EQ(d.number_type, info.dtype == DType::f64 ? "Float" : "Int") << d.path;
            EXPECT_EQ(d.precision, info.dtype == DType::i32 ? 4 : 8) << d.path;
            auto frame = attributes_of(*image, d.path.substr(0, d.path.rfind('/')));
            EXPECT_EQ(std::get<std::int64_t>(frame["replicate"]), replicate) << d.path;
        }
        // Times in frame order, as recorded.
        const std::regex time(R"re(<Time Value="([^"]+)"/>)re");
        std::vector<double> times;
        for (auto it = std::sregex_iterator(xdmf->begin(), xdmf->end(), time);
             it != std::sregex_iterator(); ++it)
            times.push_back(std::stod((*it)[1]));
        const auto& rec = *job.output.replicate_results[static_cast<std::size_t>(replicate)].dem;
        ASSERT_EQ(times.size(), rec.frames.size());
        for (std::size_t k = 0; k < times.size(); ++k)
            EXPECT_EQ(times[k], rec.frames[k].time_s);
    }
    auto missing = write_xdmf(*image, {"t.h5", 5});
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::not_found);
}

// h5py and xml.etree, as a user would: the XDMF parses, each DataItem's dataset exists with its
// dimensions, and frame datasets past the compact size are chunked and deflated.
TEST(TraceDem, XdmfParsesAndLargeFramesAreCompressedForH5py) {
    if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0)
        GTEST_SKIP() << "h5py not installed for /usr/bin/python3";
    const auto job = dem_job(2, 3000);
    auto image = write_trace(job.spec, job.output, job.result);
    ASSERT_TRUE(image.ok());
    auto xdmf = write_xdmf(*image, {"trace.h5", 0});
    ASSERT_TRUE(xdmf.ok());
    const auto dir =
        std::filesystem::temp_directory_path() / ("sowsim-xdmf-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "trace.h5", std::ios::binary) << *image;
    std::ofstream(dir / "trace.xdmf") << *xdmf;
    std::ofstream(dir / "check.py") << R"py(
import h5py, sys, os, xml.etree.ElementTree as ET
d = sys.argv[1]
root = ET.parse(os.path.join(d, "trace.xdmf")).getroot()
assert root.tag == "Xdmf" and root.get("Version") == "3.0", root.tag
coll = root.find("Domain/Grid")
assert coll.get("CollectionType") == "Temporal"
f = h5py.File(os.path.join(d, "trace.h5"), "r")
n = 0
for grid in coll.findall("Grid"):
    assert grid.find("Topology").get("TopologyType") == "Polyvertex"
    for item in grid.iter("DataItem"):
        name, path = item.text.strip().split(":", 1)
        assert name == "trace.h5", name
        dims = tuple(int(x) for x in item.get("Dimensions").split())
        assert f[path].shape == dims, (path, f[path].shape, dims)
        n += 1
assert n == 10, n
p = f["/dem/frames/000000/positions_m"]
assert p.compression == "gzip" and p.shuffle and p.chunks is not None, (p.compression, p.chunks)
assert f["/dem/frames/000000"].attrs["particles"] == 3000
print("xdmf + h5py ok")
)py";
    const int rc = std::system(
        ("/usr/bin/python3 " + (dir / "check.py").string() + " " + dir.string()).c_str());
    std::filesystem::remove_all(dir);
    EXPECT_EQ(rc, 0);
}

} // namespace
} // namespace sowsim::trace
