// Interaction coefficients per material pair, copied from shared/data/materials.json (each
// material's "interactions" list). The file names the partner loosely ("PMMA", "steel
// (galvanized)"); the partner is mapped here onto the table's exact material name, and each such
// reading is stated in the row's source. null in the file is NaN here and falls back to the
// assumption default of interactions.hpp.
#include "sowsim/scene/interactions.hpp"

#include <cmath>
#include <limits>

namespace sowsim::scene {
namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

constexpr const char* ginseng = "ginseng seed (stratified, 'Da Ma Ya' type)";
constexpr const char* ginseng_repose =
    "ginseng seed (stratified, 'Da Ma Ya' type), repose-calibrated dem_coarse sphere";
constexpr const char* maize = "maize (dent, generic Chinese hybrid, e.g. Zhengdan 958 class)";
constexpr const char* maize_poly = "maize (polyhedral model, Agriculture 2024)";
constexpr const char* soybean = "soybean";
constexpr const char* wheat = "wheat (Wan Ken Mai 22)";
constexpr const char* rice = "rice (paddy seed, Yunnan dry direct seeding)";
constexpr const char* minituber = "potato minituber (V7)";
constexpr const char* potato_cut = "potato cut seed tuber";
constexpr const char* sunflower = "sunflower (coated confectionery, Xinhe No.1)";
constexpr const char* spinach = "spinach seed";
constexpr const char* sesbania = "sesbania seed (CAS Sesbania No.6)";
constexpr const char* mustard = "stem mustard seed (Fuza 2)";
constexpr const char* cyperus = "Cyperus esculentus (tiger nut) seed tuber";
constexpr const char* salvia = "Salvia miltiorrhiza seed (purple flower)";
constexpr const char* polygonatum = "Polygonatum cyrtonema seed";

constexpr const char* stainless_housing = "stainless steel (meter housing)";
constexpr const char* abs_wheel = "ABS (cell wheel, brush bristles)";
constexpr const char* steel = "steel (carbon, Q235/45#/65Mn)";
constexpr const char* stainless = "stainless steel 304";
constexpr const char* aluminium = "aluminium alloy (6061)";
constexpr const char* abs_plain = "ABS";
constexpr const char* pmma = "PMMA (acrylic, plexiglass)";
constexpr const char* nylon = "nylon (PA6/PA66)";
constexpr const char* rubber = "rubber (NBR/NR, Shore 60A)";
constexpr const char* pvc = "PVC (rigid)";

struct Row {
    const char* seed;
    const char* other;
    double restitution, static_friction, rolling_friction;
    const char* source;
    const char* reliability;
};

const Row k_rows[] = {
    {ginseng, ginseng, 0.431, 0.613, 0.087,
     "ginseng cell-wheel device study, Table 1 (calibrated EDEM parameters)",
     "published-device-study"},
    {ginseng, stainless_housing, 0.465, 0.414, 0.075,
     "ginseng cell-wheel device study, Table 1 (calibrated EDEM parameters)",
     "published-device-study"},
    {ginseng, abs_wheel, 0.321, 0.457, 0.06,
     "ginseng cell-wheel device study, Table 1 (calibrated EDEM parameters)",
     "published-device-study"},
    // The dem_coarse sphere's repose calibration (materials.cpp, materials.json): e and mu_s
    // published, mu_r x 1.905; the ABS pair was not in the calibration scene and takes the same
    // factor.
    {ginseng_repose, ginseng_repose, 0.431, 0.613, 0.1657,
     "Table 1 e, mu_s; mu_r 0.087 x 1.905 from the angle-of-repose calibration",
     "calibrated-in-project"},
    {ginseng_repose, stainless_housing, 0.465, 0.414, 0.1429,
     "Table 1 e, mu_s; mu_r 0.075 x 1.905 from the angle-of-repose calibration",
     "calibrated-in-project"},
    {ginseng_repose, abs_wheel, 0.321, 0.457, 0.1143,
     "Table 1 e, mu_s; mu_r 0.06 x 1.905 (factor of the steel calibration carried over)",
     "calibrated-in-project"},
    {maize, maize, 0.178, 0.432, 0.082,
     "Trans. CSAM 2021 suppl. (file 2021s001), coated maize seed-seed (read as the dent maize "
     "seed-seed pair)",
     "verified-excerpt"},
    {maize, pmma, nan, 0.1164, 0.0931,
     "static: Trans. CSAM 2021s001 (dent maize vs plexiglass); rolling: Tao et al. (Altair "
     "community KB0116510)",
     "verified-excerpt"},
    {maize, steel, nan, nan, 0.0531,
     "Tao et al. (Altair community KB0116510), 'steel (galvanized)' read as carbon steel",
     "verified-excerpt"},
    {maize_poly, steel, 0.5, 0.545, 0.213,
     "Agriculture (MDPI) Sep 2024, polyhedral maize kernel calibration; third value is its "
     "'dynamic friction', not directly transferable to multi-sphere",
     "verified-excerpt"},
    {maize_poly, maize_poly, 0.318, 0.182, 0.232,
     "Agriculture (MDPI) Sep 2024, polyhedral shape: do not reuse for clumps without "
     "recalibration",
     "verified-excerpt"},
    {soybean, soybean, 0.6, 0.45, 0.05, "Boac et al. 2010, Trans. ASABE 53(4)", "verified-excerpt"},
    {soybean, steel, 0.6, 0.3, 0.05,
     "Boac et al. 2010, Trans. ASABE 53(4) (restitution and rolling reused from the particle)",
     "verified-excerpt"},
    {wheat, steel, 0.47, 0.5023, 0.111, "INMATEH Agric. Eng. 78(1) 2026", "verified-excerpt"},
    {wheat, rubber, 0.419, 0.622, 0.137, "INMATEH Agric. Eng. 78(1) 2026", "verified-excerpt"},
    {wheat, wheat, 0.52, 0.53, 0.04, "INMATEH Agric. Eng. 78(1) 2026", "verified-excerpt"},
    {rice, nylon, 0.48, 0.53, 0.07, "Acta Agriculturae Zhejiangensis 2025, 37(11):2376-2386",
     "verified-excerpt"},
    {rice, rice, 0.34, 0.66, 0.078, "Acta Agriculturae Zhejiangensis 2025, 37(11):2376-2386",
     "verified-excerpt"},
    {minituber, rubber, 0.469, 0.474, 0.0062, "Agriculture 2024, 14(12), 2298", "verified-excerpt"},
    {potato_cut, potato_cut, nan, 0.453, 0.024,
     "Front. Agric. Sci. Eng. 2026, doi 10.15302/J-FASE-2027724", "verified-excerpt"},
    {sunflower, stainless, nan, 0.32, nan, "IJABE article 10103", "verified-excerpt"},
    {sunflower, steel, nan, 0.36, nan, "IJABE article 10103 (steel Q235)", "verified-excerpt"},
    {sunflower, abs_plain, nan, 0.25, nan, "IJABE article 10103", "verified-excerpt"},
    {spinach, spinach, 0.385, 0.481, 0.042, "Qing et al., Sci. Rep. 2025", "verified-excerpt"},
    {spinach, pvc, 0.339, 0.6, 0.408, "Qing et al., Sci. Rep. 2025", "verified-excerpt"},
    {sesbania, sesbania, 0.168, 0.339, 0.083, "Appl. Sci. 2025, 15(9), 4710 (one of two lots)",
     "verified-excerpt"},
    {mustard, pmma, 0.561, 0.42, 0.155, "J. Chinese Agric. Mech. 2023(2)", "verified-excerpt"},
    {mustard, mustard, nan, 0.6661, 0.0237,
     "J. Chinese Agric. Mech. 2023(2) (first of two non-unique sets)", "verified-excerpt"},
    {cyperus, cyperus, nan, 0.246, 0.083, "scholarmate abstract (air-suction meter validation)",
     "verified-excerpt"},
    {salvia, stainless, nan, 0.335, nan, "d1ae.com 2022(8), mu = tan(18.5 deg)",
     "verified-excerpt"},
    {salvia, aluminium, nan, 0.664, nan, "d1ae.com 2022(8), mu = tan(33.6 deg)",
     "verified-excerpt"},
    {polygonatum, stainless, nan, 0.268, nan, "J. Shandong Agric. Univ. 2024(5), 15 deg",
     "verified-excerpt"},
    {polygonatum, pmma, nan, 0.244, nan, "J. Shandong Agric. Univ. 2024(5), 13.7 deg",
     "verified-excerpt"},
    {polygonatum, aluminium, nan, 0.287, nan, "J. Shandong Agric. Univ. 2024(5), 16 deg",
     "verified-excerpt"},
};

bool is_seed_name(std::string_view name) {
    for (const Row& r : k_rows)
        if (name == r.seed)
            return true;
    return false;
}
} // namespace

InteractionValues interaction(std::string_view seed_material, std::string_view other_material) {
    // materials.json "assumed_defaults" of its generic ginseng row.
    const bool seed_seed = seed_material == other_material || is_seed_name(other_material);
    InteractionValues v;
    v.restitution = seed_seed ? 0.3 : 0.4;
    v.static_friction = seed_seed ? 0.5 : 0.45;
    v.rolling_friction = 0.05;
    v.restitution_assumed = v.static_friction_assumed = v.rolling_friction_assumed = true;
    for (const Row& r : k_rows) {
        const bool hit = (seed_material == r.seed && other_material == r.other) ||
                         (seed_material == r.other && other_material == r.seed);
        if (!hit)
            continue;
        if (std::isfinite(r.restitution)) {
            v.restitution = r.restitution;
            v.restitution_assumed = false;
        }
        if (std::isfinite(r.static_friction)) {
            v.static_friction = r.static_friction;
            v.static_friction_assumed = false;
        }
        if (std::isfinite(r.rolling_friction)) {
            v.rolling_friction = r.rolling_friction;
            v.rolling_friction_assumed = false;
        }
        v.source = r.source;
        v.reliability = r.reliability;
        break;
    }
    return v;
}

} // namespace sowsim::scene
