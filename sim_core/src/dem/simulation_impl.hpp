// Simulation::Impl: the engine's private state and the stage functions. See simulation.hpp.
#pragma once

#include "state.hpp"
#include "sowsim/dem/simulation.hpp"

#include <optional>
#include <vector>

namespace sowsim::dem {

enum class BodyKind : std::uint8_t { none, single, clump };
struct BodySlot {
    BodyKind kind = BodyKind::none;
    std::uint32_t slot = 0;
};

struct Simulation::Impl {
    SimulationConfig config;
    MaterialTable materials;
    std::vector<detail::PairParams> pair_params; // n x n
    std::vector<std::uint8_t> pair_defined;
    detail::RuntimeContactOptions rt;
    int history_stride = 3;

    detail::Elements el;
    detail::Clumps cl;
    std::vector<ClumpTemplate> templates;
    std::vector<BodySlot> bodies; // by BodyId
    std::size_t live_bodies = 0;
    std::uint32_t next_uid = 0;

    std::vector<detail::Wall> walls;
    std::vector<detail::InserterState> inserters;
    std::vector<detail::RemovalState> removals;
    std::vector<BodyRemoved> pending_removed;
    std::vector<BodyInserted> pending_inserted;

    // neighbour list (half, CSR by element) and its per-entry history
    std::vector<std::uint32_t> row_start;
    std::vector<std::uint32_t> nbr;
    std::vector<std::uint32_t> nbr_i; // row (element i) of each entry
    detail::DVec hist;
    detail::RebuildScratch rebuild_scratch;

    // wall candidates (CSR by element) and wall contact slots (CSR by element)
    std::vector<std::uint32_t> wc_start, wc_wall, wc_tri_start, wc_tris;
    std::vector<std::uint32_t> ws_start, ws_stamp, ws_patch;
    std::vector<std::uint64_t> ws_key;
    detail::DVec ws_hist, ws_delta;
    std::vector<std::uint32_t> wall_elems; // elements with wall candidates

    // cell grid
    Vec3 grid_origin = Vec3::Zero();
    Vec3 inv_cell = Vec3::Ones();
    double cell_size = 1.0;
    int nx = 1, ny = 1, nz = 1;
    std::vector<std::uint32_t> cell_start, cell_order, elem_cell;
    double r_max = 0.0;
    double bins_radius = 0.0; // radius the mesh bins were built for
    // FastSkin (neighbour.cpp assign_skins): some sphere has a half skin above skin_m / 2, and
    // the largest one; derived from el.half_skin, so a checkpoint needs only the arrays
    bool any_fast = false;
    double half_skin_max = 0.0;

    // threads
    int nthreads = 1;
    std::vector<detail::ThreadBuffers> bufs;
    std::vector<std::uint32_t> elem_range, pair_range, wall_range, clump_range;

    std::int64_t step = 0;
    bool need_rebuild = true;
    bool forces_valid = false;
    bool time_step_checked = false;
    std::int64_t rebuilds_since_resort = 0;
    std::int64_t last_touching = 0;

    std::vector<WallLoad> wall_last, wall_mean;
    std::vector<detail::WallAccum> wall_mean_acc;
    std::int64_t wall_mean_steps = 0;

    Timings timings;
    std::optional<Error> trip; // guard error raised inside the step loop
    GuardTrip last_trip;       // the same, as values (Simulation::last_guard_trip)

    // energy guard bookkeeping
    double guard_energy = 0.0;
    double guard_work = 0.0;     // wall work since the last check
    double guard_inserted = 0.0; // energy brought by inserted bodies minus removed
    bool guard_primed = false;
    double guard_scale_prev = 0.0;

    // ---- set-up helpers (simulation.cpp) ----
    Result<void> validate_material(MaterialIdx m, const char* what) const;
    std::uint32_t add_element(double radius, double mass, double inv_mass, double inv_inertia,
                              std::uint32_t material, std::int32_t owner, std::uint32_t component,
                              std::uint32_t body_id, const Vec3& x, const Vec3& v, const Vec3& w);
    BodyId insert_sphere_body(const SphereSpec& s);
    BodyId insert_clump_body(const ClumpSpec& s);
    void update_clump_components(std::uint32_t c);
    void update_clump_components(std::uint32_t c, const Eigen::Matrix3d& r); // r: rotation of q
    void update_clump_velocities(std::uint32_t c);         // v and w changed, orientation not
    void account_added_body(BodyId id, double sign = 1.0); // energy-guard bookkeeping
    void mark_dirty() {
        need_rebuild = true;
        forces_valid = false;
    }
    double time_s() const { return static_cast<double>(step) * config.dt_s; }

    // ---- stages ----
    void setup_run();                      // materials, threads, buffers (run.cpp)
    void update_wall_kinematics(double t); // walls.cpp
    void advance_springs(double t_next);   // walls.cpp: sprung walls' slider, one step
    double max_wall_displacement() const;  // walls.cpp
    // Neighbour rebuild (neighbour.cpp) in stages: begin and end on one thread, search and place
    // per part of the rows (every thread in the step loop; rebuild() runs them all in turn).
    Result<void> rebuild();
    Result<void> rebuild_begin();
    void rebuild_search(std::uint32_t part, std::uint32_t parts);
    void rebuild_merge(std::uint32_t parts);
    void rebuild_place(std::uint32_t part, std::uint32_t parts);
    Result<void> rebuild_end();
    void compute_ranges();
    void assign_skins();    // FastSkin: half skins from the speeds (after the re-sort)
    void note_fast_skins(); // any_fast and half_skin_max from el.half_skin
    void search_fast_row(std::uint32_t i, std::vector<std::uint32_t>& out) const;
    template <class Rolling> void run_steps(std::int64_t n); // step.cpp
    template <class Rolling> void prime_forces();
    Result<void> run_chunk(std::int64_t n); // dispatch over the rolling registry
    Result<void> prime();

    // ---- rest (observe.cpp, insertion.cpp) ----
    Energies energies() const;
    Result<void> energy_guard();
    void do_insertions(double t);
    void collect_removals_by_region();
    void apply_step_removals(); // step.cpp: bodies flagged in a removal region -> removed
    bool overlaps_existing(const Vec3& c, double r, const std::vector<Vec3>& batch_c,
                           const std::vector<double>& batch_r) const;
    ParticleSnapshot snapshot() const;
    void fill_wall_loads();
};

} // namespace sowsim::dem
