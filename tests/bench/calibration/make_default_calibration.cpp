// Produces a shipped default calibration (schemas/calibrations/<device>.json): runs a calibration
// request's DEM design through runner::run_job exactly as workers do, fits the analytic fill model
// with the server's own code (runner::fit_calibration_json) and writes the calibration with its
// provenance (commit, level, design, seeds, CPU time).
//
//   make_default_calibration REQUEST.json OUT.json --commit SHA [--version N] [--save-runs
//   RUNS.json]
//                            [--from-runs RUNS.json]
//
// --save-runs keeps the DEM runs (documents and results) so that a change to the fit alone can be
// refitted with --from-runs without rerunning the DEM; the provenance then names the commit the
// runs came from and the one that fitted them.
//
// REQUEST is a POST /v1/calibrations body (tests/bench/calibration/<device>.request.json). Threads
// follow OMP_NUM_THREADS; run_default_calibrations.sh runs it under nice with one thread.
#include "sowsim/runner/calibration.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

using json = nlohmann::json;

namespace {

double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

int fail(const std::string& what, const sowsim::Error& e) {
    std::cerr << what << ": " << e.message << "\n";
    for (const auto& f : e.fields)
        std::cerr << "  " << f.path << ": " << f.message << "\n";
    return 1;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 5 || std::string(argv[3]) != "--commit") {
        std::cerr << "usage: make_default_calibration REQUEST.json OUT.json --commit SHA "
                     "[--version N]\n";
        return 2;
    }
    const std::string request_path = argv[1], out_path = argv[2], commit = argv[4];
    int version = 1;
    std::string save_runs, from_runs;
    for (int i = 5; i + 1 < argc; i += 2) {
        const std::string key = argv[i];
        if (key == "--version")
            version = std::stoi(argv[i + 1]);
        else if (key == "--save-runs")
            save_runs = argv[i + 1];
        else if (key == "--from-runs")
            from_runs = argv[i + 1];
        else {
            std::cerr << "unknown option " << key << "\n";
            return 2;
        }
    }
    std::ifstream in(request_path);
    if (!in) {
        std::cerr << "cannot read " << request_path << "\n";
        return 1;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    auto plan_text = sowsim::runner::plan_calibration_json(ss.str());
    if (!plan_text)
        return fail("request", plan_text.error());
    const json plan = json::parse(*plan_text);
    const json& spec = plan["spec"];
    const std::string device = spec["base"]["scene"]["device"];

    json runs = json::array(), seeds = json::array();
    const double cpu0 = process_cpu_s();
    const auto wall0 = std::chrono::steady_clock::now();
    sowsim::runner::NullControl control;
    json saved;
    if (!from_runs.empty()) {
        std::ifstream f(from_runs);
        saved = json::parse(f, nullptr, false);
        if (saved.is_discarded() || !saved.contains("runs")) {
            std::cerr << "cannot read saved runs " << from_runs << "\n";
            return 1;
        }
        runs = saved["runs"];
        seeds = saved["seeds"];
    }
    for (std::size_t i = 0; from_runs.empty() && i < plan["runs"].size(); ++i) {
        const json& r = plan["runs"][i];
        auto job = sowsim::scene::parse_job_document(r["document"].dump());
        if (!job)
            return fail("run " + std::to_string(i) + " document", job.error());
        const double c0 = process_cpu_s();
        auto out = sowsim::runner::run_job(*job, control);
        const double cpu = process_cpu_s() - c0;
        json run = {{"job_id", "local-" + std::to_string(i)},
                    {"role", r["role"]},
                    {"point", r["point"]},
                    {"document", json::parse(job->canonical_json)}};
        if (!out) {
            run["state"] = "failed";
            run["result"] = nullptr;
            std::fprintf(stderr, "%-9s point %2d: failed: %s\n",
                         r["role"].get<std::string>().c_str(), r["point"].get<int>(),
                         out.error().message.c_str());
        } else {
            run["state"] = "succeeded";
            run["result"] = json::parse(sowsim::runner::result_json(*out));
            const json& m = run["result"]["metrics"];
            std::fprintf(stderr,
                         "%-9s point %2d: %s  cells %4.0f  empty %5.1f  single %5.1f  multiple "
                         "%5.1f %%  cpu %6.1f s\n",
                         r["role"].get<std::string>().c_str(), r["point"].get<int>(),
                         r["set"].dump().c_str(),
                         m.value("fill_cells_counted", 0.0) * job->replicates,
                         m.value("missing_fill_pct", 0.0), m.value("single_fill_pct", 0.0),
                         m.value("multiple_fill_pct", 0.0), cpu);
        }
        seeds.push_back(job->seed);
        runs.push_back(std::move(run));
    }
    double cpu_s = process_cpu_s() - cpu0;
    double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::string runs_commit = commit;
    if (!from_runs.empty()) {
        cpu_s = saved.value("cpu_s", 0.0);
        wall_s = saved.value("wall_s", 0.0);
        runs_commit = saved.value("commit", std::string("unknown"));
    } else if (!save_runs.empty()) {
        std::ofstream f(save_runs);
        f << json{{"runs", runs},
                  {"seeds", seeds},
                  {"cpu_s", cpu_s},
                  {"wall_s", wall_s},
                  {"commit", commit}}
                 .dump()
          << "\n";
        if (!f)
            return 1;
    }

    auto fitted = sowsim::runner::fit_calibration_json(spec.dump(), runs.dump());
    if (!fitted)
        return fail("fit", fitted.error());
    json cal = json::parse(*fitted);
    json doc = {
        {"id", "default-" + device},
        {"version", version},
        {"device", device},
        {"level", cal["level"]},
        {"source",
         "shipped default: tests/bench/calibration/make_default_calibration.cpp "
         "on " +
             request_path.substr(request_path.rfind('/') + 1) + " at commit " + commit +
             (runs_commit == commit ? ""
                                    : " (DEM runs from commit " + runs_commit + ", refitted)")}};
    for (const auto& [k, v] : cal.items())
        if (!doc.contains(k))
            doc[k] = v;
    doc["provenance"] = {{"commit", commit},
                         {"dem_runs_commit", runs_commit},
                         {"request", spec},
                         {"design", plan["design"]},
                         {"seeds", seeds},
                         {"cpu_s", cpu_s},
                         {"wall_s", wall_s},
                         {"omp_num_threads", std::getenv("OMP_NUM_THREADS")
                                                 ? std::getenv("OMP_NUM_THREADS")
                                                 : "unset"},
                         {"created_at", utc_now()}};
    std::ofstream out(out_path);
    out << doc.dump(1) << "\n";
    if (!out)
        return 1;
    std::fprintf(stderr, "wrote %s: %zu runs, cpu %.1f s, wall %.1f s\n", out_path.c_str(),
                 runs.size(), cpu_s, wall_s);
    std::cout << doc["held_back_summary"].dump() << "\n";
    return 0;
}
