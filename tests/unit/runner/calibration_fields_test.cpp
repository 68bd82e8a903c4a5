// The shipped calibrations (schemas/calibrations/<device>.json, embedded): every geometry field a
// calibration's DEM design moved, the calibrated analytic level moves too, in the same direction;
// the field is no longer listed as not modelled; a job's result names the calibration it used.
// Fields checked (those of the shipped designs): horizontal disc /scene/geometry/cell_length_mm;
// pickup finger /scene/geometry/splint_length_mm and /scene/geometry/clearing_shift_mm. The finger
// spoon ships none (its fill model lists no calibrated parameters) and the cell wheel none: its
// DEM design (tests/bench/calibration/results/cell_wheel.not_shipped.json, dem_coarse at a86ec26,
// the kidney clump seated in its cell) left no cell empty at any of its six points, so the fit's
// entry rate is unidentified (standard error 3.6 on its log) and saturates the fill: shipped, it
// made the hulls' height ratio, the speed exponent and the seed-wheel friction move no metric
// (NotModelled.EveryDeviceListsExactlyTheFieldsThatMoveNoMetric). Both say so in their results.
#include "sowsim/analytic/calibration.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/runner/calibration.hpp"
#include "sowsim/runner/runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

using json = nlohmann::json;
namespace an = sowsim::analytic;

namespace {

json shipped(const std::string& device) {
    const auto text = sowsim::runner::shipped_calibration(device);
    EXPECT_FALSE(text.empty()) << device << " ships no calibration";
    return text.empty() ? json() : json::parse(text);
}

// The calibration's own base job at the analytic level with `pointer` set to `value` (the other
// factors at their centres).
sowsim::scene::JobSpec job_at(const json& cal, const std::string& pointer, double value) {
    json doc = cal["provenance"]["request"]["base"];
    doc["fidelity"] = "analytic";
    doc["replicates"] = 1;
    for (const json& f : cal["surface"]["factors"]) {
        const std::string p = f["pointer"];
        doc[json::json_pointer(p)] = p == pointer ? value : f["centre"].get<double>();
    }
    auto spec = sowsim::scene::parse_job_document(doc.dump());
    EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
    return spec.ok() ? std::move(*spec) : sowsim::scene::JobSpec{};
}

an::FillRates calibrated_rates(const sowsim::scene::JobSpec& spec) {
    an::DeviceScene scene = spec.scene.analytic;
    auto applied = sowsim::runner::apply_job_calibration(spec, scene);
    EXPECT_TRUE(applied.ok()) << (applied.ok() ? "" : applied.error().message);
    return an::expected_fill_rates(scene, 1024);
}

struct Pooled {
    double cells = 0, empty = 0, multiple = 0;
};

void check_device(const std::string& device, int expected_geometry_fields) {
    const json cal = shipped(device);
    ASSERT_TRUE(cal.is_object());
    EXPECT_EQ(cal["device"], device);
    EXPECT_EQ(cal["level"], "dem_coarse");
    int checked = 0;
    for (const json& f : cal["surface"]["factors"]) {
        const std::string pointer = f["pointer"];
        if (pointer.rfind("/scene/geometry/", 0) != 0)
            continue;
        const double lo = f["centre"].get<double>() - f["half_range"].get<double>();
        const double hi = f["centre"].get<double>() + f["half_range"].get<double>();
        // DEM at the low and the high level of this field, pooled over the other factors.
        std::map<int, Pooled> dem;
        for (const json& p : cal["fit"]["points"]) {
            const double x = p["factors"][pointer];
            const int side = std::abs(x - lo) < 1e-9 ? 0 : std::abs(x - hi) < 1e-9 ? 1 : -1;
            if (side < 0)
                continue;
            const double n = p["dem"]["cells"];
            dem[side].cells += n;
            dem[side].empty += n * p["dem"]["empty_pct"]["value"].get<double>() / 100.0;
            dem[side].multiple += n * p["dem"]["multiple_pct"]["value"].get<double>() / 100.0;
        }
        ASSERT_EQ(dem.size(), 2u) << device << " " << pointer;
        const an::FillRates a_lo = calibrated_rates(job_at(cal, pointer, lo));
        const an::FillRates a_hi = calibrated_rates(job_at(cal, pointer, hi));
        bool dem_moved = false;
        for (int rate = 0; rate < 2; ++rate) {
            auto share = [&](const Pooled& p) {
                return (rate == 0 ? p.empty : p.multiple) / p.cells;
            };
            const double d = share(dem[1]) - share(dem[0]);
            const double p = 0.5 * (share(dem[0]) + share(dem[1]));
            const double se =
                std::sqrt(std::max(p * (1 - p), 1e-4) * (1.0 / dem[0].cells + 1.0 / dem[1].cells));
            if (std::abs(d) < 2.0 * se)
                continue; // DEM did not move this rate beyond its sampling noise
            dem_moved = true;
            const double a = rate == 0 ? a_hi.empty - a_lo.empty : a_hi.multiple - a_lo.multiple;
            EXPECT_GT(a * d, 0.0) << device << " " << pointer << " rate " << rate << ": DEM " << d
                                  << ", calibrated analytic " << a;
            EXPECT_GT(std::abs(a), 0.2 * std::abs(d)) << device << " " << pointer;
        }
        // The analytic answer moves whether or not the DEM sample resolved it: the field is
        // modelled through the surface.
        EXPECT_NE(a_lo.empty + 2 * a_lo.multiple, a_hi.empty + 2 * a_hi.multiple) << pointer;
        sowsim::runner::NullControl control;
        auto out = sowsim::runner::run_job(job_at(cal, pointer, lo), control);
        ASSERT_TRUE(out.ok()) << out.error().message;
        for (const auto& n : out->not_modelled)
            EXPECT_NE(n.field, pointer) << device;
        std::cout << device << " " << pointer << ": DEM moved " << (dem_moved ? "yes" : "no")
                  << "; calibrated analytic empty " << 100 * a_lo.empty << " -> "
                  << 100 * a_hi.empty << " %, multiple " << 100 * a_lo.multiple << " -> "
                  << 100 * a_hi.multiple << " %\n";
        ++checked;
    }
    EXPECT_EQ(checked, expected_geometry_fields) << device;
}

} // namespace

TEST(ShippedCalibrations, HorizontalDiscCellLength) {
    check_device("horizontal_disc", 1);
}

TEST(ShippedCalibrations, PickupFingerSplintAndClearing) {
    check_device("pickup_finger", 2);
}

// At the calibration's own centre point (its base scene, every factor at its centre) the
// calibrated analytic level's empty share lies inside the 95 % interval of the DEM cells counted
// there: a shipped file fitted to DEM runs the present DEM no longer gives fails here (the disc's
// first file: 21 % empty against 0 of 31 cells; the pickup's: 6.7 % against 7.7..28.8 %). The
// multiple share is printed, not asserted: the disc's log-linear surface cannot follow its DEM's
// step in cell length (0 % multiples at 12.5 mm, 37-44 % at 13.5 and 14.5 mm with the one-sphere
// seed), so at the centre it gives 16 % against 26..50 %.
TEST(ShippedCalibrations, CentrePointAgreesWithItsDem) {
    for (const char* device : {"horizontal_disc", "pickup_finger"}) {
        const json cal = shipped(device);
        ASSERT_TRUE(cal.is_object());
        const json* centre = nullptr;
        for (const json& p : cal["fit"]["points"]) {
            bool at_centre = true;
            for (const json& f : cal["surface"]["factors"])
                at_centre = at_centre &&
                            std::abs(p["factors"][f["pointer"].get<std::string>()].get<double>() -
                                     f["centre"].get<double>()) < 1e-9;
            if (at_centre)
                centre = &p;
        }
        ASSERT_NE(centre, nullptr) << device << ": no design point at the centre";
        const json& first = cal["surface"]["factors"][0];
        const an::FillRates a =
            calibrated_rates(job_at(cal, first["pointer"], first["centre"].get<double>()));
        for (const auto& [rate, value] :
             {std::pair<const char*, double>{"empty_pct", 100.0 * a.empty},
              std::pair<const char*, double>{"multiple_pct", 100.0 * a.multiple}}) {
            const json& dem = (*centre)["dem"][rate];
            if (std::string(rate) == "empty_pct") {
                EXPECT_GE(value, dem["ci95_low"].get<double>()) << device << " " << rate;
                EXPECT_LE(value, dem["ci95_high"].get<double>()) << device << " " << rate;
            }
            std::cout << device << " centre " << rate << ": calibrated analytic " << value
                      << " %, DEM " << dem["value"].get<double>() << " % ["
                      << dem["ci95_low"].get<double>() << ", " << dem["ci95_high"].get<double>()
                      << "] of " << (*centre)["dem"]["cells"].get<double>() << " cells\n";
        }
    }
}

// The disc meter alone misses more as the planter speed rises and as the spacing shrinks
// (compensation.md; the shipped DEM design: 0 % empty at 4 km/h, 5.7 % at 8 km/h with the 12.5 mm
// cell): under the shipped calibration the mechanism (fill time against the seed's entry time,
// rim speed against the edge-drop limit) still gives both trends, the surface's speed slope does
// not cancel them.
TEST(ShippedCalibrations, DiscMissesRiseWithSpeedAndSmallerSpacing) {
    const json cal = shipped("horizontal_disc");
    ASSERT_TRUE(cal.is_object());
    auto empty_at = [&](double kmh, double spacing_m) {
        json doc = cal["provenance"]["request"]["base"];
        doc["fidelity"] = "analytic";
        doc["replicates"] = 1;
        doc["scene"]["operating"] = {{"planter_speed_kmh", kmh}, {"spacing_m", spacing_m}};
        auto spec = sowsim::scene::parse_job_document(doc.dump());
        EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
        return spec.ok() ? calibrated_rates(*spec).empty : 0.0;
    };
    const double slow = empty_at(4.0, 0.20), fast = empty_at(8.0, 0.20);
    const double wide = empty_at(6.0, 0.25), narrow = empty_at(6.0, 0.15);
    EXPECT_GT(fast, 1.5 * slow);
    EXPECT_GT(narrow, 1.5 * wide);
    std::cout << "calibrated disc empty: 4 km/h " << 100 * slow << " %, 8 km/h " << 100 * fast
              << " %; 25 cm " << 100 * wide << " %, 15 cm " << 100 * narrow << " %\n";
}

TEST(ShippedCalibrations, ResultsNameTheCalibration) {
    const json cal = shipped("pickup_finger");
    ASSERT_TRUE(cal.is_object());
    sowsim::runner::NullControl control;
    auto out =
        sowsim::runner::run_job(job_at(cal, "/scene/geometry/splint_length_mm", 72), control);
    ASSERT_TRUE(out.ok());
    std::map<std::string, std::string> ls;
    for (const auto& s : out->level_settings)
        ls[s.name] = s.text.empty() ? std::to_string(static_cast<int>(s.value)) : s.text;
    EXPECT_EQ(ls["calibration_id"], "default-pickup_finger");
    EXPECT_EQ(ls["calibration_level"], "dem_coarse");
    EXPECT_NE(ls["calibration_source"].find("make_default_calibration"), std::string::npos);
    bool basis = false;
    for (const auto& a : out->assumptions)
        if (a.name == "/scene/fill/capture_rate_1_s")
            basis = a.basis.find("calibrated from dem_coarse DEM") != std::string::npos;
    EXPECT_TRUE(basis);
}

class Uncalibrated : public ::testing::TestWithParam<const char*> {};

TEST_P(Uncalibrated, StaysOnThePublishedPointFitAndSaysSo) {
    EXPECT_TRUE(sowsim::runner::shipped_calibration(GetParam()).empty());
    json doc = {{"fidelity", "analytic"},
                {"replicates", 1},
                {"scene", {{"device", GetParam()}, {"sample", {{"spacings_per_replicate", 30}}}}}};
    auto spec = sowsim::scene::parse_job_document(doc.dump());
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(*spec, control);
    ASSERT_TRUE(out.ok());
    std::string source;
    for (const auto& s : out->level_settings)
        if (s.name == "calibration_source")
            source = s.text;
    EXPECT_EQ(source, "uncalibrated: published-point fit");
    for (const auto& a : out->assumptions) {
        if (a.name.rfind("/scene/fill/", 0) == 0) {
            EXPECT_EQ(a.basis.rfind("uncalibrated: published-point fit", 0), 0u) << a.name;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(ShippedCalibrations, Uncalibrated,
                         ::testing::Values("finger_spoon", "cell_wheel"));

// Each disc design point's DEM fill, against the shipped surface evaluated at the sizes that DEM
// run drew (recomputed here from the surface and the stored sizes, not read from the file's own
// predictions): empty and multiple shares inside the DEM's 95 % interval at every design point.
// Calibration v2 (the kernel's (cell - L) / T room, the population's sizes) gave 16.5 %
// multiples at the 13.5 mm centre point against DEM 37 % [26, 50]. The held-back point is
// printed, not asserted: v3 gives 3.6 % multiples there against DEM 9.2 % [4.5, 17.8]; its DEM
// pairs were the run's three smallest of 8 drawn sizes, which the DEM seats more often than one
// time in eight (the model seats the sizes as drawn: no size selection at entry).
TEST(ShippedCalibrations, DiscDesignPointsAgreeWithTheirDemAtTheirDrawnSizes) {
    const json cal = shipped("horizontal_disc");
    ASSERT_TRUE(cal.is_object());
    std::vector<const json*> rows;
    for (const json& p : cal["fit"]["points"])
        rows.push_back(&p);
    const std::size_t fitted = rows.size();
    ASSERT_EQ(fitted, 5u);
    for (const json& p : cal["held_back"])
        rows.push_back(&p);
    an::FillSurface surface;
    surface.device = an::Device::horizontal_disc;
    for (const json& f : cal["surface"]["factors"])
        surface.factors.push_back({f["pointer"], f["centre"], f["half_range"]});
    for (const json& p : cal["surface"]["parameters"])
        surface.parameters.push_back(
            {p["name"], p["log_intercept"], p["log_slopes"].get<std::vector<double>>(), {}});
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const json& r = *rows[i];
        ASSERT_TRUE(r.contains("seed_size_variants_mm")) << r.dump();
        ASSERT_EQ(r["seed_size_variants_mm"].size(), 1u);
        json doc = cal["provenance"]["request"]["base"];
        std::vector<double> x;
        for (const auto& f : surface.factors) {
            doc[json::json_pointer(f.pointer)] = r["factors"][f.pointer];
            x.push_back(r["factors"][f.pointer]);
        }
        auto spec = sowsim::scene::parse_job_document(doc.dump());
        ASSERT_TRUE(spec.ok()) << spec.error().message;
        an::DeviceScene scene = spec->scene.analytic;
        ASSERT_TRUE(an::apply_fill_surface(surface, x, scene).ok());
        auto drawn = sowsim::runner::drawn_seed_population(
            r["seed_size_variants_mm"][0].get<std::string>(), scene.horizontal_disc.seeds);
        ASSERT_TRUE(drawn.ok()) << drawn.error().message;
        EXPECT_EQ(drawn->classes.size(), 8u);
        const an::FillRates a = an::expected_fill_rates(scene, *drawn, 1024);
        for (const auto& [rate, value] :
             {std::pair<const char*, double>{"empty_pct", 100.0 * a.empty},
              std::pair<const char*, double>{"multiple_pct", 100.0 * a.multiple}}) {
            const json& dem = r["dem"][rate];
            if (i < fitted) {
                EXPECT_GE(value, dem["ci95_low"].get<double>()) << r["factors"].dump() << rate;
                EXPECT_LE(value, dem["ci95_high"].get<double>()) << r["factors"].dump() << rate;
            }
            std::cout << "disc " << (i < fitted ? "design " : "held-back ") << r["factors"].dump()
                      << " " << rate << ": analytic at the drawn sizes " << value << " %, DEM "
                      << dem["value"].get<double>() << " % [" << dem["ci95_low"].get<double>()
                      << ", " << dem["ci95_high"].get<double>() << "]\n";
        }
    }
}

// The analytic level's volume-equivalent sphere is the dem_coarse seed: each shipped class's
// shape volume ratio is the one meters/seed_shapes.cpp's shape has.
TEST(SeedShapeVolumes, AnalyticClassesMatchTheDemShapes) {
    std::vector<an::SeedClass> classes;
    for (const auto& pop :
         {an::ginseng_population(), an::maize_ungraded_mixture(), an::maize_danyu508_population(),
          an::potato_population(an::PotatoCut::whole),
          an::potato_population(an::PotatoCut::cut_in_2)})
        classes.insert(classes.end(), pop.classes.begin(), pop.classes.end());
    for (const an::SeedClass& c : classes) {
        double s[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
        std::sort(s, s + 3, [](double a, double b) { return a > b; });
        auto fit = sowsim::meters::fit_seed_clump(sowsim::meters::shape_of_class(c.name),
                                                  {s[0] * 1e-3, s[1] * 1e-3, s[2] * 1e-3}, 1);
        ASSERT_TRUE(fit.ok()) << c.name;
        const double ellipsoid = std::numbers::pi / 6.0 * s[0] * s[1] * s[2] * 1e-9;
        EXPECT_NEAR(c.shape_volume_ratio, fit->shape_volume_m3 / ellipsoid, 1e-9) << c.name;
        EXPECT_NEAR(an::equivalent_sphere_diameter_mm(s[0], s[1], s[2], c.shape_volume_ratio),
                    1e3 * std::cbrt(6.0 * fit->shape_volume_m3 / std::numbers::pi), 1e-9)
            << c.name;
    }
}
