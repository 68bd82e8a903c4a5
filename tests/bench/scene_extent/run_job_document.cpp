// Runs one job document (a file, or - for stdin) through runner::run_job in this process and
// prints its result document (schemas/result.schema.json) on stdout; a refused or failed job
// prints its error on stderr and exits 1. Lets a bench script time a job's CPU seconds without a
// server and its workers around it.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s JOB.json|-\n", argv[0]);
        return 2;
    }
    const std::string path = argv[1];
    std::string doc;
    if (path == "-") {
        doc.assign(std::istreambuf_iterator<char>(std::cin), {});
    } else {
        std::ifstream f(path);
        if (!f) {
            std::fprintf(stderr, "cannot read %s\n", path.c_str());
            return 2;
        }
        std::ostringstream s;
        s << f.rdbuf();
        doc = s.str();
    }
    auto spec = sowsim::scene::parse_job_document(doc);
    if (!spec.ok()) {
        std::fprintf(stderr, "refused: %s\n", spec.error().message.c_str());
        for (const auto& f : spec.error().fields)
            std::fprintf(stderr, "  %s: %s\n", f.path.c_str(), f.message.c_str());
        return 1;
    }
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    if (!out.ok()) {
        std::fprintf(stderr, "failed: %s\n", out.error().message.c_str());
        return 1;
    }
    std::cout << sowsim::runner::result_json(out.value()) << "\n";
    return 0;
}
