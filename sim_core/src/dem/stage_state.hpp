// The engine's per-stage state. Each struct is written by one stage (the file named in its
// comment) and only read by the others, so a stage's invariants live next to its data instead
// of in one flat bag of fields shared by every stage.
#pragma once

#include "state.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

namespace sowsim::dem::detail {

// Half neighbour list, CSR by element, and the contact history of each entry (neighbour.cpp).
struct NeighbourList {
    std::vector<std::uint32_t> row_start;
    std::vector<std::uint32_t> nbr;
    std::vector<std::uint32_t> nbr_i; // row (element i) of each entry
    DVec hist;
    RebuildScratch scratch;
    // FastSkin (assign_skins): some sphere has a half skin above skin_m / 2, and the largest
    // one; derived from Elements::half_skin, so a checkpoint needs only the arrays
    bool any_fast = false;
    double half_skin_max = 0.0;
    std::int64_t rebuilds_since_resort = 0;
};

// Wall candidates and wall contact slots, both CSR by element (neighbour.cpp builds them, the
// wall force loop fills the slots).
struct WallContacts {
    std::vector<std::uint32_t> wc_start, wc_wall, wc_tri_start, wc_tris;
    std::vector<std::uint32_t> ws_start, ws_stamp, ws_patch;
    std::vector<std::uint64_t> ws_key;
    DVec ws_hist, ws_delta;
    std::vector<std::uint32_t> wall_elems; // elements with wall candidates
};

// Cell grid of the pair search, also read by the insertion overlap test (neighbour.cpp).
struct CellGrid {
    Vec3 origin = Vec3::Zero();
    Vec3 inv_cell = Vec3::Ones();
    double cell_size = 1.0;
    int nx = 1, ny = 1, nz = 1;
    std::vector<std::uint32_t> cell_start, cell_order, elem_cell;
    double r_max = 0.0;
    double bins_radius = 0.0; // radius the mesh bins were built for

    std::size_t cell_count() const {
        return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) *
               static_cast<std::size_t>(nz);
    }
    // The cell holding point p; points outside the domain go to the nearest cell.
    std::uint32_t cell_of(double px, double py, double pz) const {
        const int ix = std::clamp(static_cast<int>((px - origin.x()) * inv_cell.x()), 0, nx - 1);
        const int iy = std::clamp(static_cast<int>((py - origin.y()) * inv_cell.y()), 0, ny - 1);
        const int iz = std::clamp(static_cast<int>((pz - origin.z()) * inv_cell.z()), 0, nz - 1);
        return static_cast<std::uint32_t>((static_cast<std::size_t>(iz) * ny + iy) * nx + ix);
    }
};

// Threads, their force buffers and the work ranges of each (run.cpp sizes, neighbour.cpp
// splits the ranges after each rebuild).
struct ThreadWork {
    int nthreads = 1;
    std::vector<ThreadBuffers> bufs;
    std::vector<std::uint32_t> elem_range, pair_range, wall_range, clump_range;
};

// Wall loads of the last step and their running mean (step.cpp), and the last step's number of
// touching contacts.
struct WallLoads {
    std::vector<WallLoad> last, mean;
    std::vector<WallAccum> mean_acc;
    std::int64_t mean_steps = 0;
    std::int64_t touching = 0;
};

// Guard trips and the energy guard's bookkeeping (observe.cpp checks, the stages add to it).
struct Guards {
    std::optional<Error> trip; // guard error raised inside the step loop
    GuardTrip last_trip;       // the same, as values (Simulation::last_guard_trip)
    double energy = 0.0;
    double work = 0.0;     // wall work since the last check
    double inserted = 0.0; // energy brought by inserted bodies minus removed
    bool primed = false;
    double scale_prev = 0.0;
};

// Inserters, removal regions and the events not yet handed out (insertion.cpp, step.cpp).
struct BodyFlow {
    std::vector<InserterState> inserters;
    std::vector<RemovalState> removals;
    std::vector<BodyRemoved> pending_removed;
    std::vector<BodyInserted> pending_inserted;
};

// Constants of one chunk of steps (step.cpp plan_chunk), read by every thread.
struct StepPlan {
    std::int64_t nsteps = 0;
    double dt = 0.0, h = 0.0; // time step and half of it
    double gx = 0.0, gy = 0.0, gz = 0.0;
    double skin = 0.0;
    bool guard = false; // the overlap guard is on
    double ov_frac = 0.0;
    bool any_moving = false, any_sprung = false; // some wall moves / has a slider or rocks
    bool direct = false; // one thread: forces summed straight into Elements::f*
    bool any_region = false;
    std::vector<Box> region_boxes;
    Box region_union; // bounding box of the removal regions
};

// One thread's place in the step loop: whether its single spheres already ran the next step's
// first half kick and drift fused with the last second one, and their displacement bound then.
struct ThreadStep {
    int tid = 0;
    std::size_t ut = 0;
    bool drifted = false;
    double d2max_drifted = 0.0;
};

} // namespace sowsim::dem::detail
