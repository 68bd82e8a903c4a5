// Simulation::Impl: the engine's private state and the stage functions. See simulation.hpp.
#pragma once

#include "clump_step_limit.hpp"
#include "stage_state.hpp"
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
    detail::BodyFlow flow;

    detail::NeighbourList nbrs;
    detail::WallContacts wcon;
    detail::CellGrid grid;
    detail::ThreadWork work;

    std::int64_t step = 0;
    bool need_rebuild = true;
    bool forces_valid = false;
    bool time_step_checked = false;
    // Filled by the first time-step report that meets a (template, material) pair (the first
    // run()'s check at the latest), read by every later one (clump_step_limit.cpp).
    mutable detail::ClumpPairCache clump_pairs;
    ClumpStepLimit clump_step_limit(double impact_m_s) const;

    detail::WallLoads loads;
    Timings timings;
    detail::Guards guards;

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
    void keep_old_pair_histories(std::size_t n_old); // rebuild_begin's steps, in order
    void keep_old_wall_histories(std::size_t n_old);
    Result<void> remove_leaving_bodies();
    void size_grid(std::size_t n_old);
    std::vector<std::uint32_t> new_element_order(std::size_t n_old, bool resort) const;
    void reorder_elements(const std::vector<std::uint32_t>& new_to_old, bool resort);
    void bin_elements();
    void rebuild_search(std::uint32_t part, std::uint32_t parts);
    void rebuild_merge(std::uint32_t parts);
    void rebuild_place(std::uint32_t part, std::uint32_t parts);
    Result<void> rebuild_end();
    Result<void> ensure_wall_bins(); // rebuild_end's steps, in order
    void list_wall_candidates();
    std::uint32_t wall_slot_count(const detail::Wall& wall, const Vec3& xb, double rr,
                                  std::vector<geometry::SurfaceContact>& scratch);
    void restore_wall_histories();
    void set_skin_reference();
    void compute_ranges();
    void assign_skins();    // FastSkin: half skins from the speeds (after the re-sort)
    void note_fast_skins(); // any_fast and half_skin_max from el.half_skin
    void search_fast_row(std::uint32_t i, std::vector<std::uint32_t>& out) const;
    // The step loop (step.cpp): run_steps runs a chunk in one parallel region, through these
    // stages, each called on every thread unless it says thread 0.
    template <class Rolling> void run_steps(std::int64_t n);
    detail::StepPlan plan_chunk(std::int64_t nsteps) const;
    double first_half(const detail::StepPlan& p, detail::ThreadStep& ts);
    double first_half_clumps(const detail::StepPlan& p, std::size_t ut, double d2max);
    bool rebuild_due(const detail::StepPlan& p, bool& bad) const;
    bool rebuild_in_step(int tid);
    template <class Rolling>
    void forces_in_step(detail::ThreadStep& ts, std::int64_t step_now, double& t_pair,
                        double& t_wall);
    bool slot_overflow_tripped(int tid, std::int64_t step_now);
    bool overlap_tripped(const detail::StepPlan& p, int tid, std::int64_t step_now);
    void second_half(const detail::StepPlan& p, detail::ThreadStep& ts, bool last,
                     std::int64_t step_now);
    void screen_regions(const detail::StepPlan& p, std::size_t ut, double t_s,
                        detail::ThreadBuffers& tb) const;
    void second_half_clumps(const detail::StepPlan& p, detail::ThreadStep& ts,
                            std::int64_t step_now);
    void sum_wall_loads(double dt);          // thread 0
    void note_non_finite(std::int64_t done); // after the parallel region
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
