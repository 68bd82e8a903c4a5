// sowsim::scene — seed/seed and seed/wall interaction coefficients (restitution, static and
// rolling friction) by exact material names, copied from shared/data/materials.json with each
// value's source and reliability. A pair or a value the file does not give gets the stated
// assumption default (materials.json's "assumed_defaults" of its generic seed row: seed-seed
// 0.3 / 0.5 / 0.05, seed-wall 0.4 / 0.45 / 0.05, "generic mid-range seed values so that a run can
// start; must be calibrated"), and the lookup says which values were assumed, so results can name
// them.
#pragma once

#include <string>
#include <string_view>

namespace sowsim::scene {

struct InteractionValues {
    double restitution = 0.0;
    double static_friction = 0.0;
    double rolling_friction = 0.0;
    // Which of the three came from the assumption default (not published for this pair).
    bool restitution_assumed = false;
    bool static_friction_assumed = false;
    bool rolling_friction_assumed = false;
    std::string source;      // where the published values come from ("" when all assumed)
    std::string reliability; // the file's reliability tag of the published values
    bool any_assumed() const {
        return restitution_assumed || static_friction_assumed || rolling_friction_assumed;
    }
};

// seed_material must be a seed material of scene::materials(); other may be a seed (seed-seed
// pair) or a wall material. Unknown pairs return the defaults with every value assumed.
InteractionValues interaction(std::string_view seed_material, std::string_view other_material);

} // namespace sowsim::scene
