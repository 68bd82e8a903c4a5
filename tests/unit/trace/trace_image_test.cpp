// The HDF5 image layer on synthetic data: round trips, layouts, errors, speed, and h5py.
#include "sowsim/trace/image.hpp"

#include <gtest/gtest.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

namespace sowsim::trace {
namespace {

// Thread CPU time, so the budget checks hold on a machine shared with other builds.
double thread_cpu_us() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

struct Synthetic {
    std::vector<double> spacing_m;
    std::vector<std::int32_t> replicate;
    std::vector<std::int64_t> seeds;
    std::vector<double> matrix;
    TraceContent content;

    explicit Synthetic(std::size_t n) {
        spacing_m.resize(n);
        replicate.resize(n);
        seeds.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            spacing_m[i] = 0.04 + 1e-4 * static_cast<double>(i % 97);
            replicate[i] = static_cast<std::int32_t>(i % 3);
            seeds[i] = static_cast<std::int64_t>(i % 4) - 1; // -1 exercises the sign
        }
        matrix = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
        content.root_attributes = {{"device", std::string("cell_wheel")},
                                   {"seed", std::uint64_t{18446744073709551615ULL}},
                                   {"replicates", std::int64_t{-3}},
                                   {"theoretical_spacing_m", 0.04}};
        content.group_descriptions = {{"/spacings", std::string("seed spacings")}};
        content.datasets.push_back(DatasetSpec::f64("/spacings/spacing_m", spacing_m, "m", "gap"));
        content.datasets.push_back(DatasetSpec::i32("/spacings/replicate", replicate, "", ""));
        content.datasets.push_back(DatasetSpec::i64("/releases/seeds", seeds, "1", "seeds"));
        content.datasets.push_back(
            DatasetSpec::strings("/indices/metric", {"qualified_pct", "miss_pct", "é"}, ""));
        auto m = DatasetSpec::f64_matrix("/indices/per_replicate", matrix, 3, 4, "", "");
        m.attributes.push_back({"columns", std::string("a,b,c,d")});
        content.datasets.push_back(std::move(m));
        content.datasets.push_back(DatasetSpec::f64("/empty/values", {}, "s", ""));
    }
};

std::string write_or_die(const TraceContent& content) {
    auto image = write_image(content);
    EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().message);
    return image.ok() ? *image : std::string();
}

TEST(TraceImage, StartsWithHdf5Signature) {
    Synthetic s(100);
    const auto image = write_or_die(s.content);
    ASSERT_GT(image.size(), 8u);
    EXPECT_EQ(image.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));
}

TEST(TraceImage, ListsEveryDatasetWithShapeAndType) {
    Synthetic s(100);
    auto list = list_datasets(write_or_die(s.content));
    ASSERT_TRUE(list.ok());
    std::vector<std::string> paths;
    for (const auto& d : *list)
        paths.push_back(d.path);
    std::vector<std::string> expected = {"/empty/values",          "/indices/metric",
                                         "/indices/per_replicate", "/releases/seeds",
                                         "/spacings/replicate",    "/spacings/spacing_m"};
    EXPECT_EQ(paths, expected);
    auto find = [&](const std::string& p) {
        return *std::find_if(list->begin(), list->end(), [&](auto& d) { return d.path == p; });
    };
    EXPECT_EQ(find("/indices/per_replicate").shape, (std::vector<std::uint64_t>{3, 4}));
    EXPECT_EQ(find("/spacings/replicate").dtype, DType::i32);
    EXPECT_EQ(find("/releases/seeds").dtype, DType::i64);
    EXPECT_EQ(find("/indices/metric").dtype, DType::str);
    EXPECT_EQ(find("/empty/values").shape, (std::vector<std::uint64_t>{0}));
}

TEST(TraceImage, SlicesRoundTripExactly) {
    Synthetic s(1000);
    const auto image = write_or_die(s.content);
    auto slice = read_dataset_slice(image, "/spacings/spacing_m", 10, 5);
    ASSERT_TRUE(slice.ok());
    EXPECT_EQ(slice->count, 5u);
    ASSERT_EQ(slice->f64.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i)
        EXPECT_EQ(slice->f64[i], s.spacing_m[10 + i]);

    auto seeds = read_dataset_slice(image, "/releases/seeds", 0, 4);
    ASSERT_TRUE(seeds.ok());
    EXPECT_EQ(seeds->i64, (std::vector<std::int64_t>{-1, 0, 1, 2}));

    auto tail = read_dataset_slice(image, "/spacings/replicate", 998, 100); // clamped
    ASSERT_TRUE(tail.ok());
    EXPECT_EQ(tail->count, 2u);
    EXPECT_EQ(tail->i64, (std::vector<std::int64_t>{998 % 3, 999 % 3}));

    auto rows = read_dataset_slice(image, "/indices/per_replicate", 1, 2);
    ASSERT_TRUE(rows.ok());
    EXPECT_EQ(rows->row_width, 4u);
    EXPECT_EQ(rows->f64, (std::vector<double>{5, 6, 7, 8, 9, 10, 11, 12}));

    auto names = read_dataset_slice(image, "/indices/metric", 0, 10);
    ASSERT_TRUE(names.ok());
    EXPECT_EQ(names->str, (std::vector<std::string>{"qualified_pct", "miss_pct", "é"}));
}

TEST(TraceImage, LargeDatasetsAreChunkedAndStillExact) {
    Synthetic s(200000); // 1.6 MB of doubles: the chunked + deflate path
    const auto image = write_or_die(s.content);
    // Shuffle + deflate on this periodic pattern must shrink the file well below the raw size.
    EXPECT_LT(image.size(), 200000u * 8u / 2u);
    auto slice = read_dataset_slice(image, "/spacings/spacing_m", 150000, 40000);
    ASSERT_TRUE(slice.ok());
    ASSERT_EQ(slice->f64.size(), 40000u);
    for (std::size_t i = 0; i < slice->f64.size(); ++i)
        ASSERT_EQ(slice->f64[i], s.spacing_m[150000 + i]);
}

TEST(TraceImage, RootAttributesRoundTrip) {
    Synthetic s(10);
    auto attributes = read_root_attributes(write_or_die(s.content));
    ASSERT_TRUE(attributes.ok());
    ASSERT_EQ(attributes->size(), 4u); // name order
    EXPECT_EQ((*attributes)[0].name, "device");
    EXPECT_EQ(std::get<std::string>((*attributes)[0].value), "cell_wheel");
    EXPECT_EQ(std::get<std::int64_t>((*attributes)[1].value), -3);
    EXPECT_EQ(std::get<std::uint64_t>((*attributes)[2].value), 18446744073709551615ULL);
    EXPECT_EQ(std::get<double>((*attributes)[3].value), 0.04);
}

TEST(TraceImage, ErrorsNameTheParameter) {
    Synthetic s(10);
    const auto image = write_or_die(s.content);
    auto missing = read_dataset_slice(image, "/nope/x", 0, 1);
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::not_found);
    ASSERT_EQ(missing.error().fields.size(), 1u);
    EXPECT_EQ(missing.error().fields[0].path, "/path");

    auto group = read_dataset_slice(image, "/spacings", 0, 1);
    EXPECT_FALSE(group.ok());
    auto relative = read_dataset_slice(image, "spacings/spacing_m", 0, 1);
    EXPECT_FALSE(relative.ok());

    auto past = read_dataset_slice(image, "/spacings/spacing_m", 11, 1);
    ASSERT_FALSE(past.ok());
    EXPECT_EQ(past.error().fields[0].path, "/start");
    auto at_end = read_dataset_slice(image, "/spacings/spacing_m", 10, 5);
    ASSERT_TRUE(at_end.ok());
    EXPECT_EQ(at_end->count, 0u);

    EXPECT_FALSE(list_datasets("not an hdf5 file at all").ok());
    EXPECT_FALSE(list_datasets(image.substr(0, image.size() / 2)).ok());
}

TEST(TraceImage, JsonBodies) {
    Synthetic s(10);
    const auto image = write_or_die(s.content);
    auto rows = read_dataset_slice(image, "/indices/per_replicate", 2, 1);
    ASSERT_TRUE(rows.ok());
    EXPECT_EQ(slice_json(*rows), R"({"count":1,"data":[[9.0,10.0,11.0,12.0]],"dtype":"float64",)"
                                 R"("path":"/indices/per_replicate","shape":[3,4],"start":2})");
    DatasetSlice nan_slice;
    nan_slice.path = "/x";
    nan_slice.shape = {1};
    nan_slice.count = 1;
    nan_slice.f64 = {std::nan("")};
    EXPECT_NE(slice_json(nan_slice).find("\"data\":[null]"), std::string::npos);
    auto list = list_datasets(image);
    ASSERT_TRUE(list.ok());
    EXPECT_NE(datasets_json(*list).find(R"({"dtype":"int32","path":"/spacings/replicate",)"
                                        R"("shape":[10]})"),
              std::string::npos);
}

// The service budget (>= 200 jobs/s on 2 cores, traces included) leaves well under a millisecond
// for the trace of an analytic job: a few thousand values in ~15 datasets.
TEST(TraceImage, AnalyticSizedTraceIsFast) {
    Synthetic s(750);
    for (int i = 0; i < 12; ++i)
        s.content.datasets.push_back(
            DatasetSpec::f64("/extra/d" + std::to_string(i), s.spacing_m, "m", ""));
    for (int i = 0; i < 20; ++i)
        ASSERT_FALSE(write_or_die(s.content).empty()); // warm up
    constexpr int kRuns = 200;
    std::vector<double> us(kRuns);
    for (auto& t : us) {
        const double t0 = thread_cpu_us();
        const auto image = write_or_die(s.content);
        t = thread_cpu_us() - t0;
        ASSERT_FALSE(image.empty());
    }
    std::sort(us.begin(), us.end());
    std::printf(
        "trace write (18 datasets, ~14k values): p10 %.0f us, median %.0f us, p90 %.0f us CPU\n",
        us[kRuns / 10], us[kRuns / 2], us[kRuns * 9 / 10]);
    EXPECT_LT(us[kRuns / 10], 700.0); // undisturbed cost; see trace_job_test
    EXPECT_LT(us[kRuns / 2], 2000.0);
}

TEST(TraceImage, OpensInH5py) {
    if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0)
        GTEST_SKIP() << "h5py not installed for /usr/bin/python3";
    Synthetic s(300000);
    const auto image = write_or_die(s.content);
    const auto path = std::filesystem::temp_directory_path() /
                      ("sowsim_trace_test_" + std::to_string(::getpid()) + ".h5");
    {
        std::ofstream out(path, std::ios::binary);
        out.write(image.data(), static_cast<std::streamsize>(image.size()));
    }
    const std::string script =
        "import h5py, sys\n"
        "f = h5py.File(sys.argv[1], 'r')\n"
        "assert f.attrs['device'] == 'cell_wheel', f.attrs['device']\n"
        "assert f.attrs['seed'] == 18446744073709551615\n"
        "s = f['/spacings/spacing_m']\n"
        "assert s.shape == (300000,) and s.attrs['units'] == 'm'\n"
        "assert abs(s[96] - (0.04 + 96e-4)) < 1e-15 and s.compression == 'gzip'\n"
        "assert list(f['/releases/seeds'][:4]) == [-1, 0, 1, 2]\n"
        "assert f['/indices/per_replicate'][2, 3] == 12\n"
        "assert [x.decode() for x in f['/indices/metric'][:]][2] == '\\u00e9'\n"
        "assert f['/spacings'].attrs['description'] == 'seed spacings'\n"
        "print('h5py ok')\n";
    const auto script_path = path.string() + ".py";
    {
        std::ofstream out(script_path);
        out << script;
    }
    const int rc = std::system(("/usr/bin/python3 " + script_path + " " + path.string()).c_str());
    std::filesystem::remove(path);
    std::filesystem::remove(script_path);
    EXPECT_EQ(rc, 0);
}

// Everything a reader can see of an image: each dataset's shape, type, values and attributes,
// each group's attributes and the root's.
std::string visible_content(const std::string& image) {
    std::ostringstream out;
    auto list = list_datasets(image);
    EXPECT_TRUE(list.ok());
    if (!list.ok())
        return {};
    auto attributes_of = [&](const std::string& path) {
        auto a = path == "/" ? read_root_attributes(image) : read_attributes(image, path);
        EXPECT_TRUE(a.ok()) << path;
        if (!a.ok())
            return;
        for (const auto& x : *a) {
            out << "  @" << x.name << "=";
            std::visit([&](const auto& v) { out << v; }, x.value);
            out << " (" << x.value.index() << ")\n";
        }
    };
    attributes_of("/");
    std::set<std::string> groups;
    for (const auto& d : *list) {
        for (auto slash = d.path.find('/', 1); slash != std::string::npos;
             slash = d.path.find('/', slash + 1))
            groups.insert(d.path.substr(0, slash));
        out << d.path << " " << dtype_name(d.dtype) << " [";
        for (auto n : d.shape)
            out << n << ",";
        out << "]\n";
        auto slice = read_dataset_slice(image, d.path, 0, d.shape[0]);
        EXPECT_TRUE(slice.ok()) << d.path;
        if (slice.ok()) {
            for (double v : slice->f64)
                out << std::hexfloat << v << " ";
            for (auto v : slice->i64)
                out << v << " ";
            for (const auto& v : slice->str)
                out << "'" << v << "' ";
        }
        out << "\n";
        attributes_of(d.path);
    }
    for (const auto& g : groups) {
        out << g << "/\n";
        attributes_of(g);
    }
    return out.str();
}

// More datasets in one group than the default symbol table node (8 entries) holds, names
// whose byte order differs from their insertion order, a root dataset, empty strings.
struct Wide {
    std::vector<std::vector<double>> columns;
    TraceContent content;
    Wide() {
        content.root_attributes = {{"job_document", std::string(5000, 'x')},
                                   {"empty", std::string()},
                                   {"spacing_m", 0.0254}};
        content.group_descriptions = {{"/events", std::string("many columns")}};
        content.group_attributes = {{"/events/sub", {"count", std::int64_t{7}}}};
        for (int k = 0; k < 21; ++k)
            columns.push_back(std::vector<double>(static_cast<std::size_t>(k), 0.5 * k));
        for (int k = 20; k >= 0; --k)
            content.datasets.push_back(DatasetSpec::f64("/events/c" + std::to_string(k),
                                                        columns[static_cast<std::size_t>(k)],
                                                        k % 2 ? "m" : "", k % 3 ? "column" : ""));
        content.datasets.push_back(
            DatasetSpec::strings("/events/sub/names", {"", "Z", "a", std::string(300, 'y')}, ""));
        content.datasets.push_back(DatasetSpec::f64("/top", columns[3], "s", "at the root"));
    }
};

TEST(TraceImage, DirectEncoderMatchesTheLibraryWriter) {
    Synthetic s(1000);
    Wide w;
    for (const TraceContent* content : {&s.content, &w.content}) {
        auto library = write_image(*content, ImageEncoder::library);
        auto direct = write_image(*content, ImageEncoder::direct);
        ASSERT_TRUE(library.ok()) << library.error().message;
        ASSERT_TRUE(direct.ok()) << direct.error().message;
        EXPECT_NE(*library, *direct); // two encoders, not one called twice
        const auto seen = visible_content(*direct);
        EXPECT_GT(seen.size(), 200u);
        EXPECT_EQ(seen, visible_content(*library));
    }
    // Small analytic-sized content goes to the direct encoder by itself, large or compressed
    // content to the library; the direct encoder refuses what it cannot store.
    EXPECT_EQ(*write_image(s.content), *write_image(s.content, ImageEncoder::direct));
    Synthetic large(200000);
    EXPECT_FALSE(write_image(large.content, ImageEncoder::direct).ok());
    auto duplicate = w.content;
    duplicate.datasets.push_back(duplicate.datasets.front());
    auto refused = write_image(duplicate, ImageEncoder::direct);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("/events/c20"), std::string::npos)
        << refused.error().message;
}

TEST(TraceImage, DirectEncoderOpensInH5pyAndH5dump) {
    Wide w;
    Synthetic s(100);
    auto content = w.content;
    for (const auto& d : s.content.datasets)
        content.datasets.push_back(d);
    content.root_attributes.push_back({"seed", std::uint64_t{18446744073709551615ULL}});
    auto image = write_image(content, ImageEncoder::direct);
    ASSERT_TRUE(image.ok()) << image.error().message;
    const auto path = std::filesystem::temp_directory_path() /
                      ("sowsim_direct_test_" + std::to_string(::getpid()) + ".h5");
    {
        std::ofstream out(path, std::ios::binary);
        out.write(image->data(), static_cast<std::streamsize>(image->size()));
    }
    if (std::system("command -v h5dump >/dev/null 2>&1") == 0) {
        // h5dump walks every object and reads every value; it exits non-zero on a bad block.
        EXPECT_EQ(std::system(("h5dump " + path.string() + " >/dev/null").c_str()), 0);
    }
    if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") == 0) {
        const std::string script =
            "import h5py, sys\n"
            "f = h5py.File(sys.argv[1], 'r')\n"
            "assert f.attrs['seed'] == 18446744073709551615\n"
            "assert f.attrs['job_document'] == 'x' * 5000 and f.attrs['empty'] == ''\n"
            "assert sorted(f['/events'].keys())[:3] == ['c0', 'c1', 'c10']\n"
            "assert len(f['/events']) == 22 and list(f['/events/c4'][:]) == [2.0] * 4\n"
            "assert f['/events/c5'].attrs['units'] == 'm'\n"
            "assert f['/events'].attrs['description'] == 'many columns'\n"
            "assert f['/events/sub'].attrs['count'] == 7\n"
            "names = [x.decode() for x in f['/events/sub/names'][:]]\n"
            "assert names == ['', 'Z', 'a', 'y' * 300], names\n"
            "assert list(f['/releases/seeds'][:4]) == [-1, 0, 1, 2]\n"
            "assert f['/indices/per_replicate'][2, 3] == 12\n"
            "assert f['/empty/values'].shape == (0,)\n"
            "assert f['/top'].attrs['description'] == 'at the root'\n"
            "print('h5py ok (direct)')\n";
        const auto script_path = path.string() + ".py";
        {
            std::ofstream out(script_path);
            out << script;
        }
        EXPECT_EQ(std::system(("/usr/bin/python3 " + script_path + " " + path.string()).c_str()),
                  0);
        std::filesystem::remove(script_path);
    }
    std::filesystem::remove(path);
}

} // namespace
} // namespace sowsim::trace
