// Trade studies: the expansion of a request into rungs, the analysis of constructed rung results
// (intervals, errors against the reference, Pareto fronts, convergence verdicts; every expected
// number worked out by hand in the comments), and the whole flow over real HTTP with a fake
// worker: the analysis is stored by the last rung's completion, before anyone reads the study.
#include "api/trade_studies.hpp"
#include "live_server.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

using namespace sowsim;
using namespace sowsim::test;
using nlohmann::json;

namespace {

json example(const char* name) {
    std::ifstream in(std::string(SOWSIM_SERVER_SOURCE_DIR) + "/schemas/examples/" + name);
    return json::parse(in);
}

json base_job() {
    return {
        {"name", "disc"},
        {"fidelity", "analytic"},
        {"seed", 7},
        {"replicates", 3},
        {"tags", {"example"}},
        {"scene", {{"device", "horizontal_disc"}, {"sample", {{"spacings_per_replicate", 20}}}}}};
}

json request_with(json ladders) {
    return {{"name", "study"},
            {"base", base_job()},
            {"levels", {"dem_fine", "analytic", "dem_coarse"}},
            {"ladders", std::move(ladders)},
            {"indices", {"qualified_pct"}}};
}

// ---- expansion -------------------------------------------------------------------------------

TEST(TradeStudyPlan, LevelRungsThenEachLadderCoarseToFine) {
    const json req = request_with(
        {{{"setting", "time_step_fraction"}, {"level", "dem_coarse"}, {"values", {0.1, 0.35, 0.2}}},
         {{"setting", "replicates"}, {"level", "analytic"}, {"values", {5, 2}}}});
    auto plan = api::plan_trade_study(req);
    ASSERT_TRUE(plan) << plan.error().message;
    ASSERT_EQ(plan->size(), 8u);
    const char* levels[] = {"analytic", "dem_coarse", "dem_fine"};
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ((*plan)[i].spec["kind"], "level");
        EXPECT_EQ((*plan)[i].document["fidelity"], levels[i]);
        EXPECT_EQ((*plan)[i].spec["reference"], i == 2); // the finest listed level
    }
    // A larger fraction is a coarser time step: 0.35, 0.2, 0.1 whatever the order given.
    const double dt[] = {0.35, 0.2, 0.1};
    for (int k = 0; k < 3; ++k) {
        const auto& r = (*plan)[3 + k];
        EXPECT_EQ(r.spec["step"], k);
        EXPECT_DOUBLE_EQ(r.document["dem"]["time_step_fraction"].get<double>(), dt[k]);
        EXPECT_EQ(r.document["fidelity"], "dem_coarse");
        EXPECT_EQ(r.document["seed"], 7); // common random numbers
    }
    EXPECT_EQ((*plan)[3].spec["request_path"], "/ladders/0/values/1");
    EXPECT_EQ((*plan)[3].document["name"], "study | dem_coarse | time_step_fraction=0.35");
    EXPECT_EQ((*plan)[6].document["replicates"], 2);
    EXPECT_EQ((*plan)[7].document["replicates"], 5);
    EXPECT_FALSE((*plan)[6].document.contains("dem"));
    const json tags = (*plan)[0].document["tags"];
    EXPECT_NE(std::find(tags.begin(), tags.end(), "trade-study"), tags.end());
}

TEST(TradeStudyPlan, RefusalsNameTheField) {
    auto dem_at_analytic = api::plan_trade_study(request_with(
        {{{"setting", "shear_modulus_scale"}, {"level", "analytic"}, {"values", {0.05, 0.1}}}}));
    ASSERT_FALSE(dem_at_analytic);
    EXPECT_EQ(dem_at_analytic.error().fields.at(0).path, "/ladders/0/level");

    auto fractional = api::plan_trade_study(request_with(
        {{{"setting", "spheres_per_seed"}, {"level", "dem_fine"}, {"values", {4, 6.5}}}}));
    ASSERT_FALSE(fractional);
    EXPECT_EQ(fractional.error().fields.at(0).path, "/ladders/0/values/1");

    json other_ref = request_with(json::array());
    other_ref["levels"] = {"analytic", "dem_coarse"};
    other_ref["reference_level"] = "dem_fine";
    auto ref = api::plan_trade_study(other_ref);
    ASSERT_FALSE(ref);
    EXPECT_EQ(ref.error().fields.at(0).path, "/reference_level");

    json none = request_with(json::array());
    none["levels"] = json::array();
    auto empty = api::plan_trade_study(none);
    ASSERT_FALSE(empty);
    EXPECT_EQ(empty.error().fields.at(0).path, "/levels");
}

// ---- analysis --------------------------------------------------------------------------------

json stat(double mean, double half, int n) {
    return {{"mean", mean},
            {"sd", 1.0},
            {"ci95_low", mean - half},
            {"ci95_high", mean + half},
            {"n", n},
            {"per_replicate", json::array()}};
}

json result(json stats, double spacings, double cost_s, bool dem) {
    json settings = json::object();
    if (dem)
        settings = {{"cpu_s", cost_s}, {"wall_s", cost_s * 1.5}, {"particle_steps_per_s", 4e6}};
    return {{"metric_stats", std::move(stats)},
            {"sample", {{"spacings_total", spacings}}},
            {"level_settings", settings},
            {"timing", {{"wall_s", dem ? cost_s * 1.5 : cost_s}}}};
}

api::TradeRungOutcome rung(json spec, json res, std::string state = "succeeded",
                           json error = nullptr) {
    return {std::move(spec), "j_x", std::move(state), std::move(res), std::move(error)};
}

json level(const char* l) {
    return {{"kind", "level"}, {"level", l}};
}
json step(int ladder, const char* setting, double v, int k) {
    return {{"kind", "ladder"},      {"ladder", ladder}, {"setting", setting},
            {"level", "dem_coarse"}, {"value", v},       {"step", k}};
}

json analysis_request() {
    json r = request_with({{{"setting", "time_step_fraction"}, {"values", {0.35, 0.2, 0.1}}},
                           {{"setting", "shear_modulus_scale"}, {"values", {0.02, 0.05, 0.1}}}});
    r["indices"] = {"qualified_pct", "single_fill_pct"};
    return r;
}

std::vector<api::TradeRungOutcome> constructed_rungs() {
    auto q = [](double mean, double half) {
        return json{{"qualified_pct", stat(mean, half, 3)},
                    {"single_fill_pct", stat(mean - 10.0, 1.0, 3)}};
    };
    return {
        rung(level("analytic"), result(q(90, 4), 60, 0.01, false)),                  // 0
        rung(level("dem_coarse"), result(q(80, 4), 60, 10, true)),                   // 1
        rung(level("dem_fine"), result(q(78, 3), 60, 100, true)),                    // 2: reference
        rung(step(0, "time_step_fraction", 0.35, 0), result(q(70, 2), 60, 5, true)), // 3
        rung(step(0, "time_step_fraction", 0.2, 1), result(q(79, 2), 60, 20, true)), // 4
        rung(step(0, "time_step_fraction", 0.1, 2), result(q(80, 2), 60, 40, true)), // 5
        rung(step(1, "shear_modulus_scale", 0.02, 0), result(q(60, 1), 60, 8, true)), // 6
        rung(step(1, "shear_modulus_scale", 0.05, 1), result(q(70, 1), 60, 9, true)), // 7
        rung(step(1, "shear_modulus_scale", 0.1, 2), result(q(80, 1), 60, 12, true)), // 8
    };
}

TEST(TradeStudyAnalysis, ErrorsAgainstTheReferenceWithTheirIntervals) {
    const json a = api::analyze_trade_study(analysis_request(), constructed_rungs());
    EXPECT_EQ(a["reference"]["rung"], 2);
    EXPECT_TRUE(a["reference"]["note"].is_null());
    const json& rows = a["rungs"];
    // analytic: 90 - 78 = 12, half width hypot(4, 3) = 5: [7, 17], outside zero.
    const json e0 = rows[0]["error"]["qualified_pct"];
    EXPECT_DOUBLE_EQ(e0["value"].get<double>(), 12.0);
    EXPECT_DOUBLE_EQ(e0["half_width"].get<double>(), 5.0);
    EXPECT_DOUBLE_EQ(e0["ci95_low"].get<double>(), 7.0);
    EXPECT_DOUBLE_EQ(e0["ci95_high"].get<double>(), 17.0);
    EXPECT_TRUE(e0["significant"].get<bool>());
    // dem_coarse: 80 - 78 = 2 within 5.
    const json e1 = rows[1]["error"]["qualified_pct"];
    EXPECT_DOUBLE_EQ(e1["value"].get<double>(), 2.0);
    EXPECT_FALSE(e1["significant"].get<bool>());
    // The reference against itself: exactly zero.
    EXPECT_DOUBLE_EQ(rows[2]["error"]["qualified_pct"]["half_width"].get<double>(), 0.0);
    EXPECT_TRUE(rows[2]["is_reference"].get<bool>());
    // Interval of the index itself: the replicates' Student-t interval passes through.
    EXPECT_EQ(rows[3]["indices"]["qualified_pct"]["method"], "student_t_replicates");
    EXPECT_DOUBLE_EQ(rows[3]["indices"]["qualified_pct"]["ci95_low"].get<double>(), 68.0);
    // Cost: CPU seconds for DEM, the analytic level's wall time.
    EXPECT_DOUBLE_EQ(rows[1]["cost"]["cost_s"].get<double>(), 10.0);
    EXPECT_EQ(rows[1]["cost"]["cost_source"], "cpu_s");
    EXPECT_DOUBLE_EQ(rows[1]["cost"]["wall_s"].get<double>(), 15.0);
    EXPECT_DOUBLE_EQ(rows[1]["cost"]["particle_steps_per_s"].get<double>(), 4e6);
    EXPECT_EQ(rows[0]["cost"]["cost_source"], "wall_s");
    EXPECT_TRUE(rows[0]["cost"]["cpu_s"].is_null());
}

TEST(TradeStudyAnalysis, ParetoFrontOfErrorAgainstCost) {
    const json a = api::analyze_trade_study(analysis_request(), constructed_rungs());
    // By cost: analytic 0.01 (|e| 12), dt 0.35 5 (8), G 0.02 8 (18), G 0.05 9 (8), coarse 10 (2),
    // G 0.1 12 (2), dt 0.2 20 (1), dt 0.1 40 (2), fine 100 (0): the front keeps each rung closer
    // than every cheaper one.
    EXPECT_EQ(a["pareto"]["qualified_pct"], json({0, 3, 1, 4, 2}));
}

TEST(TradeStudyAnalysis, ConvergenceVerdictPerLadder) {
    const json a = api::analyze_trade_study(analysis_request(), constructed_rungs());
    const json& dt = a["ladders"][0];
    // dt: 0.2 -> 0.1 moves 1 within hypot(2, 2) = 2.83; 0.35 is 10 away: converged from 0.2.
    EXPECT_EQ(dt["setting"], "time_step_fraction");
    EXPECT_EQ(dt["per_index"]["qualified_pct"]["verdict"], "converged");
    EXPECT_DOUBLE_EQ(dt["per_index"]["qualified_pct"]["converged_from"].get<double>(), 0.2);
    EXPECT_FALSE(dt["per_index"]["qualified_pct"]["against_finest"][0]["within"].get<bool>());
    EXPECT_TRUE(dt["per_index"]["qualified_pct"]["against_finest"][1]["within"].get<bool>());
    // single fill follows qualified - 10 with half width 1: 79 - 80 = 1 within hypot(1, 1).
    EXPECT_EQ(dt["per_index"]["single_fill_pct"]["verdict"], "converged");
    EXPECT_EQ(dt["verdict"], "converged");
    // G: 0.05 -> 0.1 still moves 10 against hypot(1, 1) = 1.41.
    const json& g = a["ladders"][1];
    EXPECT_EQ(g["per_index"]["qualified_pct"]["verdict"], "not_converged");
    EXPECT_TRUE(g["per_index"]["qualified_pct"]["converged_from"].is_null());
    EXPECT_EQ(g["verdict"], "not_converged");
    EXPECT_EQ(g["not_converged"], json({"qualified_pct", "single_fill_pct"}));
}

TEST(TradeStudyAnalysis, SingleReplicateIntervalsFromTheSpacings) {
    json req = analysis_request();
    req["indices"] = {"qualified_pct", "precision_iso_pct", "cv_qualified_pct", "single_fill_pct"};
    req["ladders"] = json::array();
    json one = {{"qualified_pct", stat(80, 0, 1)},
                {"precision_iso_pct", stat(20, 0, 1)},
                {"cv_qualified_pct", stat(25, 0, 1)},
                {"single_fill_pct", stat(90, 0, 1)}};
    const json a =
        api::analyze_trade_study(req, {rung(level("dem_fine"), result(one, 100, 1, true))});
    const json& idx = a["rungs"][0]["indices"];
    // Wilson, p = 0.8 of n = 100: centre 78.890 %, half 7.773 %; around the observed 80 % the
    // wider side is 7.773 + 1.110 = 8.883 %.
    EXPECT_EQ(idx["qualified_pct"]["method"], "wilson_spacings");
    EXPECT_NEAR(idx["qualified_pct"]["half_width"].get<double>(), 8.8829, 1e-3);
    EXPECT_NEAR(idx["qualified_pct"]["ci95_low"].get<double>(), 71.1171, 1e-3);
    EXPECT_NEAR(idx["qualified_pct"]["ci95_high"].get<double>(), 86.6633, 1e-3);
    // s/L over m = 80 qualified spacings: 1.96 * 20 / sqrt(2 * 79) = 3.1185.
    EXPECT_EQ(idx["precision_iso_pct"]["method"], "normal_theory_sd");
    EXPECT_NEAR(idx["precision_iso_pct"]["half_width"].get<double>(), 3.1185, 1e-3);
    // CV 25 %: 1.96 * 25 * sqrt((0.5 + 0.0625) / 79) = 4.1346.
    EXPECT_NEAR(idx["cv_qualified_pct"]["half_width"].get<double>(), 4.1346, 1e-3);
    // A fill share has no count in the result: no interval, said so.
    EXPECT_EQ(idx["single_fill_pct"]["method"], "none");
    EXPECT_TRUE(idx["single_fill_pct"]["half_width"].is_null());
}

// Two replicates of 40 spacings as a DEM result states them: the Student-t interval over the two
// replicate shares (t(0.975, 1) = 12.7) reaches past 0 and 100.
json two_replicates(double q1, double q2, double fill1, double fill2, double cells) {
    auto st = [](double a, double b) {
        const double mean = 0.5 * (a + b), half = 12.706205 * std::abs(a - b) / 2.0;
        return json{{"mean", mean},
                    {"sd", std::abs(a - b) / std::sqrt(2.0)},
                    {"ci95_low", mean - half - 60.0}, // as wide as session 6's +-60-90 points
                    {"ci95_high", mean + half + 60.0},
                    {"n", 2},
                    {"per_replicate", {a, b}}};
    };
    return {
        {"metric_stats",
         {{"qualified_pct", st(q1, q2)},
          {"single_fill_pct", st(fill1, fill2)},
          {"fill_cells_counted", {{"mean", cells}, {"n", 2}, {"per_replicate", {cells, cells}}}}}},
        {"sample", {{"spacings_per_replicate", {40, 40}}, {"spacings_total", 80}}},
        {"level_settings", {{"cpu_s", 20.0}}},
        {"timing", {{"wall_s", 30.0}}}};
}

TEST(TradeStudyAnalysis, ShareIntervalsFromPooledCountsStayInsideZeroToHundred) {
    json req = analysis_request();
    req["ladders"] = json::array();
    // 30/40 and 32/40 spacings qualified; 20/36 and 21/36 cells single.
    const json a = api::analyze_trade_study(
        req, {rung(level("dem_fine"),
                   two_replicates(75.0, 80.0, 100.0 * 20 / 36, 100.0 * 21 / 36, 36))});
    const json& q = a["rungs"][0]["indices"]["qualified_pct"];
    // Wilson of 62 of 80 (X^2 = 0.29 on 1 df: no overdispersion): [67.213, 85.267] %.
    EXPECT_EQ(q["method"], "wilson_pooled_counts");
    EXPECT_EQ(q["n"], 80);
    EXPECT_DOUBLE_EQ(q["overdispersion"].get<double>(), 1.0);
    EXPECT_NEAR(q["ci95_low"].get<double>(), 67.2132, 1e-3);
    EXPECT_NEAR(q["ci95_high"].get<double>(), 85.2668, 1e-3);
    // Fill shares now have their counts: 41 of 72 cells, [45.443, 67.742] %.
    const json& f = a["rungs"][0]["indices"]["single_fill_pct"];
    EXPECT_EQ(f["method"], "wilson_pooled_counts");
    EXPECT_NEAR(f["mean"].get<double>(), 100.0 * 41 / 72, 1e-9);
    EXPECT_NEAR(f["ci95_low"].get<double>(), 45.4433, 1e-3);
    EXPECT_NEAR(f["ci95_high"].get<double>(), 67.7421, 1e-3);
    for (const char* n : {"qualified_pct", "single_fill_pct"}) {
        const json& iv = a["rungs"][0]["indices"][n];
        EXPECT_GE(iv["ci95_low"].get<double>(), 0.0) << n;
        EXPECT_LE(iv["ci95_high"].get<double>(), 100.0) << n;
    }
    // Without per-replicate counts the t-interval is clipped to [0, 100] and says so.
    json bare = two_replicates(75.0, 80.0, 50.0, 60.0, 36);
    bare["sample"].erase("spacings_per_replicate");
    bare["metric_stats"].erase("fill_cells_counted");
    const json b = api::analyze_trade_study(req, {rung(level("dem_fine"), bare)});
    const json& qb = b["rungs"][0]["indices"]["qualified_pct"];
    EXPECT_EQ(qb["method"], "student_t_replicates_clipped");
    EXPECT_DOUBLE_EQ(qb["ci95_low"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(qb["ci95_high"].get<double>(), 100.0);
}

TEST(TradeStudyAnalysis, LadderWithIntervalsWiderThanTheMarginIsInconclusive) {
    json req = analysis_request();
    req["ladders"] = {{{"setting", "shear_modulus_scale"}, {"values", {0.05, 0.1}}}};
    req["indices"] = {"qualified_pct"};
    auto at = [](double q1, double q2) { return two_replicates(q1, q2, 50, 50, 36); };
    const std::vector<api::TradeRungOutcome> same = {
        rung(level("dem_fine"), at(75, 80)),
        rung(step(0, "shear_modulus_scale", 0.05, 0), at(75, 80)),
        rung(step(0, "shear_modulus_scale", 0.1, 1), at(80, 75))};
    // Equal shares, 62 of 80 each: the difference is 0 +- 12.89 points (Newcombe), wider than the
    // default 5-point margin: nothing is shown either way.
    json a = api::analyze_trade_study(req, same);
    const json& per = a["ladders"][0]["per_index"]["qualified_pct"];
    EXPECT_EQ(per["verdict"], "inconclusive");
    EXPECT_NEAR(per["against_finest"][0]["half_width"].get<double>(), 12.8896, 1e-3);
    EXPECT_EQ(a["ladders"][0]["verdict"], "inconclusive");
    EXPECT_EQ(a["ladders"][0]["inconclusive"], json({"qualified_pct"}));
    EXPECT_DOUBLE_EQ(a["convergence"]["margin"].get<double>(), 5.0);
    // A margin the intervals can resolve (15 points > 12.89) makes the same rungs converged.
    req["convergence_margin"] = 15.0;
    a = api::analyze_trade_study(req, same);
    EXPECT_EQ(a["ladders"][0]["verdict"], "converged");
    EXPECT_EQ(a["convergence"]["margin_source"], "request");
    // A move larger than the interval (62/80 against 32/80) has not converged at any margin.
    std::vector<api::TradeRungOutcome> moved = same;
    moved[1] = rung(step(0, "shear_modulus_scale", 0.05, 0), at(40, 40));
    a = api::analyze_trade_study(req, moved);
    EXPECT_EQ(a["ladders"][0]["verdict"], "not_converged");
}

TEST(TradeStudyAnalysis, LadderThatNeverChangedItsSettingIsNotRefined) {
    json req = analysis_request();
    req["ladders"] = {{{"setting", "time_step_fraction"}, {"values", {0.35, 0.25}}}};
    const char* hertz = "Hertz contact duration at 0.9 m/s: t_c 3.255e-05 s / 10.5";
    auto dem = [&](double q, const char* dt, double fraction) {
        json r = result({{"qualified_pct", stat(q, 2, 3)}, {"single_fill_pct", stat(q, 2, 3)}}, 60,
                        2, true);
        r["level_settings"]["dt_s"] = dt;
        char why[160];
        std::snprintf(why, sizeof why, "%s (the level's %g T_R would give 4e-06 s)", hertz,
                      fraction);
        r["level_settings"]["dt_limited_by"] = why;
        return r;
    };
    std::vector<api::TradeRungOutcome> rungs = {
        rung(level("dem_fine"), result({{"qualified_pct", stat(75, 2, 3)}}, 60, 50, true)),
        rung(step(0, "time_step_fraction", 0.35, 0), dem(75, "3.1e-06", 0.35)),
        rung(step(0, "time_step_fraction", 0.25, 1), dem(75, "3.1e-06", 0.25))};
    json a = api::analyze_trade_study(req, rungs);
    EXPECT_DOUBLE_EQ(a["rungs"][1]["effective"]["dt_s"].get<double>(), 3.1e-6);
    // Identical runs agree to 0 +- 2.83 points, inside the 5-point margin: without the check
    // this ladder would read converged.
    const json& ladder = a["ladders"][0];
    EXPECT_EQ(ladder["verdict"], "not_refined");
    EXPECT_EQ(ladder["per_index"]["qualified_pct"]["verdict"], "not_refined");
    EXPECT_TRUE(ladder["per_index"]["qualified_pct"]["converged_from"].is_null());
    EXPECT_EQ(ladder["not_converged"], json::array());
    EXPECT_EQ(ladder["inconclusive"], json::array());
    const std::string note = ladder["note"].get<std::string>();
    // The limit is named once, without the rung's own Rayleigh step that follows it.
    EXPECT_EQ(note.rfind(std::string("dt limited by ") + hertz +
                             " at every rung (time_step_fraction 0.35, 0.25): each ran dt = "
                             "3.1e-06 s",
                         0),
              0u)
        << note;
    EXPECT_EQ(note.find("the level's"), std::string::npos) << note;

    // With the time step refined the same indices give a convergence verdict.
    rungs[2] = rung(step(0, "time_step_fraction", 0.25, 1), dem(75, "2.2e-06", 0.25));
    a = api::analyze_trade_study(req, rungs);
    EXPECT_EQ(a["ladders"][0]["verdict"], "converged");
    EXPECT_TRUE(a["ladders"][0]["note"].is_null());

    // A shear-modulus ladder the level ran at one scale is not refined either.
    req["ladders"] = {{{"setting", "shear_modulus_scale"}, {"values", {0.02, 0.05}}}};
    for (std::size_t r = 1; r < 3; ++r) {
        rungs[r].spec =
            step(0, "shear_modulus_scale", r == 1 ? 0.02 : 0.05, static_cast<int>(r) - 1);
        rungs[r].result["level_settings"]["shear_modulus_scale"] = "0.05";
    }
    a = api::analyze_trade_study(req, rungs);
    EXPECT_EQ(a["ladders"][0]["verdict"], "not_refined");
    EXPECT_NE(a["ladders"][0]["note"].get<std::string>().find(
                  "every rung ran shear_modulus_scale = 0.05 at every rung "
                  "(shear_modulus_scale 0.02, 0.05)"),
              std::string::npos)
        << a["ladders"][0]["note"];
    rungs[1].result["level_settings"]["shear_modulus_scale"] = "0.02";
    a = api::analyze_trade_study(req, rungs);
    EXPECT_EQ(a["ladders"][0]["verdict"], "converged");
}

TEST(TradeStudyAnalysis, CancelledRungsLeaveAPartialAnalysisNamingThem) {
    json req = analysis_request();
    req["ladders"] = {{{"setting", "time_step_fraction"}, {"values", {0.35, 0.25, 0.15}}}};
    json q = {{"qualified_pct", stat(85, 2, 3)}, {"single_fill_pct", stat(80, 2, 3)}};
    auto dem = [&](const char* dt) {
        json r = result(q, 60, 10, true);
        r["level_settings"]["dt_s"] = dt;
        return r;
    };
    std::vector<api::TradeRungOutcome> rungs = {
        rung(level("analytic"), result(q, 60, 0.01, false)),
        rung(level("dem_coarse"), dem("3e-06")),
        rung(level("dem_fine"), nullptr, "cancelled"),
        rung(step(0, "time_step_fraction", 0.35, 0), dem("4e-06")),
        rung(step(0, "time_step_fraction", 0.25, 1), dem("3e-06")),
        rung(step(0, "time_step_fraction", 0.15, 2), nullptr, "cancelled")};
    json a = api::analyze_trade_study(req, rungs, true);
    const json& p = a["partial"];
    ASSERT_TRUE(p.is_object()) << a.dump();
    EXPECT_EQ(p["study_cancelled"], true);
    EXPECT_EQ(p["cancelled_rungs"], json({2, 5}));
    EXPECT_EQ(p["cancelled"], json({"dem_fine", "dem_coarse time_step_fraction=0.15"}));
    EXPECT_EQ(p["note"], "the study was cancelled: this analysis covers the 4 of 6 rungs that "
                         "finished; cancelled: dem_fine, dem_coarse time_step_fraction=0.15");
    // The cancelled reference hands over to the finest level rung that finished.
    EXPECT_EQ(a["reference"]["level"], "dem_coarse");
    EXPECT_NE(a["reference"]["note"].get<std::string>().find("dem_fine rung is cancelled"),
              std::string::npos);
    EXPECT_EQ(a["rungs"][2]["status"], "cancelled");
    EXPECT_TRUE(a["rungs"][2]["error"]["qualified_pct"].is_null());
    // The ladder is judged on the two finest rungs that ran and names the one it lacks.
    EXPECT_EQ(a["ladders"][0]["rungs_ok"], json({3, 4}));
    EXPECT_EQ(a["ladders"][0]["rungs_cancelled"], json({5}));
    EXPECT_EQ(a["ladders"][0]["verdict"], "converged");

    // Every rung finished: no partial mark, whether or not the request asked to cancel.
    rungs[2] = rung(level("dem_fine"), dem("2e-06"));
    rungs[5] = rung(step(0, "time_step_fraction", 0.15, 2), dem("2e-06"));
    EXPECT_TRUE(api::analyze_trade_study(req, rungs)["partial"].is_null());
    EXPECT_EQ(api::analyze_trade_study(req, rungs, true)["partial"]["cancelled_rungs"],
              json::array());
}

TEST(TradeStudyAnalysis, RefusedReferenceFallsBackToTheFinestThatRan) {
    json req = analysis_request();
    req["ladders"] = json::array();
    json q = {{"qualified_pct", stat(85, 2, 3)}, {"single_fill_pct", stat(80, 2, 3)}};
    const json a = api::analyze_trade_study(
        req, {rung(level("analytic"), result(q, 60, 0.01, false)),
              rung(level("dem_coarse"), result(q, 60, 10, true)),
              rung(level("dem_fine"), nullptr, "failed",
                   {{"code", "unsupported"}, {"message", "no clump fits the slot"}})});
    EXPECT_EQ(a["rungs"][2]["status"], "refused");
    EXPECT_EQ(a["rungs"][2]["problem"]["message"], "no clump fits the slot");
    EXPECT_EQ(a["reference"]["rung"], 1);
    EXPECT_EQ(a["reference"]["level"], "dem_coarse");
    EXPECT_NE(a["reference"]["note"].get<std::string>().find("dem_fine rung is refused"),
              std::string::npos);
    EXPECT_DOUBLE_EQ(a["rungs"][0]["error"]["qualified_pct"]["value"].get<double>(), 0.0);
    EXPECT_TRUE(a["rungs"][2]["error"]["qualified_pct"].is_null());
}

TEST(TradeStudyAnalysis, CsvTradeTable) {
    const json a = api::analyze_trade_study(analysis_request(), constructed_rungs());
    const std::string csv = api::trade_table_csv(a);
    const std::string header = csv.substr(0, csv.find("\r\n"));
    EXPECT_EQ(header.rfind("rung,kind,level,setting,value,state,status,is_reference,job_id,"
                           "cpu_s,wall_s,particle_steps_per_s,cost_s,qualified_pct,"
                           "qualified_pct_ci95_low,qualified_pct_ci95_high,qualified_pct_error,",
                           0),
              0u)
        << header;
    EXPECT_NE(
        csv.find("\r\n0,level,analytic,,,succeeded,ok,false,j_x,,0.01,,0.01,90,86,94,12,7,17,"),
        std::string::npos)
        << csv;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 10); // header + 9 rungs
}

// ---- over HTTP with a fake worker -----------------------------------------------------------

httplib::Result post(httplib::Client& c, const std::string& path, const json& body,
                     const std::string& token = kClientToken) {
    return c.Post(path.c_str(), LiveServer::bearer(token), body.dump(), "application/json");
}

// Completes every leased rung with a result whose qualified index is a known function of the
// rung: 90 at analytic, 80 at the DEM levels, and along the dt ladder 80 - 100 * (dt - 0.1).
// The fake worker's result for one leased rung; returns the completion's HTTP status.
int complete_rung(httplib::Client& c, const json& j) {
    const json& doc = j["document"];
    const std::string fidelity = doc["fidelity"];
    double q = fidelity == "analytic" ? 90.0 : 80.0;
    if (doc.contains("dem") && doc["dem"].contains("time_step_fraction"))
        q = 80.0 - 100.0 * (doc["dem"]["time_step_fraction"].get<double>() - 0.1);
    const json res = {{"device", doc["scene"]["device"]},
                      {"fidelity", fidelity},
                      {"replicates", doc["replicates"]},
                      {"metrics", {{"qualified_pct", q}}},
                      {"metric_stats", {{"qualified_pct", stat(q, 1.5, 3)}}},
                      {"sample", {{"spacings_total", 60}}},
                      {"level_settings", fidelity == "analytic"
                                             ? json::object()
                                             : json{{"cpu_s", 3.0}, {"wall_s", 4.0}}},
                      {"timing", {{"wall_s", 0.002}}}};
    httplib::MultipartFormDataItems items = {
        {"job_id", j["id"], "", ""},
        {"attempt", std::to_string(j["attempt"].get<int>()), "", ""},
        {"worker_id", "fake", "", ""},
        {"lease_token", j["lease_token"], "", ""},
        {"result", res.dump(), "r.json", "application/json"}};
    auto up = c.Post("/v1/workers/complete", LiveServer::bearer(kWorkerToken), items);
    EXPECT_TRUE(up) << "no answer";
    return up ? up->status : 0;
}

int run_rungs(httplib::Client& c) {
    int done = 0;
    for (;;) {
        const json jobs =
            body_json(post(c, "/v1/workers/lease", {{"worker_id", "fake"}, {"max_jobs", 64}},
                           kWorkerToken))["jobs"];
        if (jobs.empty())
            return done;
        for (const auto& j : jobs) {
            if (done == 0) {
                // The one rung whose result cannot be checked yet: the study must wait for it.
                auto s = body_json(c.Get("/v1/trade-studies"))["items"][0];
                EXPECT_EQ(s["state"], "running");
            }
            EXPECT_EQ(complete_rung(c, j), 200);
            ++done;
        }
    }
}

api::Bridges test_bridges() {
    api::Bridges b = app::sim_core_bridges();
    b.validate_result = nullptr; // the fake worker posts the parts the analysis reads
    return b;
}

json http_request() {
    json base = example("horizontal_disc_maize_self.json");
    base["replicates"] = 3;
    base["scene"]["sample"]["spacings_per_replicate"] = 20;
    base["scene"].erase("compensation"); // the DEM levels do not model it
    return {{"name", "disc study"},
            {"base", base},
            {"levels", {"analytic", "dem_coarse"}},
            {"ladders", {{{"setting", "time_step_fraction"}, {"values", {0.35, 0.1, 0.2}}}}},
            {"indices", {"qualified_pct"}}};
}

TEST(TradeStudies, LastRungCompletionStoresTheAnalysis) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.validate_trade_study)
        GTEST_SKIP() << "schema module not in this build";
    auto c = s.client();
    auto r = post(c, "/v1/trade-studies", http_request());
    ASSERT_EQ(r->status, 201) << r->body;
    const std::string id = body_json(r)["id"];
    EXPECT_EQ(body_json(r)["n_rungs"], 5);
    EXPECT_EQ(body_json(r)["spec"]["reference_level"].is_null(), true);
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 5u);

    EXPECT_EQ(run_rungs(c), 5);
    // Read from the store, not through GET: the completion path stored it.
    auto stored = s.store().get_trade_study(id);
    ASSERT_TRUE(stored);
    EXPECT_EQ(stored->state, "completed");
    ASSERT_TRUE(stored->analysis_json);
    const json a = json::parse(*stored->analysis_json);
    EXPECT_EQ(a["reference"]["level"], "dem_coarse");
    // analytic 90 against dem_coarse 80: error 10, half width hypot(1.5, 1.5) = 2.12.
    EXPECT_DOUBLE_EQ(a["rungs"][0]["error"]["qualified_pct"]["value"].get<double>(), 10.0);
    EXPECT_NEAR(a["rungs"][0]["error"]["qualified_pct"]["half_width"].get<double>(), 2.1213, 1e-4);
    // dt 0.35, 0.2, 0.1 -> 55, 70, 80: the last step moves 10 > 2.12, not converged.
    EXPECT_EQ(a["ladders"][0]["verdict"], "not_converged");
    EXPECT_EQ(a["rungs"][2]["spec"]["value"], 0.35);

    const json got = body_json(c.Get(("/v1/trade-studies/" + id).c_str()));
    EXPECT_EQ(got["state"], "completed");
    EXPECT_EQ(got["rungs"].size(), 5u);
    EXPECT_EQ(got["rungs"][3]["spec"]["setting"], "time_step_fraction");
    const json job =
        body_json(c.Get(("/v1/jobs/" + got["rungs"][3]["job_id"].get<std::string>()).c_str()));
    EXPECT_EQ(job["name"], "disc study | dem_coarse | time_step_fraction=0.2");
    auto csv = c.Get(("/v1/trade-studies/" + id + "?format=csv").c_str());
    ASSERT_EQ(csv->status, 200);
    EXPECT_EQ(csv->get_header_value("Content-Type").substr(0, 8), "text/csv");
    EXPECT_EQ(std::count(csv->body.begin(), csv->body.end(), '\n'), 6);
    EXPECT_EQ(post(c, "/v1/trade-studies/" + id + "/cancel", json::object())->status, 409);
}

TEST(TradeStudies, BadRequestsNameTheFieldAndCreateNothing) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.validate_trade_study)
        GTEST_SKIP() << "schema module not in this build";
    auto c = s.client();
    json unknown = http_request();
    unknown["ladders"][0]["colour"] = 1;
    auto u = post(c, "/v1/trade-studies", unknown);
    EXPECT_EQ(u->status, 422) << u->body;
    EXPECT_EQ(body_json(u)["errors"][0]["path"], "/ladders/0/colour");
    json unstable = http_request();
    unstable["ladders"][0]["values"] = {0.35, 1.5}; // above the job schema's maximum of 1
    auto st = post(c, "/v1/trade-studies", unstable);
    EXPECT_EQ(st->status, 422) << st->body;
    json bad_rung = http_request();
    bad_rung["ladders"][0] = {
        {"setting", "spacings_per_replicate"}, {"level", "analytic"}, {"values", {20, 1000000000}}};
    auto b = post(c, "/v1/trade-studies", bad_rung);
    EXPECT_EQ(b->status, 422) << b->body;
    EXPECT_EQ(body_json(b)["errors"][0]["path"], "/ladders/0/values/1") << b->body;
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 0u);
    EXPECT_EQ(body_json(c.Get("/v1/trade-studies"))["items"].size(), 0u);
}

TEST(TradeStudies, CancelStopsEveryRung) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.validate_trade_study)
        GTEST_SKIP() << "schema module not in this build";
    auto c = s.client();
    const std::string id = body_json(post(c, "/v1/trade-studies", http_request()))["id"];
    post(c, "/v1/workers/lease", {{"worker_id", "w"}, {"max_jobs", 1}}, kWorkerToken);
    auto r = post(c, "/v1/trade-studies/" + id + "/cancel", json::object());
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(body_json(r)["state"], "cancelled");
    EXPECT_EQ(body_json(r)["progress"]["by_state"]["cancelled"], 4);
    EXPECT_EQ(body_json(c.Get(("/v1/trade-studies?state=cancelled")))["items"].size(), 1u);
}

TEST(TradeStudies, CancelledStudyStoresAPartialAnalysisOnceItsLastRungEnds) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.validate_trade_study)
        GTEST_SKIP() << "schema module not in this build";
    auto c = s.client();
    const std::string id = body_json(post(c, "/v1/trade-studies", http_request()))["id"];
    // Two rungs finish (analytic, dem_coarse), one is still leased when the user cancels.
    const json first = body_json(
        post(c, "/v1/workers/lease", {{"worker_id", "w"}, {"max_jobs", 3}}, kWorkerToken))["jobs"];
    ASSERT_EQ(first.size(), 3u);
    EXPECT_EQ(complete_rung(c, first[0]), 200);
    EXPECT_EQ(complete_rung(c, first[1]), 200);
    auto r = post(c, "/v1/trade-studies/" + id + "/cancel", json::object());
    ASSERT_EQ(r->status, 200) << r->body;
    // The running rung has not ended: no analysis yet, and none is made up.
    EXPECT_TRUE(body_json(r)["analysis"].is_null()) << r->body;
    EXPECT_EQ(body_json(r)["progress"]["by_state"]["cancelled"], 2);
    // Its worker's result comes after the cancel, which wins: that ends the last rung.
    EXPECT_EQ(complete_rung(c, first[2]), 409);
    auto stored = s.store().get_trade_study(id);
    ASSERT_TRUE(stored);
    EXPECT_EQ(stored->state, "cancelled");
    ASSERT_TRUE(stored->analysis_json) << "the finished rungs' analysis was not kept";
    const json a = json::parse(*stored->analysis_json);
    const json& p = a["partial"];
    EXPECT_EQ(p["study_cancelled"], true);
    // Rungs: analytic, dem_coarse, then dt 0.35 (running), 0.2 and 0.1 (queued).
    EXPECT_EQ(p["cancelled_rungs"], json({2, 3, 4})) << p;
    EXPECT_EQ(p["cancelled"],
              json({"dem_coarse time_step_fraction=0.35", "dem_coarse time_step_fraction=0.2",
                    "dem_coarse time_step_fraction=0.1"}));
    EXPECT_EQ(a["reference"]["level"], "dem_coarse");
    EXPECT_DOUBLE_EQ(a["rungs"][0]["error"]["qualified_pct"]["value"].get<double>(), 10.0);
    EXPECT_EQ(a["ladders"][0]["verdict"], "undetermined"); // none of its rungs ran
    EXPECT_EQ(a["ladders"][0]["rungs_cancelled"], json({2, 3, 4}));
    const std::string stored_analysis = *stored->analysis_json;
    // The CSV trade table of the finished rungs is served; the study stays cancelled.
    auto csv = c.Get(("/v1/trade-studies/" + id + "?format=csv").c_str());
    ASSERT_EQ(csv->status, 200) << csv->body;
    EXPECT_EQ(std::count(csv->body.begin(), csv->body.end(), '\n'), 6);
    // Computed once: a later settle (server start) leaves it as it is.
    api::settle_running_trade_studies(s.service->context());
    EXPECT_EQ(*s.store().get_trade_study(id)->analysis_json, stored_analysis);
    EXPECT_TRUE(s.store().unsettled_trade_studies()->empty());
}

TEST(TradeStudies, CancelWithNoRungRunningSettlesAtOnce) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.validate_trade_study)
        GTEST_SKIP() << "schema module not in this build";
    auto c = s.client();
    const std::string id = body_json(post(c, "/v1/trade-studies", http_request()))["id"];
    const json first = body_json(
        post(c, "/v1/workers/lease", {{"worker_id", "w"}, {"max_jobs", 1}}, kWorkerToken))["jobs"];
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(complete_rung(c, first[0]), 200);
    auto r = post(c, "/v1/trade-studies/" + id + "/cancel", json::object());
    ASSERT_EQ(r->status, 200) << r->body;
    // No worker will report again: the cancel itself stores the analysis of the one rung.
    const json a = body_json(r)["analysis"];
    ASSERT_TRUE(a.is_object()) << r->body;
    EXPECT_EQ(a["partial"]["cancelled_rungs"], json({1, 2, 3, 4}));
    EXPECT_EQ(a["rungs"][0]["status"], "ok");
    EXPECT_EQ(a["reference"]["level"], "analytic");
    EXPECT_EQ(body_json(r)["state"], "cancelled");
}

} // namespace
