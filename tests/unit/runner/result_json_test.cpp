// result_json matches schemas/result.schema.json and the metric names of service_contracts.md.
#include "runner_support.hpp"

#include "sowsim/schema/validator.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

using namespace runner_test;
using nlohmann::json;

TEST(ResultJson, ValidAgainstTheResultSchemaForEveryExample) {
    const auto& validator = sowsim::schema::embedded_validator(sowsim::schema::SchemaId::result);
    for (const char* ex : k_examples) {
        const auto spec = parse(example(ex));
        const std::string doc = sowsim::runner::result_json(run(spec));
        auto v = validator.validate(doc);
        EXPECT_TRUE(v.ok()) << ex << ": "
                            << (v.errors.empty() ? v.json_error
                                                 : v.errors[0].path + " " + v.errors[0].message);
        const json r = json::parse(doc);
        EXPECT_EQ(r.at("device"), spec.device_name);
        EXPECT_EQ(r.at("seed").get<std::uint64_t>(), spec.seed);
        int total = 0;
        for (const auto& n : r.at("sample").at("spacings_per_replicate")) {
            EXPECT_GE(n.get<int>(), spec.scene.analytic.sample.spacings_per_replicate) << ex;
            total += n.get<int>();
        }
        EXPECT_EQ(r.at("sample").at("spacings_total").get<int>(), total);
        EXPECT_EQ(r.contains("compensation"),
                  spec.scene.analytic.compensation.mode != sowsim::analytic::CompensationMode::none)
            << ex;
        EXPECT_FALSE(r.at("kinematics").empty());
    }
}

TEST(ResultJson, MetricsAreTheMeansOfTheStats) {
    const auto out = run(parse(example("finger_spoon_maize")));
    const json r = json::parse(sowsim::runner::result_json(out));
    for (const char* name :
         {"qualified_pct", "multiple_pct", "miss_pct", "cv_qualified_pct", "precision_iso_pct",
          "cv_all_pct", "single_fill_pct", "missing_fill_pct", "multiple_fill_pct", "seeds_per_m",
          "seeds_per_m_cv_pct", "skip_single_pct", "skip_double_pct", "skip_triple_pct"}) {
        ASSERT_TRUE(r.at("metrics").contains(name)) << name;
        const json& s = r.at("metric_stats").at(name);
        EXPECT_EQ(r.at("metrics").at(name), s.at("mean")) << name;
        EXPECT_EQ(s.at("n").get<int>(), 5) << name;
        EXPECT_EQ(s.at("per_replicate").size(), 5u);
        EXPECT_LE(s.at("ci95_low").get<double>(), s.at("mean").get<double>());
        EXPECT_GE(s.at("ci95_high").get<double>(), s.at("mean").get<double>());
    }
    EXPECT_DOUBLE_EQ(r.at("theoretical_spacing_m").get<double>(), out.theoretical_spacing_m);
}

TEST(ResultJson, UndefinedValuesAreNull) {
    auto out = run(parse(example("cell_wheel_ginseng")));
    out.metrics[0].per_replicate[1] = std::nan("");
    out.metrics[0].stats.n = 0;
    const json r = json::parse(sowsim::runner::result_json(out));
    const std::string name = out.metrics[0].name;
    EXPECT_TRUE(r.at("metrics").at(name).is_null());
    EXPECT_TRUE(r.at("metric_stats").at(name).at("per_replicate").at(1).is_null());
    EXPECT_TRUE(sowsim::schema::embedded_validator(sowsim::schema::SchemaId::result)
                    .validate(r.dump())
                    .ok());
}

// The finger-spoon result says which CV its calibration matched (the study's "CV" is ambiguous);
// other devices carry no such note.
TEST(ResultJson, FingerSpoonCarriesTheCvReading) {
    for (const char* ex : k_examples) {
        const auto spec = parse(example(ex));
        const json r = json::parse(sowsim::runner::result_json(run(spec)));
        const json& settings = r.at("level_settings");
        if (spec.device_name == "finger_spoon") {
            ASSERT_TRUE(settings.contains("calibration_note")) << ex;
            const std::string note = settings.at("calibration_note").get<std::string>();
            EXPECT_NE(note.find("cv_qualified_pct"), std::string::npos) << note;
            EXPECT_LT(note.size(), 160u) << "keep the note one short string";
        } else {
            EXPECT_FALSE(settings.contains("calibration_note")) << ex;
        }
    }
}

// Two replicates of six spacings: Student t with one degree of freedom (12.7 sd / sqrt 2) puts
// the shares' intervals far past 0 and 100; the result clips them to the possible range.
TEST(ResultJson, ShareIntervalsStayInsideZeroToHundred) {
    json doc = json::parse(example("finger_spoon_maize"));
    doc["replicates"] = 2;
    doc["scene"]["sample"]["spacings_per_replicate"] = 6;
    int past_an_end = 0;
    for (int seed = 1; seed <= 12; ++seed) {
        doc["seed"] = seed;
        const auto out = run(parse(doc.dump()));
        for (const char* name : {"qualified_pct", "multiple_pct", "miss_pct", "single_fill_pct"}) {
            const auto* m = metric(out, name);
            ASSERT_NE(m, nullptr) << name;
            const double a = m->per_replicate[0], b = m->per_replicate[1];
            const double half = 12.706205 * std::abs(a - b) / 2.0; // t sd / sqrt(2)
            if (0.5 * (a + b) - half < 0.0 || 0.5 * (a + b) + half > 100.0)
                ++past_an_end;
            EXPECT_GE(m->stats.ci95_low, 0.0) << name << " seed " << seed;
            EXPECT_LE(m->stats.ci95_high, 100.0) << name << " seed " << seed;
            EXPECT_LE(m->stats.ci95_low, m->stats.mean) << name;
            EXPECT_GE(m->stats.ci95_high, m->stats.mean) << name;
        }
    }
    EXPECT_GT(past_an_end, 0) << "no draw put the unclipped interval past an end: the test shows "
                                 "nothing";
}
