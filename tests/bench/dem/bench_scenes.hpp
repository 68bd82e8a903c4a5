// The LIGGGHTS anchor scenes of tests/bench/dem/liggghts (RESULTS.md, README.md) as plain data,
// and the loading of their initial states. Everything physical here is copied from RESULTS.md.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::bench {

enum class SceneKind { settle, drum };

struct SceneSpec {
    std::string name;
    SceneKind kind;
    std::string csv; // file in the data folder
    std::string stl; // drum mesh (drum scenes only)
    double dt_s;
    long steps1;            // phase 1: fall + impact (settle) / drop + spin-up (drum)
    long steps2;            // phase 2: dense bed (settle) / rotating bed (drum)
    double width_m = 0.084; // box x extent (settle)
    double length_m;        // box y extent Ly
    // 4: every sphere of the initial state becomes a rigid 4-sphere clump inside it (sowsim only;
    // LIGGGHTS 3.8 public has no clumps to compare with)
    int spheres_per_body = 1;
};

// The 4-sphere clump of the clump scene: component radius and centre distance from the body
// centre, so that the clump fits inside the 4 mm sphere it replaces (no initial overlap).
inline constexpr double clump_sphere_radius_m = 0.0010;
inline constexpr double clump_centre_offset_m = 0.0010;

const std::vector<SceneSpec>& scene_table();
std::optional<SceneSpec> find_scene(std::string_view name);

// One row of data/<scene>.csv: id,diameter,density,x,y,z (SI).
struct InitialParticle {
    long id;
    double diameter_m;
    double density_kg_m3;
    double x, y, z;
};

// Parses the CSV text; an error message names the line.
bool parse_initial_csv(std::string_view text, std::vector<InitialParticle>& out,
                       std::string& error);

bool read_file(const std::string& path, std::string& bytes);

// Common physics of both scenes (RESULTS.md "Common physics").
namespace physics {
inline constexpr double seed_density = 972.0;
inline constexpr double seed_shear_pa = 1.28e7;
inline constexpr double seed_poisson = 0.37;
inline constexpr double wall_density = 1250.0;
inline constexpr double wall_shear_pa = 3.0e9;
inline constexpr double wall_poisson = 0.34;
inline constexpr double pp_restitution = 0.431, pp_friction = 0.613, pp_rolling = 0.087;
inline constexpr double pw_restitution = 0.321, pw_friction = 0.457, pw_rolling = 0.060;
inline constexpr double gravity_m_s2 = 9.81;
inline constexpr double skin_m = 0.001;
// drum: axis parallel to +y through (x, z) = (0.042, 0.042), radius 60 mm, period 2 s
inline constexpr double drum_axis_x = 0.042, drum_axis_z = 0.042, drum_radius_m = 0.060;
inline constexpr double drum_period_s = 2.0;
} // namespace physics

} // namespace sowsim::bench
