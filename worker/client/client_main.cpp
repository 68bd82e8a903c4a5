// sowsim: command-line client of the sowsim REST API.
//
//   sowsim [--server URL] [--token-file F] COMMAND ...
//     submit FILE [--wait] [--idempotency-key KEY]   job document or sweep file (base + factors) ->
//     id watch ID                                       progress bar until the job/sweep ends get
//     ID | result ID | cancel ID trace ID -o FILE [--xdmf]                      download the HDF5
//     trace (and its XDMF sidecar) geometry ID [--part NAME] [-o FILE] [--t S]   the meter's parts
//     (JSON list, or STL) list [--state S] [--device D] [--fidelity F] [--tag T] [--sweep ID]
//     [--limit N]
//
// The server comes from --server or SOWSIM_SERVER (default http://127.0.0.1:8080); the client
// token from --token-file (its client= line) or SOWSIM_TOKEN. Exit codes: 0 ok, 1 the server
// refused or the job did not succeed, 2 usage or local errors.
#include "client_commands.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

int main(int argc, char** argv) {
    sowsim::client::Settings settings;
    if (const char* s = std::getenv("SOWSIM_SERVER"))
        settings.server = s;
    if (const char* t = std::getenv("SOWSIM_TOKEN"))
        settings.token = t;
    std::string token_file;
    std::vector<std::string> rest;
    for (int i = 1; i < argc; ++i) {
        const std::string_view arg = argv[i];
        if ((arg == "--server" || arg == "--token-file") && i + 1 < argc) {
            (arg == "--server" ? settings.server : token_file) = argv[++i];
        } else if (arg == "--help" || arg == "-h") {
            sowsim::client::print_usage(stdout);
            return 0;
        } else {
            rest.emplace_back(arg);
        }
    }
    if (!token_file.empty()) {
        settings.token = sowsim::net::read_token(token_file, "client");
        if (settings.token.empty()) {
            std::fprintf(stderr, "sowsim: no client=<token> line in %s\n", token_file.c_str());
            return 2;
        }
    }
    if (rest.empty()) {
        sowsim::client::print_usage(stderr);
        return 2;
    }
    return sowsim::client::run_command(settings, rest);
}
