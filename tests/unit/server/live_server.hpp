// An in-process sowsim server on an ephemeral loopback port, with a settable store clock.
#pragma once

#include <chrono>
#include <thread>

#include "app/service.hpp"
#include "test_support.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <thread>

namespace sowsim::test {

inline const std::string kClientToken = "client-token-0123456789abcdef";
inline const std::string kWorkerToken = "worker-token-0123456789abcdef";

struct LiveServer {
    TempDir dir;
    FakeClock clock;
    std::unique_ptr<app::Service> service;
    std::thread thread;
    int port = 0;

    explicit LiveServer(api::Bridges bridges = app::sim_core_bridges(),
                        std::function<void(app::Options&)> tweak = {}) {
        {
            std::ofstream t(dir.path / "tokens");
            t << "client=" << kClientToken << "\nworker=" << kWorkerToken << "\n";
        }
        app::Options o;
        o.listen_host = "127.0.0.1";
        o.listen_port = 0;
        o.data_dir = (dir.path / "data").string();
        o.token_file = (dir.path / "tokens").string();
        o.static_dir = std::string(SOWSIM_SERVER_SOURCE_DIR) + "/web_static";
        o.schema_dir = std::string(SOWSIM_SERVER_SOURCE_DIR) + "/schemas";
        o.http_threads = 8;
        o.retry_backoff_ms = 0;
        o.public_read = true; // these tests read without a token; test_access.cpp covers scopes
        if (tweak)
            tweak(o);
        auto s = app::Service::create(o, std::move(bridges), clock.fn());
        if (!s)
            throw std::runtime_error(s.error().message);
        service = std::move(*s);
        auto p = service->bind();
        if (!p)
            throw std::runtime_error(p.error().message);
        port = *p;
        thread = std::thread([this] { service->serve(); });
        // httplib's stop() is lost when it comes before the accept loop has started (the loop
        // then blocks in accept for good and the destructor's join hangs): wait until it serves.
        httplib::Client probe("127.0.0.1", port);
        probe.set_connection_timeout(0, 200000);
        for (int i = 0; i < 250; ++i) {
            if (auto r = probe.Get("/healthz"); r && r->status == 200)
                break;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    }
    ~LiveServer() {
        service->stop();
        thread.join();
    }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port);
        c.set_read_timeout(10);
        return c;
    }
    static httplib::Headers bearer(const std::string& token) {
        return {{"Authorization", "Bearer " + token}};
    }
    db::Store& store() { return service->store(); }
};

inline nlohmann::json body_json(const httplib::Result& r) {
    return nlohmann::json::parse(r->body, nullptr, false);
}

} // namespace sowsim::test
