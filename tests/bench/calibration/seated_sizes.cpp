// Which seed sizes the DEM disc seats (a diagnostic, nothing asserted): reruns one design point of
// a calibration's saved runs (make_default_calibration --save-runs) with particle frames, and
// prints per drawn size variant its share of the seeds inserted, of the seeds the counted
// read-outs found alone in a cell and of those found in a multiple. The analytic level's entry
// selection (the cell takes a small seed more often than its share) is checked against it.
//
//   sowsim_calibration_seated_sizes RUNS.json POINT [EVERY_STEPS]
//
// POINT indexes the runs list (fit points first, then held-back points). One OpenMP thread: run it
// under nice on a shared machine. The shipped calibrations' DEM runs are kept in
// tests/bench/calibration/results/<device>.runs.json (--save-runs of the v3 fits: disc runs made
// at 48384f6, pickup at 553a627, before the per-sphere skin, so a rerun at a later commit counts
// a few cells differently). What it showed at the disc's points (session 9): the seeds a cell
// holds are no smaller than the hopper's (the cell selects no small seeds), but the hopper is
// not the drawn mix: the smallest variant is 20-37 % of the seeds inserted, not 12.5 %
// (meter_run.cpp's top-up draws a new variant after each placement that overlaps, so short
// seeds, which fit more gaps, are inserted more often).
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

using json = nlohmann::json;

namespace {

struct Tally {
    int inserted = 0, single = 0, in_multiple = 0;
};

void print_share(const char* what, double n, double total) {
    std::printf(" %s %5.1f %%", what, total > 0.0 ? 100.0 * n / total : 0.0);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s RUNS.json POINT [EVERY_STEPS]\n", argv[0]);
        return 2;
    }
    std::ifstream in(argv[1]);
    if (!in) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 1;
    }
    std::stringstream buf;
    buf << in.rdbuf();
    const json runs = json::parse(buf.str(), nullptr, false);
    const int point = std::atoi(argv[2]);
    if (runs.is_discarded() || !runs.contains("runs") || point < 0 ||
        point >= static_cast<int>(runs["runs"].size())) {
        std::fprintf(stderr, "%s: no run %d in its \"runs\" list\n", argv[1], point);
        return 1;
    }
    const json& run = runs["runs"][static_cast<std::size_t>(point)];
    auto spec = sowsim::scene::parse_job_document(run["document"].dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "run %d document: %s\n", point, spec.error().message.c_str());
        return 1;
    }
    auto settings = sowsim::runner::dem_run_settings(*spec);
    if (!settings.ok()) {
        std::fprintf(stderr, "run %d settings: %s\n", point, settings.error().message.c_str());
        return 1;
    }
    sowsim::meters::MeterRunSettings s = settings.value();
    // Frames only to learn each body's sphere size: a seed stays seconds in the hopper, so a frame
    // every few thousand steps sees every body that is ever released.
    s.snapshot_every_steps = argc > 3 ? std::atoll(argv[3]) : 2000;
    s.threads = 1;
    auto rec = sowsim::meters::run_meter(spec->scene, s, spec->seed, 0);
    if (!rec.ok()) {
        std::fprintf(stderr, "run %d: %s\n", point, rec.error().message.c_str());
        return 1;
    }
    std::map<std::uint32_t, double> diameter_mm;
    for (const auto& f : rec->frames)
        for (std::size_t i = 0; i < f.body.size(); ++i)
            diameter_mm[f.body[i]] = 2e3 * f.radius_m[i];
    // A variant is one sphere size (the one-sphere level's volume-equivalent sphere per template).
    auto variant = [](double d_mm) { return std::lround(d_mm * 1e3); };
    std::map<long, Tally> by_variant;
    for (const auto& [body, d] : diameter_mm)
        ++by_variant[variant(d)].inserted;
    std::map<std::pair<std::int32_t, std::int64_t>, int> counted_cells;
    int cells = 0, empty = 0, multiple = 0;
    for (const auto& r : rec->readings) {
        if (!r.counted)
            continue;
        counted_cells[{r.pocket, r.pass}] = r.seeds;
        ++cells;
        empty += r.seeds == 0;
        multiple += r.seeds >= 2;
    }
    int unsized = 0, singles = 0, in_multiples = 0;
    for (const auto& e : rec->events) {
        if (e.kind != sowsim::meters::SeedEventKind::released)
            continue;
        const auto cell = counted_cells.find({e.pocket, e.pocket_pass});
        if (cell == counted_cells.end())
            continue;
        const auto d = diameter_mm.find(e.body);
        if (d == diameter_mm.end()) {
            ++unsized;
            continue;
        }
        Tally& t = by_variant[variant(d->second)];
        if (cell->second == 1) {
            ++t.single;
            ++singles;
        } else {
            ++t.in_multiple;
            ++in_multiples;
        }
    }
    std::printf("run %d (%s): %d counted cells, %d empty, %d multiple; %d seeds inserted, %.1f "
                "CPU s\n",
                point, run.value("role", "?").c_str(), cells, empty, multiple,
                static_cast<int>(diameter_mm.size()), rec->cpu_s);
    double mean_all = 0.0, mean_single = 0.0, mean_multi = 0.0;
    for (const auto& [v, t] : by_variant) {
        const double d = 1e-3 * static_cast<double>(v);
        std::printf("variant d %.3f mm:", d);
        print_share("inserted", t.inserted, static_cast<double>(diameter_mm.size()));
        print_share("alone in a cell", t.single, singles);
        print_share("in a multiple", t.in_multiple, in_multiples);
        std::printf("\n");
        mean_all += d * t.inserted;
        mean_single += d * t.single;
        mean_multi += d * t.in_multiple;
    }
    std::printf("mean d: inserted %.3f mm, alone in a cell %.3f mm (%d), in a multiple %.3f mm "
                "(%d); released seeds of no frame %d\n",
                diameter_mm.empty() ? 0.0 : mean_all / static_cast<double>(diameter_mm.size()),
                singles ? mean_single / singles : 0.0, singles,
                in_multiples ? mean_multi / in_multiples : 0.0, in_multiples, unsized);
    return 0;
}
