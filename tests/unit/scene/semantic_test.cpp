// Semantic validation: values each inside the schema's ranges but physically impossible or
// inconsistent together. Figures from spec/devices.md.
#include "test_files.hpp"

#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using sowsim::ErrorCode;
using namespace sowsim::scene;

namespace {
std::string job(const std::string& scene) {
    return R"({"scene": )" + scene + "}";
}

// Expects an invalid_value error with one field at `path`; returns its message.
std::string expect_invalid(const std::string& scene, const std::string& path) {
    auto r = parse_job_document(job(scene));
    EXPECT_FALSE(r.ok()) << scene;
    if (r.ok())
        return {};
    EXPECT_EQ(r.error().code, ErrorCode::invalid_value) << r.error().message;
    const auto& f = r.error().fields;
    const bool found = std::any_of(f.begin(), f.end(),
                                   [&](const sowsim::FieldError& e) { return e.path == path; });
    EXPECT_TRUE(found) << "no error at " << path
                       << "; first: " << (f.empty() ? "" : f[0].path + " " + f[0].message);
    for (const auto& e : f)
        if (e.path == path)
            return e.message;
    return {};
}

JobSpec expect_ok(const std::string& scene) {
    auto r = parse_job_document(job(scene));
    EXPECT_TRUE(r.ok()) << scene << " -> " << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r.value()) : JobSpec{};
}

std::string wheel_at(double rpm, const std::string& extra = "") {
    return R"({"device": "cell_wheel", "operating": {"meter_speed_rpm": )" + std::to_string(rpm) +
           R"(, "spacing_m": 0.04)" + extra + "}}";
}
} // namespace

TEST(Semantics, GinsengEdgeDropLimitIs49_6Rpm) {
    // n <= 30/(pi R) (D_n - d0/2) sqrt(g/d0) with D_n = 8.1 mm, d0 = (4.7 + 3.0)/2 mm: 49.6 r/min.
    EXPECT_TRUE(expect_ok(wheel_at(49.0)).warnings.empty());
    expect_ok(wheel_at(49.6));
    const std::string msg = expect_invalid(wheel_at(50.5), "/scene/operating/meter_speed_rpm");
    EXPECT_NE(msg.find("49.6"), std::string::npos) << msg;
    EXPECT_NE(msg.find("allow_beyond_limit"), std::string::npos) << msg;
    // Forced: accepted with a warning.
    auto forced = expect_ok(wheel_at(60.0, R"(, "allow_beyond_limit": true)"));
    ASSERT_EQ(forced.warnings.size(), 1u);
    EXPECT_NE(forced.warnings[0].find("exceeds"), std::string::npos);
    EXPECT_TRUE(forced.scene.allow_beyond_limit);
    // A derived meter speed is blamed on the planter speed: 2 km/h at 4 cm with 20 cells = 41.7
    // r/min is fine; 3 km/h = 62.5 r/min is not.
    expect_ok(
        R"({"device": "cell_wheel", "operating": {"planter_speed_kmh": 2, "spacing_m": 0.04}})");
    expect_invalid(
        R"({"device": "cell_wheel", "operating": {"planter_speed_kmh": 3, "spacing_m": 0.04}})",
        "/scene/operating/planter_speed_kmh");
    // The derived opening B + A1 = 8.5 mm raises the limit to about 52.8 r/min.
    expect_ok(R"({"device": "cell_wheel", "geometry": {"opening_override_mm": null},
                  "operating": {"meter_speed_rpm": 52, "spacing_m": 0.04}})");
}

TEST(Semantics, CellSmallerThanTheSeed) {
    // L_max = 5.8 + 2 x 0.35 = 6.5 mm: a 6.4 mm cell cannot hold the seed.
    auto m = expect_invalid(R"({"device": "cell_wheel", "geometry": {"cell_length_mm": 6.4}})",
                            "/scene/geometry/cell_length_mm");
    EXPECT_NE(m.find("6.5"), std::string::npos) << m;
    expect_invalid(R"({"device": "cell_wheel", "geometry": {"cell_depth_mm": 3.5}})",
                   "/scene/geometry/cell_depth_mm");
    expect_invalid(R"({"device": "horizontal_disc", "geometry": {"cell_length_mm": 10}})",
                   "/scene/geometry/cell_length_mm");
}

TEST(Semantics, GuideSlotMustExceedTheFrictionAngle) {
    auto m = expect_invalid(R"({"device": "cell_wheel", "geometry": {"guide_slot_angle_deg": 20}})",
                            "/scene/geometry/guide_slot_angle_deg");
    EXPECT_NE(m.find("24.6"), std::string::npos) << m;
    expect_ok(R"({"device": "cell_wheel", "geometry": {"guide_slot_angle_deg": 25}})");
    expect_ok(R"({"device": "cell_wheel", "geometry": {"guide_slot_angle_deg": 90}})");
}

TEST(Semantics, OperatingPointMustBeConsistent) {
    // n = 1000 v / (1080 L): 5 km/h at 0.20 m gives 23.15 r/min.
    expect_ok(R"({"device": "horizontal_disc", "operating": {"planter_speed_kmh": 5,
                  "spacing_m": 0.2, "meter_speed_rpm": 23.15}})");
    auto m = expect_invalid(R"({"device": "horizontal_disc", "operating": {"planter_speed_kmh": 5,
                  "spacing_m": 0.2, "meter_speed_rpm": 30}})",
                            "/scene/operating");
    EXPECT_NE(m.find("disagree"), std::string::npos) << m;
    expect_invalid(R"({"device": "horizontal_disc", "operating": {"planter_speed_kmh": 5}})",
                   "/scene/operating");
}

TEST(Semantics, MaterialsByExactName) {
    auto m = expect_invalid(R"({"device": "cell_wheel", "seeds": {"material": "ginseng"}})",
                            "/scene/seeds/material");
    EXPECT_NE(m.find("unknown material"), std::string::npos);
    expect_invalid(R"({"device": "cell_wheel", "seeds": {"material": "ABS"}})",
                   "/scene/seeds/material");
    // Any seed material of the file is accepted by name (the analytic level uses none of its
    // values, so no reliability warning there).
    auto spec = expect_ok(R"({"device": "finger_spoon", "seeds": {"material": "soybean",
                              "mixture": [{"class": "maize_round_large"}]}})");
    EXPECT_EQ(spec.scene.seed_material->density_kg_m3, 1200.0);
}

TEST(Semantics, FingerSpoonClampingWidthAgainstSeedThickness) {
    // W >= 1.2 t: round large t = 5.43 mm needs W >= 6.52 mm.
    auto m = expect_invalid(R"({"device": "finger_spoon", "geometry": {"clamping_width_mm": 6.0}})",
                            "/scene/geometry/clamping_width_mm");
    EXPECT_NE(m.find("6.52"), std::string::npos) << m;
    expect_ok(R"({"device": "finger_spoon", "geometry": {"clamping_width_mm": 6.6}})");
}

TEST(Semantics, FingerSpoonClampingLimit) {
    // At the default tilt 30 deg (below the 33.8 deg limit of 5.3 rad/s) the study's range runs.
    expect_ok(
        R"({"device": "finger_spoon", "operating": {"meter_speed_rpm": 45, "planter_speed_kmh": 9}})");
    // At the study's limit tilt 33.8 deg the clamp holds up to about omega = 5.3 rad/s (50.6
    // r/min): 45 r/min runs, 60 r/min is refused, and a 36 deg spoon holds at no speed.
    expect_ok(R"({"device": "finger_spoon", "geometry": {"spoon_tilt_deg": 33.8},
                  "operating": {"meter_speed_rpm": 45, "planter_speed_kmh": 9}})");
    auto m = expect_invalid(R"({"device": "finger_spoon", "geometry": {"spoon_tilt_deg": 33.8},
                       "operating": {"meter_speed_rpm": 60, "planter_speed_kmh": 12}})",
                            "/scene/operating/meter_speed_rpm");
    EXPECT_NE(m.find("clamping limit"), std::string::npos) << m;
    expect_invalid(R"({"device": "finger_spoon", "geometry": {"spoon_tilt_deg": 36}})",
                   "/scene/geometry/spoon_tilt_deg");
}

TEST(Semantics, PickupFingerGapsAndLimit) {
    // Cut in 3: smallest size 35.6 + 2 x 3.7 = 43 mm does not pass a 40 mm filling gap.
    expect_invalid(R"({"device": "pickup_finger", "geometry": {"splint_gap_fill_mm": 40},
                       "seeds": {"mixture": [{"class": "potato_cut_in_3"}]}})",
                   "/scene/geometry/splint_gap_fill_mm");
    expect_invalid(R"({"device": "pickup_finger", "geometry": {"splint_gap_drop_mm": 50}})",
                   "/scene/geometry/splint_gap_drop_mm");
    expect_invalid(R"({"device": "pickup_finger", "geometry": {"splint_gap_min_mm": 40}})",
                   "/scene/geometry/splint_gap_min_mm");
    // v_m limit = S Z v_g / (2 pi R) = 7.4 km/h for whole tubers at S = 200 mm.
    expect_ok(
        R"({"device": "pickup_finger", "operating": {"planter_speed_kmh": 7.4, "spacing_m": 0.2}})");
    expect_invalid(
        R"({"device": "pickup_finger", "operating": {"planter_speed_kmh": 7.8, "spacing_m": 0.2}})",
        "/scene/operating/planter_speed_kmh");
}

TEST(Semantics, PickupFingerWarnsWhenTheFirstRollerThrowsOntoTheClampBehind) {
    // At 6 km/h an extra (49.5 mm) let go at the splint's outer end clears the clamp behind after
    // 33.8 deg: the default rollers (36/46/56 deg) are past it, the old 20/30/40 deg are not.
    const auto clamp_behind = [](const JobSpec& spec) {
        return std::count_if(spec.warnings.begin(), spec.warnings.end(), [](const std::string& w) {
            return w.find("clears the clamp behind") != std::string::npos;
        });
    };
    EXPECT_EQ(clamp_behind(expect_ok(R"({"device": "pickup_finger"})")), 0);
    const auto old =
        expect_ok(R"({"device": "pickup_finger", "geometry": {"clearing_release_angle_deg": 30}})");
    ASSERT_EQ(clamp_behind(old), 1);
    for (const auto& w : old.warnings)
        if (w.find("clears the clamp behind") != std::string::npos) {
            EXPECT_NE(w.find("first clearing roller at 20 deg lies before 33.8"), std::string::npos)
                << w;
        }
}

TEST(Semantics, CustomClassNeedsAllSizes) {
    auto m = expect_invalid(R"({"device": "cell_wheel", "seeds": {"mixture": [
                              {"class": "custom", "length_mm": {"mean": 5}}]}})",
                            "/scene/seeds/mixture/0");
    EXPECT_NE(m.find("width_mm"), std::string::npos) << m;
}

TEST(Semantics, CompensationLimits) {
    expect_invalid(R"({"device": "horizontal_disc", "compensation": {"mode": "auxiliary",
                       "auxiliary": {"response_time_min_s": 0.5, "response_time_max_s": 0.1}}})",
                   "/scene/compensation/auxiliary/response_time_min_s");
    auto outlet = expect_ok(R"({"device": "horizontal_disc", "compensation": {"mode": "self",
                                "self": {"sensor_position_pitches": 0}}})");
    EXPECT_FALSE(outlet.warnings.empty());
}

TEST(Semantics, PublishedConditionsOfTheDiscRun) {
    // The compensation study's grid (3, 5, 7 km/h x 15, 20, 25 cm) must be accepted.
    for (double v : {3.0, 5.0, 7.0})
        for (double l : {0.15, 0.20, 0.25})
            expect_ok(R"({"device": "horizontal_disc", "operating": {"planter_speed_kmh": )" +
                      std::to_string(v) + R"(, "spacing_m": )" + std::to_string(l) +
                      R"(}, "compensation": {"mode": "self", "induced_misses": 100}})");
}

TEST(Semantics, AnalyticChecksArrivePathTranslated) {
    // analytic::check_scene allows at most 8 classes and reports "/<device>/seeds/classes"; the
    // error must name the document's field.
    std::string mixture;
    for (int i = 0; i < 9; ++i)
        mixture += std::string(i ? ", " : "") + R"({"class": "maize_round_large"})";
    auto m =
        expect_invalid(R"({"device": "finger_spoon", "seeds": {"mixture": [)" + mixture + "]}}",
                       "/scene/seeds/mixture");
    EXPECT_NE(m.find("8"), std::string::npos) << m;
}
