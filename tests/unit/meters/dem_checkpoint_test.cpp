// Checkpoints of DEM jobs through runner::run_job: a disc dem_coarse job resumed from a
// checkpoint taken mid-replicate (the first replicate finished and kept in it) gives records and
// metrics identical to the uninterrupted job's, taking checkpoints changes nothing, and a
// corrupt or foreign checkpoint is not used (a warning, the job runs from the start). A checkpoint
// asked for at once (a worker draining at SIGTERM) comes at the next chunk boundary and resumes
// bit-identically too; the writer's thread count travels in the checkpoint and a resume at
// another count is said in the result.
#include "sowsim/meters/meter_checkpoint.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

using sowsim::meters::MeterRunRecord;

std::string disc_job(double checkpoint_every_s) {
    return R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 2,
               "dem": {"checkpoint_every_s": )" +
           std::to_string(checkpoint_every_s) + R"(},
               "scene": {"device": "horizontal_disc",
               "operating": {"planter_speed_kmh": 7.0, "spacing_m": 0.15},
               "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
               "sample": {"spacings_per_replicate": 8}}})";
}

struct Saved {
    std::vector<std::uint8_t> bytes;
    sowsim::runner::CheckpointInfo info;
    bool wanted = false; // asked for through checkpoint_wanted(), off the schedule
};

class Recorder final : public sowsim::runner::RunControl {
public:
    std::vector<Saved> saved;
    std::vector<std::uint8_t> resume;
    std::vector<sowsim::runner::CheckpointInfo> resumed_at;
    // > 0: one checkpoint is wanted at once when the job's progress first passes this (what a
    // worker draining at SIGTERM asks for).
    double want_one_past = 0.0;
    void progress(double fraction, std::string_view) override {
        if (want_one_past > 0.0 && fraction > want_one_past && !asked_) {
            asked_ = true;
            wanted_ = true;
        }
    }
    bool cancelled() const override { return false; }
    bool checkpoint_wanted() const override { return wanted_; }
    std::span<const std::uint8_t> resume_checkpoint() const override { return resume; }
    void resumed(const sowsim::runner::CheckpointInfo& info) override {
        resumed_at.push_back(info);
    }
    void checkpoint(std::vector<std::uint8_t> bytes,
                    const sowsim::runner::CheckpointInfo& info) override {
        saved.push_back({std::move(bytes), info, wanted_});
        wanted_ = false;
    }

private:
    bool asked_ = false, wanted_ = false;
};

sowsim::runner::JobOutput run(const std::string& doc, Recorder& control) {
    auto spec = sowsim::scene::parse_job_document(doc);
    EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
    if (!spec.ok())
        return {};
    auto out = sowsim::runner::run_job(spec.value(), control);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(out.value()) : sowsim::runner::JobOutput{};
}

bool same(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_v(const sowsim::meters::Vec3& a, const sowsim::meters::Vec3& b) {
    return same(a.x(), b.x()) && same(a.y(), b.y()) && same(a.z(), b.z());
}

// Every field, bit for bit, but the seconds the runs took.
void expect_same_record(const MeterRunRecord& a, const MeterRunRecord& b) {
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t i = 0; i < a.events.size(); ++i) {
        const auto &x = a.events[i], &y = b.events[i];
        EXPECT_TRUE(x.kind == y.kind && same(x.time_s, y.time_s) && x.body == y.body &&
                    x.pocket == y.pocket && x.pocket_pass == y.pocket_pass &&
                    same_v(x.position_m, y.position_m) && same_v(x.velocity_m_s, y.velocity_m_s) &&
                    x.counted == y.counted)
            << "event " << i;
    }
    ASSERT_EQ(a.readings.size(), b.readings.size());
    for (std::size_t i = 0; i < a.readings.size(); ++i)
        EXPECT_TRUE(same(a.readings[i].time_s, b.readings[i].time_s) &&
                    a.readings[i].pocket == b.readings[i].pocket &&
                    a.readings[i].pass == b.readings[i].pass &&
                    a.readings[i].seeds == b.readings[i].seeds &&
                    a.readings[i].counted == b.readings[i].counted)
            << "reading " << i;
    ASSERT_EQ(a.peaks.size(), b.peaks.size());
    for (std::size_t i = 0; i < a.peaks.size(); ++i)
        EXPECT_TRUE(a.peaks[i].body == b.peaks[i].body &&
                    same(a.peaks[i].max_contact_force_n, b.peaks[i].max_contact_force_n))
            << "peak " << i;
    ASSERT_EQ(a.series.size(), b.series.size());
    for (std::size_t i = 0; i < a.series.size(); ++i) {
        const auto &x = a.series[i], &y = b.series[i];
        EXPECT_TRUE(same(x.time_s, y.time_s) && x.seeds_in_box == y.seeds_in_box &&
                    x.seeds_total == y.seeds_total && same(x.shaft_torque_nm, y.shaft_torque_nm) &&
                    same(x.shaft_power_w, y.shaft_power_w) &&
                    same(x.kinetic_energy_j, y.kinetic_energy_j) &&
                    same(x.rotor_omega_rad_s, y.rotor_omega_rad_s))
            << "series sample " << i;
    }
    EXPECT_EQ(a.frames.size(), b.frames.size());
    EXPECT_EQ(a.seeds_inserted, b.seeds_inserted);
    EXPECT_EQ(a.seeds_released, b.seeds_released);
    EXPECT_EQ(a.seeds_removed, b.seeds_removed);
    EXPECT_EQ(a.seeds_crushed, b.seeds_crushed);
    EXPECT_EQ(a.seeds_in_box_at_end, b.seeds_in_box_at_end);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.particle_steps, b.particle_steps);
    EXPECT_EQ(a.max_particles, b.max_particles);
    EXPECT_EQ(a.seeds_released_counted, b.seeds_released_counted);
    EXPECT_EQ(a.seeds_over_damage_threshold, b.seeds_over_damage_threshold);
    EXPECT_TRUE(same(a.simulated_s, b.simulated_s));
    EXPECT_TRUE(same(a.dt_s, b.dt_s));
    EXPECT_TRUE(same(a.rayleigh_time_s, b.rayleigh_time_s));
    ASSERT_EQ(a.settings.size(), b.settings.size());
    for (std::size_t i = 0; i < a.settings.size(); ++i) {
        EXPECT_EQ(a.settings[i].first, b.settings[i].first);
        const std::string& k = a.settings[i].first;
        if (k != "cpu_s" && k != "wall_s" && k != "engine_timings") {
            EXPECT_EQ(a.settings[i].second, b.settings[i].second) << k;
        }
    }
}

void expect_same_output(const sowsim::runner::JobOutput& a, const sowsim::runner::JobOutput& b) {
    ASSERT_EQ(a.replicate_results.size(), b.replicate_results.size());
    for (std::size_t r = 0; r < a.replicate_results.size(); ++r) {
        ASSERT_TRUE(a.replicate_results[r].dem && b.replicate_results[r].dem);
        expect_same_record(*a.replicate_results[r].dem, *b.replicate_results[r].dem);
        EXPECT_EQ(a.replicate_results[r].output.spacings_m,
                  b.replicate_results[r].output.spacings_m);
    }
    ASSERT_EQ(a.metrics.size(), b.metrics.size());
    for (std::size_t m = 0; m < a.metrics.size(); ++m) {
        const std::string& name = a.metrics[m].name;
        ASSERT_EQ(name, b.metrics[m].name);
        if (name.find("cpu") != std::string::npos || name.find("wall") != std::string::npos)
            continue; // seconds the runs took
        for (std::size_t r = 0; r < a.metrics[m].per_replicate.size(); ++r) {
            const double x = a.metrics[m].per_replicate[r], y = b.metrics[m].per_replicate[r];
            EXPECT_TRUE(same(x, y) || (std::isnan(x) && std::isnan(y))) << name;
        }
    }
}

} // namespace

TEST(DemJobCheckpoint, ResumedMidReplicateEqualsUninterruptedRun) {
    omp_set_num_threads(1);
    Recorder plain;
    const auto reference = run(disc_job(0.0), plain);
    EXPECT_TRUE(plain.saved.empty()) << "checkpoint_every_s 0 takes none";

    Recorder cp;
    const auto with_checkpoints = run(disc_job(0.25), cp);
    expect_same_output(reference, with_checkpoints); // taking checkpoints changes nothing
    ASSERT_GE(cp.saved.size(), 3u);
    // One between the replicates (replicate 1 finished, nothing running) and some inside each.
    int between = 0, in_second = 0;
    for (const Saved& s : cp.saved) {
        between += s.info.replicate == 1 && s.info.simulated_s == 0.0;
        in_second += s.info.replicate == 1 && s.info.simulated_s > 0.0;
    }
    EXPECT_EQ(between, 1);
    ASSERT_GE(in_second, 1);
    std::printf("%zu checkpoints, sizes %zu .. %zu bytes\n", cp.saved.size(),
                cp.saved.front().bytes.size(), cp.saved.back().bytes.size());

    // The last checkpoint inside the second replicate: replicate 1 comes from it, replicate 2
    // goes on from its middle.
    const Saved* mid = nullptr;
    for (const Saved& s : cp.saved)
        if (s.info.replicate == 1 && s.info.simulated_s > 0.0)
            mid = &s;
    ASSERT_NE(mid, nullptr);
    Recorder again;
    again.resume = mid->bytes;
    const auto resumed = run(disc_job(0.25), again);
    ASSERT_EQ(again.resumed_at.size(), 1u);
    EXPECT_EQ(again.resumed_at[0].replicates_finished, 1);
    EXPECT_EQ(again.resumed_at[0].simulated_s, mid->info.simulated_s);
    EXPECT_EQ(resumed.warnings, with_checkpoints.warnings);
    expect_same_output(reference, resumed);
    // Checkpoints after the resume are those of the uninterrupted run, byte for byte
    // (cpu and wall seconds aside, which live in the running state: compare their count).
    std::size_t later = 0;
    for (const Saved& s : cp.saved)
        later += s.info.replicate == 1 && s.info.simulated_s > mid->info.simulated_s;
    EXPECT_EQ(again.saved.size(), later);
}

TEST(DemJobCheckpoint, CorruptOrForeignCheckpointIsNotUsed) {
    omp_set_num_threads(1);
    Recorder cp;
    const auto reference = run(disc_job(0.5), cp);
    ASSERT_FALSE(cp.saved.empty());
    Recorder corrupt;
    corrupt.resume = cp.saved.back().bytes;
    corrupt.resume[corrupt.resume.size() / 2] ^= 0x01;
    const auto fresh = run(disc_job(0.5), corrupt);
    EXPECT_TRUE(corrupt.resumed_at.empty());
    ASSERT_FALSE(fresh.warnings.empty());
    bool named = false;
    for (const auto& w : fresh.warnings)
        named |= w.find("checkpoint not used") != std::string::npos &&
                 w.find("digest") != std::string::npos;
    EXPECT_TRUE(named);
    expect_same_output(reference, fresh);

    // a checkpoint of another job (seed 8) is refused by its key
    auto other = sowsim::meters::decode_job_progress(cp.saved.back().bytes, "dem_coarse/x/8/2");
    ASSERT_FALSE(other.ok());
    EXPECT_NE(other.error().message.find("this job is"), std::string::npos);
}

TEST(DemJobCheckpoint, CheckpointWantedNowComesAtTheNextChunkAndResumesBitIdentical) {
    omp_set_num_threads(1);
    // No scheduled checkpoint inside a replicate (every 100 simulated s): the one inside the
    // second replicate is the one asked for.
    Recorder asked;
    asked.want_one_past = 0.7; // halfway through the second of two replicates
    const auto uninterrupted = run(disc_job(100.0), asked);
    const Saved* off = nullptr;
    int between = 0;
    for (const Saved& s : asked.saved) {
        between += s.info.replicate == 1 && s.info.simulated_s == 0.0;
        if (s.wanted)
            off = &s;
    }
    EXPECT_EQ(between, 1);
    ASSERT_NE(off, nullptr) << "the wanted checkpoint never came";
    EXPECT_EQ(asked.saved.size(), 2u);
    EXPECT_EQ(off->info.replicate, 1);
    EXPECT_EQ(off->info.replicates_finished, 1);
    EXPECT_GT(off->info.simulated_s, 0.0);
    std::printf("wanted checkpoint at t = %.4f s of replicate 2, %zu bytes\n",
                off->info.simulated_s, off->bytes.size());

    Recorder again;
    again.resume = off->bytes;
    const auto resumed = run(disc_job(100.0), again);
    ASSERT_EQ(again.resumed_at.size(), 1u);
    EXPECT_EQ(again.resumed_at[0].simulated_s, off->info.simulated_s);
    expect_same_output(uninterrupted, resumed);
    EXPECT_EQ(resumed.warnings, uninterrupted.warnings);
    for (const auto& s : resumed.level_settings)
        EXPECT_NE(s.name, "resumed_at_other_thread_count") << "same thread count: " << s.text;
}

TEST(DemJobCheckpoint, WriterThreadCountTravelsAndIsChecked) {
    sowsim::meters::DemJobProgress p;
    p.key = "dem_coarse/horizontal_disc/7/2";
    p.threads = 3;
    p.running = {1, 2, 3};
    p.running_simulated_s = 0.5;
    const auto bytes = sowsim::meters::encode_job_progress(p);
    auto back = sowsim::meters::decode_job_progress(bytes, p.key);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->threads, 3);
    EXPECT_EQ(back->running, p.running);

    p.threads = 0; // no process runs on no threads: a corrupt field, refused by name
    auto bad = sowsim::meters::decode_job_progress(sowsim::meters::encode_job_progress(p), p.key);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("writer threads"), std::string::npos) << bad.error().message;
    ASSERT_FALSE(bad.error().fields.empty());
    EXPECT_EQ(bad.error().fields[0].path, "/checkpoint");
}

TEST(DemJobCheckpoint, ResumeAtAnotherThreadCountIsSaid) {
    MeterRunRecord fixed; // below 1500 seeds the meter fixes its engine at one thread
    fixed.settings = {{"spheres_per_seed", "1"}, {"threads", "1"}};
    MeterRunRecord all; // a large meter runs the engine on every thread of the process
    all.settings = {{"threads", "all (OpenMP)"}};
    using sowsim::meters::engine_threads;
    using sowsim::meters::thread_resume_note;
    EXPECT_EQ(engine_threads(fixed, 4), 1);
    EXPECT_EQ(engine_threads(all, 4), 4);
    EXPECT_EQ(engine_threads(MeterRunRecord{}, 4), 0);

    bool differs = true;
    EXPECT_EQ(thread_resume_note(all, 1, 2, 2, differs), "");
    EXPECT_FALSE(differs);

    const std::string same_engine = thread_resume_note(fixed, 1, 2, 1, differs);
    EXPECT_FALSE(differs);
    EXPECT_NE(same_engine.find("replicate 2 resumed from a checkpoint written at 2 OpenMP threads "
                               "by a process of 1"),
              std::string::npos)
        << same_engine;
    EXPECT_NE(same_engine.find("bit-identical to an uninterrupted run"), std::string::npos);

    const std::string other_engine = thread_resume_note(all, 0, 2, 1, differs);
    EXPECT_TRUE(differs);
    EXPECT_NE(other_engine.find("ran on 2 thread(s) before and 1 after"), std::string::npos)
        << other_engine;
    EXPECT_NE(other_engine.find("not bit for bit"), std::string::npos) << other_engine;
}

TEST(DemJobCheckpoint, ResumedByAProcessOfAnotherThreadCountSaysSo) {
    omp_set_num_threads(2);
    Recorder asked;
    asked.want_one_past = 0.7;
    const auto written = run(disc_job(100.0), asked);
    const Saved* off = nullptr;
    for (const Saved& s : asked.saved)
        if (s.wanted)
            off = &s;
    ASSERT_NE(off, nullptr);
    omp_set_num_threads(1);
    Recorder again;
    again.resume = off->bytes;
    const auto resumed = run(disc_job(100.0), again);
    ASSERT_EQ(again.resumed_at.size(), 1u);
    std::string note;
    for (const auto& s : resumed.level_settings)
        if (s.name == "resumed_at_other_thread_count")
            note = s.text;
    EXPECT_NE(note.find("replicate 2 resumed from a checkpoint written at 2 OpenMP threads by a "
                        "process of 1"),
              std::string::npos)
        << "note: '" << note << "'";
    // the disc's few hundred seeds run the engine on one thread at any process count
    EXPECT_NE(note.find("bit-identical"), std::string::npos) << note;
    expect_same_output(written, resumed);
}
