// The material table, copied from shared/data/materials.json (material and interaction parameters
// with their reliability; units SI, sizes mm), plus the rows this project calibrated itself
// (reliability calibrated-in-project, their provenance in tests/data/materials.json). Copied rather
// than read so that sim_core does no file I/O; tests/unit/scene/materials_test.cpp checks the copy
// against tests/data/materials.json.
#include "sowsim/scene/materials.hpp"

#include <array>
#include <limits>

namespace sowsim::scene {
namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// name, kind, density kg/m3, shear modulus Pa, Poisson, L, W, T mm, 1000-seed mass g, source,
// reliability
const std::array<MaterialRecord, 33> k_materials = {{
    {"ginseng seed (stratified, 'Da Ma Ya' type)", MaterialKind::seed, 972.0, 12800000.0, 0.37, 5.8,
     4.7, 3.0, 43.24,
     "ginseng cell-wheel device study, Table 1 (calibrated EDEM parameters) and section 2.1",
     "published-device-study"},
    // The project's own calibration of the row above for the dem_coarse one-sphere seed: same
    // intrinsic values, rolling friction x 1.905 so that the lifted-cylinder heap stands at the
    // published 30.05 deg (interactions.cpp; provenance in materials.json's calibration block).
    {"ginseng seed (stratified, 'Da Ma Ya' type), repose-calibrated dem_coarse sphere",
     MaterialKind::seed, 972.0, 12800000.0, 0.37, 5.8, 4.7, 3.0, 43.24,
     "sowsim angle-of-repose calibration (meters::run_angle_of_repose, 1000 one-sphere seeds, "
     "40 mm tube lifted at 0.05 m/s, dem_coarse G x 0.05, sweep at 4393e90 with the pooled "
     "read-out) of the published ginseng row: rolling friction of every pair x 1.905, from a line "
     "through 19 heaps at x 1.5-2.25 (14.7 deg per unit, heap scatter 1.7 deg), for 30.05 deg",
     "calibrated-in-project"},
    {"stainless steel (meter housing)", MaterialKind::wall, 7800.0, 70000000000.0, 0.3, nan, nan,
     nan, nan, "ginseng cell-wheel device study, Table 1", "published-device-study"},
    {"ABS (cell wheel, brush bristles)", MaterialKind::wall, 1250.0, 3000000000.0, 0.34, nan, nan,
     nan, nan, "ginseng cell-wheel device study, Table 1", "published-device-study"},
    {"maize (dent, generic Chinese hybrid, e.g. Zhengdan 958 class)", MaterialKind::seed, 1197.0,
     137000000.0, 0.4, 11.5, 8.5, 5.0, 320.0,
     "intrinsic values (1197 kg/m3, G 1.37e8, nu 0.4) and dims/TSW are the values most often "
     "repeated in Chinese EDEM maize-meter papers; NOT re-read this session. Interactions as cited "
     "per row.",
     "intrinsic: background-unverified; dims: background-unverified; interactions: "
     "verified-excerpt"},
    {"maize (polyhedral model, Agriculture 2024)", MaterialKind::seed, nan, nan, nan, nan, nan, nan,
     nan, "Agriculture 2024 (polyhedral maize kernel contact calibration), DOAJ abstract",
     "interactions: verified-excerpt"},
    {"soybean", MaterialKind::seed, 1200.0, 1040000.0, 0.25, 7.5, 6.8, 5.9, 200.0,
     "Boac et al. 2010 (shear modulus 1.04 MPa is a deliberately reduced value; size distribution "
     "normal with SD factor 0.4). Density/Poisson/dims/TSW: background values, not re-read.",
     "shear_modulus: verified-excerpt; density: background-unverified; poisson: "
     "background-unverified; dims: background-unverified; interactions: verified-excerpt"},
    {"wheat (Wan Ken Mai 22)", MaterialKind::seed, 1350.0, 270000000.0, 0.3, 6.5, 3.4, 3.0, 42.0,
     "interactions: INMATEH 78(1) 2026. Intrinsic/dims/TSW: background, not re-read.",
     "intrinsic: background-unverified; dims: background-unverified; interactions: "
     "verified-excerpt"},
    {"rice (paddy seed, Yunnan dry direct seeding)", MaterialKind::seed, 1036.0, 108000000.0, 0.3,
     8.0, 3.3, 2.2, 26.0,
     "Acta Agric. Zhejiangensis 2025 37(11) (density, Poisson, shear modulus and interactions). "
     "Dims/TSW: background typical paddy values, not re-read.",
     "intrinsic: verified-excerpt; dims: background-unverified; interactions: verified-excerpt"},
    {"rapeseed", MaterialKind::seed, 1080.0, nan, nan, 2.0, 1.9, 1.8, 4.0,
     "Processes 2021 9(4) 605 identified as the reference set (validated on a meter: "
     "qualified/miss/multiple errors -0.15%, 3.29%, 5.37%); values to be copied from its tables. "
     "Size/TSW/density: background.",
     "all: background-unverified"},
    {"potato minituber (V7)", MaterialKind::seed, 1080.0, 2000000.0, 0.45, 28.0, 24.0, 22.0,
     10000.0,
     "interactions: Agriculture 2024 14(12) 2298. Intrinsic values are placeholders in the range "
     "of potato tissue (E a few MPa, nu ~0.45); minituber size/mass background.",
     "intrinsic: assumed-placeholder; dims: background-unverified; interactions: verified-excerpt"},
    {"potato cut seed tuber", MaterialKind::seed, 1080.0, 2000000.0, 0.45, 45.0, 35.0, 30.0,
     40000.0, "FASE 2026 (inter-tuber static/rolling). Intrinsic/size: placeholders/background.",
     "intrinsic: assumed-placeholder; dims: background-unverified; interactions: verified-excerpt"},
    {"ginseng seed (Panax ginseng / P. quinquefolius, stratified)", MaterialKind::seed, nan, nan,
     nan, nan, nan, nan, 65.0,
     "Thousand-seed mass derived from 'a pound of ginseng seed contains about 7,000 seeds' "
     "(wildgrown.com, American ginseng stratified moist seed): 453.6 g / 7000 = 64.8 g per 1000. "
     "Analogue geometry: Panax notoginseng seeds graded 5.0-7.0 mm, socket-roller holes 7.5-8.5 mm "
     "(Qin Wei et al., J. South China Agric. Univ. 2019, 40(4):132-138, EDEM).",
     "thousand_seed_mass_g: verified-excerpt (derived); rest: assumed-placeholder"},
    {"cotton seed (coated, acid-delinted, E'kangmian-10)", MaterialKind::seed, nan, nan, nan, 9.0,
     5.5, 5.0, 100.0,
     "Agriculture 2022 12(2) 286 identified; dims/TSW background. Spoon-wheel cottonseed meter "
     "EDEM: seed spacing acceptance 92.59%, multiples 1.85%, miss 5.56% at 50 r/min and 15 deg "
     "tilt (scilit abstract).",
     "all: background-unverified"},
    {"peanut kernel", MaterialKind::seed, nan, nan, nan, 17.0, 9.5, 8.5, 800.0,
     "no peanut-kernel DEM set retrieved (only peanut pod/harvest papers: Agriculture 16(13) "
     "1390); dims/TSW are background values for large-seed cultivars",
     "all: background-unverified"},
    {"sugar beet pelleted seed", MaterialKind::seed, nan, nan, nan, 4.0, 4.0, 4.0, nan,
     "no DEM set retrieved; pellets are near-spherical 3.5-4.5 mm (background) -> single sphere "
     "with PSD is the usual model",
     "all: background-unverified"},
    {"sunflower (coated confectionery, Xinhe No.1)", MaterialKind::seed, nan, nan, nan, nan, nan,
     nan, nan, "IJABE (roller-type precision seeder), abstract", "interactions: verified-excerpt"},
    {"spinach seed", MaterialKind::seed, nan, nan, nan, nan, nan, nan, nan,
     "Sci. Rep. 2025 (two-seeds-per-hole meter, 92.23% qualified at 10 r/min)",
     "interactions: verified-excerpt"},
    {"sesbania seed (CAS Sesbania No.6)", MaterialKind::seed, nan, nan, nan, nan, nan, nan, nan,
     "two MDPI papers (abstracts)", "interactions: verified-excerpt"},
    {"stem mustard seed (Fuza 2)", MaterialKind::seed, nan, nan, nan, nan, nan, nan, nan,
     "J. Chinese Agric. Mech. 2023 (abstract)", "interactions: verified-excerpt"},
    {"Cyperus esculentus (tiger nut) seed tuber", MaterialKind::seed, nan, nan, nan, nan, nan, nan,
     nan,
     "Chinese abstract on scholarmate.com/S/eXqzgG; modelling method: Processes 2022, 10(9), 1729 "
     "(multi-sphere)",
     "interactions: verified-excerpt"},
    {"Salvia miltiorrhiza seed (purple flower)", MaterialKind::seed, nan, nan, nan, 2.8, 1.46, 1.04,
     1.39, "d1ae.com 2022 (moisture 9.53%, repose angle 13.27 deg)",
     "all: verified-excerpt (mu derived from angle)"},
    {"Polygonatum cyrtonema seed", MaterialKind::seed, nan, nan, nan, 4.65, 4.04, 3.52, 44.98,
     "napstic abstract (moisture 34.46%, sphericity 86.95%, repose 26.29 deg); a ginseng-sized "
     "medicinal seed, useful as ginseng stand-in geometry",
     "all: verified-excerpt (mu derived from angle)"},
    {"steel (carbon, Q235/45#/65Mn)", MaterialKind::wall, 7850.0, 79000000000.0, 0.3, nan, nan, nan,
     nan,
     "handbook (E 206 GPa, nu 0.3); 7.9e10-8e10 Pa is the value commonly entered in EDEM "
     "seed-meter papers (background)",
     "handbook-derived"},
    {"stainless steel 304", MaterialKind::wall, 7930.0, 75000000000.0, 0.29, nan, nan, nan, nan,
     "handbook (E 193 GPa)", "handbook-derived"},
    {"aluminium alloy (6061)", MaterialKind::wall, 2700.0, 26000000000.0, 0.33, nan, nan, nan, nan,
     "handbook (E 69 GPa)", "handbook-derived"},
    {"ABS", MaterialKind::wall, 1060.0, 890000000.0, 0.394, nan, nan, nan, nan,
     "handbook-consistent (E ~2.4-2.5 GPa); nu 0.394 / G ~8.9e8 Pa is the set frequently seen in "
     "EDEM meter papers (background)",
     "handbook-derived"},
    {"PMMA (acrylic, plexiglass)", MaterialKind::wall, 1190.0, 1100000000.0, 0.35, nan, nan, nan,
     nan, "handbook (E ~3.0 GPa)", "handbook-derived"},
    {"nylon (PA6/PA66)", MaterialKind::wall, 1140.0, 1000000000.0, 0.4, nan, nan, nan, nan,
     "handbook (E ~2.8 GPa)", "handbook-derived"},
    {"rubber (NBR/NR, Shore 60A)", MaterialKind::wall, 1200.0, 1500000.0, 0.47, nan, nan, nan, nan,
     "handbook (E ~4-5 MPa); use 1e6-5e6 Pa", "handbook-derived"},
    {"HDPE", MaterialKind::wall, 950.0, 350000000.0, 0.42, nan, nan, nan, nan,
     "handbook (E ~1.0 GPa)", "handbook-derived"},
    {"PVC (rigid)", MaterialKind::wall, 1400.0, 1000000000.0, 0.38, nan, nan, nan, nan,
     "handbook (E ~2.8 GPa)", "handbook-derived"},
    {"photosensitive resin (SLA)", MaterialKind::wall, 1150.0, 900000000.0, 0.38, nan, nan, nan,
     nan, "handbook-typical (E ~2.5 GPa)", "handbook-derived"},
}};
} // namespace

std::span<const MaterialRecord> materials() {
    return k_materials;
}

const MaterialRecord* find_material(std::string_view name) {
    for (const auto& m : k_materials)
        if (m.name == name)
            return &m;
    return nullptr;
}

} // namespace sowsim::scene
