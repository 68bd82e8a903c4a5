// Internal: a built meter turned into a dem::Simulation — materials (the seed's G scaled, walls
// as the table gives them), pair coefficients from scene::interaction, mesh walls with their
// motions, the outlet (or the maximal scene's landing slab) as a removal region, escapes removed —
// and the settings that record it.
#pragma once

#include "run_seeds.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"

#include <string>
#include <utility>
#include <vector>

namespace sowsim::meters::detail {

struct BuiltRun {
    dem::Simulation sim;
    dem::MaterialIdx seed_material;
    std::vector<dem::WallIdx> walls;         // by MeterGeometry::parts index
    std::vector<dem::TemplateIdx> templates; // by SeedTemplates::variants index
    dem::RegionIdx outlet;
    double seed_shear_modulus_pa = 0.0; // after scaling
    std::vector<std::pair<std::string, std::string>> settings;
    std::vector<std::string> assumptions;
    // Plain-sphere seeds: the seed material of each class (its density gives the class's mass).
    std::vector<dem::MaterialIdx> class_materials;
};

// release_region: where entry is a release, when it is not the geometry's outlet (the maximal
// scene's landing slab); the time step then allows for the fall onto the lowest part over it.
Result<BuiltRun> build_run(const scene::Scene& scene, const MeterGeometry& geometry,
                           const SeedTemplates& seeds, const MeterRunSettings& settings,
                           const dem::Box* release_region = nullptr);

} // namespace sowsim::meters::detail
