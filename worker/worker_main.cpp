// sowsim-worker: leases jobs from a sowsim server, runs them in sim_core, uploads result + trace.
//
//   sowsim-worker --server URL --token-file F [--threads T] [--max-jobs K] [--worker-id ID]
//                 [--exit-after N] [--wait-ms MS] [--ca-cert PEM] [--verbose]
//
// --ca-cert: an https:// server's certificate to trust (or SOWSIM_CA_CERT).
//
// --max-jobs is the lease batch size; --exit-after makes the worker stop after N jobs (for
// batch schedulers). SIGTERM/SIGINT: stop leasing, stop the job in hand at its next poll, hand
// it (and any leased job not started) back to the queue, and exit.
#include "job_execution.hpp"
#include "lease_loop.hpp"
#include "net/api_client.hpp"

#include <malloc.h>
#include <omp.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) {
    g_stop = true;
}

int usage(const char* message) {
    std::fprintf(stderr,
                 "sowsim-worker: %s\nusage: sowsim-worker --server URL --token-file F "
                 "[--threads T] [--max-jobs K] [--worker-id ID] [--exit-after N] "
                 "[--wait-ms MS] [--ca-cert PEM] [--verbose]\n",
                 message);
    return 2;
}

bool parse_int(const char* text, long lo, long hi, long& out) {
    char* end = nullptr;
    const long v = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < lo || v > hi)
        return false;
    out = v;
    return true;
}

} // namespace

int main(int argc, char** argv) {
    // Every short job allocates and frees buffers of 0.1-2 MB (traces, batched upload bodies).
    // glibc serves those from fresh mmaps or trims them back to the system, so each one
    // page-faulted its memory in again: keep them in the heap for reuse. The heap then stays at
    // its peak (a few MB for analytic batches; a DEM job's peak is its own).
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
    sowsim::worker::WorkerOptions options;
    std::string token_file;
    long threads = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string_view arg = argv[i];
        auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        long n = 0;
        if (arg == "--server") {
            const char* v = value();
            if (!v)
                return usage("--server needs a URL");
            options.server_url = v;
        } else if (arg == "--token-file") {
            const char* v = value();
            if (!v)
                return usage("--token-file needs a path");
            token_file = v;
        } else if (arg == "--ca-cert") {
            const char* v = value();
            if (!v)
                return usage("--ca-cert needs a PEM file");
            sowsim::net::set_ca_cert(v);
        } else if (arg == "--worker-id") {
            const char* v = value();
            if (!v)
                return usage("--worker-id needs a value");
            options.worker_id = v;
        } else if (arg == "--threads") {
            const char* v = value();
            if (!v || !parse_int(v, 1, 1024, threads))
                return usage("--threads needs 1..1024");
        } else if (arg == "--max-jobs") {
            const char* v = value();
            if (!v || !parse_int(v, 1, 64, n))
                return usage("--max-jobs needs 1..64");
            options.max_jobs = static_cast<int>(n);
        } else if (arg == "--exit-after") {
            const char* v = value();
            if (!v || !parse_int(v, 1, 1L << 40, n))
                return usage("--exit-after needs N >= 1");
            options.exit_after = n;
        } else if (arg == "--wait-ms") {
            const char* v = value();
            if (!v || !parse_int(v, 0, 60000, n))
                return usage("--wait-ms needs 0..60000");
            options.wait_ms = static_cast<int>(n);
        } else if (arg == "--verbose") {
            options.verbose = true;
        } else if (arg == "--help" || arg == "-h") {
            usage("help");
            return 0;
        } else {
            return usage(("unknown argument " + std::string(arg)).c_str());
        }
    }
    if (options.server_url.empty())
        return usage("--server is required");
    if (token_file.empty())
        return usage("--token-file is required");
    options.token = sowsim::net::read_token(token_file, "worker");
    if (options.token.empty())
        return usage("no worker=<token> line in the token file");
    if (options.worker_id.empty()) {
        char host[256] = {0};
        gethostname(host, sizeof host - 1);
        options.worker_id = std::string(host) + "-" + std::to_string(getpid());
    }
    if (threads > 0)
        omp_set_num_threads(static_cast<int>(threads));

    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGINT, &action, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    options.fidelities = sowsim::worker::runnable_fidelities(); // every level this build runs
    const sowsim::worker::Executor execute = sowsim::worker::execute_job;
    return sowsim::worker::run_lease_loop(options, execute, g_stop);
}
