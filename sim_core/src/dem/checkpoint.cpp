// Simulation::export_state / import_state: everything the next step depends on, as bytes.
//
// Set-up (config, materials, templates, wall geometry and options, inserter and removal configs)
// is not stored: the importer is built by the same set-up code, and the state's set-up
// fingerprint must match it. What is stored is what the steps change: every element and clump
// array in its current (re-sorted) order, the body table, uid counter, neighbour list with its
// contact history, wall candidate lists and wall-contact slots with theirs, the cell grid, the
// walls' kinematic and sprung-slider state, inserter counters and random streams, removal counts,
// the step counter and rebuild/re-sort schedule, wall-load accumulators, energy-guard bookkeeping
// and timings. Keeping the neighbour list (instead of rebuilding on import) is what makes the
// resumed run take the same rebuilds and sum forces in the same order, so it matches an
// uninterrupted run bit for bit at the same thread count.
#include "sowsim/dem/checkpoint_codec.hpp"

#include "simulation_impl.hpp"

#include <omp.h>

#include <string>

namespace sowsim::dem {

namespace {

constexpr std::string_view kMagic = "SOWDEMST";
// 1: first layout. 2: per-sphere half skins and skin weights (FastSkin) and its settings in the
// fingerprint.
constexpr std::uint32_t kVersion = 2;

void put_pose(ByteWriter& w, const geometry::Pose& p) {
    w.put(p.rotation.w());
    w.put(p.rotation.x());
    w.put(p.rotation.y());
    w.put(p.rotation.z());
    put_vec3(w, p.translation);
}
bool get_pose(ByteReader& r, geometry::Pose& p, const char* f) {
    double qw = 1, qx = 0, qy = 0, qz = 0;
    r.get(qw, f);
    r.get(qx, f);
    r.get(qy, f);
    r.get(qz, f);
    p.rotation = Quat(qw, qx, qy, qz);
    return get_vec3(r, p.translation, f);
}
void put_load(ByteWriter& w, const WallLoad& l) {
    put_vec3(w, l.force_n);
    put_vec3(w, l.torque_nm);
    put_vec3(w, l.rolling_torque_nm);
    w.put(l.power_w);
    w.put(l.contacts);
}
bool get_load(ByteReader& r, WallLoad& l, const char* f) {
    get_vec3(r, l.force_n, f);
    get_vec3(r, l.torque_nm, f);
    get_vec3(r, l.rolling_torque_nm, f);
    r.get(l.power_w, f);
    return r.get(l.contacts, f);
}

// What the importer's set-up must agree on. Walls by kind and name; meshes by triangle count.
struct Fingerprint {
    double dt_s = 0.0;
    double skin_m = 0.0;
    std::uint64_t materials = 0, templates = 0, walls = 0, inserters = 0, removals = 0;
    std::int32_t history_stride = 0;
    std::uint32_t rolling = 0;
    std::uint64_t fast_skin = 0; // 64 bits: the struct is written raw, so no padding
    double fast_skin_quantile = 0.0, fast_skin_ratio = 0.0;
};

Fingerprint fingerprint_of(const Simulation::Impl& im) {
    Fingerprint f;
    f.dt_s = im.config.dt_s;
    f.skin_m = im.config.skin_m;
    f.materials = im.materials.size();
    f.templates = im.templates.size();
    f.walls = im.walls.size();
    f.inserters = im.flow.inserters.size();
    f.removals = im.flow.removals.size();
    f.history_stride = im.history_stride;
    f.rolling = static_cast<std::uint32_t>(im.config.contact.rolling);
    f.fast_skin = im.config.fast_skin.enabled ? 1u : 0u;
    f.fast_skin_quantile = im.config.fast_skin.speed_quantile;
    f.fast_skin_ratio = im.config.fast_skin.max_ratio;
    return f;
}

std::string wall_signature(const detail::Wall& w) {
    std::string s = std::to_string(static_cast<int>(w.kind)) + ":" + w.name;
    if (w.kind == detail::WallKind::mesh)
        s += ":" + std::to_string(w.mesh.triangle_count());
    return s + (w.sprung ? ":sprung" : "") + (w.rocking ? ":rocking" : "");
}

Error refuse(const std::string& why) {
    return Error::at(ErrorCode::invalid_value, "/checkpoint",
                     "DEM engine checkpoint refused: " + why);
}

// Elements, clumps and the body table.
void put_bodies(ByteWriter& w, const Simulation::Impl& im) {
#define SOWSIM_PUT(a) w.put_vec(im.el.a);
    SOWSIM_DEM_ELEMENT_ARRAYS(SOWSIM_PUT)
#undef SOWSIM_PUT
    const auto& c = im.cl;
    for (const detail::DVec* v :
         {&c.x,  &c.y,  &c.z,  &c.vx, &c.vy,   &c.vz,        &c.lx,        &c.ly,       &c.lz,
          &c.qw, &c.qx, &c.qy, &c.qz, &c.wx,   &c.wy,        &c.wz,        &c.fx,       &c.fy,
          &c.fz, &c.tx, &c.ty, &c.tz, &c.mass, &c.inertia_x, &c.inertia_y, &c.inertia_z})
        w.put_vec(*v);
    for (const detail::U32Vec* v : {&c.tmpl, &c.material, &c.body_id, &c.elem_start, &c.elems})
        w.put_vec(*v);

    w.put<std::uint64_t>(im.bodies.size());
    for (const BodySlot& b : im.bodies) {
        w.put(static_cast<std::uint8_t>(b.kind));
        w.put(b.slot);
    }
    w.put<std::uint64_t>(im.live_bodies);
    w.put(im.next_uid);
}

// Each wall's kinematic, spring and rocking state (its set-up is in the signature).
void put_walls(ByteWriter& w, const Simulation::Impl& im) {
    for (const auto& wall : im.walls) {
        w.put<std::uint8_t>(wall.moving ? 1 : 0);
        put_pose(w, wall.pose);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                w.put(wall.rot(i, j));
        put_vec3(w, wall.omega);
        put_vec3(w, wall.v_origin);
        put_vec3(w, wall.reference_world);
        put_pose(w, wall.pose_at_rebuild);
        w.put(wall.displacement_since_rebuild);
        w.put(wall.work_j);
        w.put(wall.s);
        w.put(wall.s_dot);
        w.put(wall.f_along);
        put_vec3(w, wall.d_world);
        if (wall.rocking) {
            w.put(wall.psi);
            w.put(wall.psi_dot);
            w.put(wall.m_about);
            put_vec3(w, wall.rock_axis_world);
            put_vec3(w, wall.pivot_world);
        }
        w.put(wall.bins_margin);
    }
}

// Inserters and removal regions.
void put_flow(ByteWriter& w, const Simulation::Impl& im) {
    for (const auto& ins : im.flow.inserters) {
        w.put(ins.status);
        w.put(ins.next_time_s);
        w.put(ins.rng);
    }
    for (const auto& rm : im.flow.removals)
        w.put(rm.status);
}

// Neighbour list, wall candidates and wall contact slots with their histories.
void put_contacts(ByteWriter& w, const Simulation::Impl& im) {
    for (const detail::U32Vec* v : {&im.nbrs.row_start, &im.nbrs.nbr, &im.nbrs.nbr_i})
        w.put_vec(*v);
    w.put_vec(im.nbrs.hist);
    for (const detail::U32Vec* v :
         {&im.wcon.wc_start, &im.wcon.wc_wall, &im.wcon.wc_tri_start, &im.wcon.wc_tris,
          &im.wcon.ws_start, &im.wcon.ws_stamp, &im.wcon.ws_patch})
        w.put_vec(*v);
    w.put_vec(im.wcon.ws_key);
    w.put_vec(im.wcon.ws_hist);
    w.put_vec(im.wcon.ws_delta);
    w.put_vec(im.wcon.wall_elems);
}

// The cell grid of the last rebuild.
void put_grid(ByteWriter& w, const Simulation::Impl& im) {
    put_vec3(w, im.grid.origin);
    put_vec3(w, im.grid.inv_cell);
    w.put(im.grid.cell_size);
    w.put(im.grid.nx);
    w.put(im.grid.ny);
    w.put(im.grid.nz);
    w.put_vec(im.grid.cell_start);
    w.put_vec(im.grid.cell_order);
    w.put_vec(im.grid.elem_cell);
    w.put(im.grid.r_max);
    w.put(im.grid.bins_radius);
}

// Step count and flags, wall loads, timings and the energy guard.
void put_progress(ByteWriter& w, const Simulation::Impl& im) {
    w.put(im.step);
    w.put<std::uint8_t>(im.need_rebuild ? 1 : 0);
    w.put<std::uint8_t>(im.forces_valid ? 1 : 0);
    w.put<std::uint8_t>(im.time_step_checked ? 1 : 0);
    w.put(im.nbrs.rebuilds_since_resort);
    w.put(im.loads.touching);

    w.put<std::uint64_t>(im.loads.last.size());
    for (const auto& l : im.loads.last)
        put_load(w, l);
    w.put<std::uint64_t>(im.loads.mean.size());
    for (const auto& l : im.loads.mean)
        put_load(w, l);
    w.put_vec(im.loads.mean_acc);
    w.put(im.loads.mean_steps);

    w.put(im.timings);
    w.put(im.guards.energy);
    w.put(im.guards.work);
    w.put(im.guards.inserted);
    w.put<std::uint8_t>(im.guards.primed ? 1 : 0);
    w.put(im.guards.scale_prev);
}

// The checkpoint was written by a simulation of this set-up: fingerprint, walls, templates.
Result<void> check_setup(ByteReader& r, const Fingerprint& fp, const Simulation::Impl& cur) {
    const Fingerprint mine = fingerprint_of(cur);
    if (fp.dt_s != mine.dt_s || fp.skin_m != mine.skin_m)
        return refuse("written with dt " + std::to_string(fp.dt_s) + " s and skin " +
                      std::to_string(fp.skin_m) + " m, this simulation has " +
                      std::to_string(mine.dt_s) + " s and " + std::to_string(mine.skin_m) + " m");
    if (fp.materials != mine.materials || fp.templates != mine.templates ||
        fp.walls != mine.walls || fp.inserters != mine.inserters || fp.removals != mine.removals ||
        fp.rolling != mine.rolling)
        return refuse("written by a simulation with " + std::to_string(fp.materials) +
                      " materials, " + std::to_string(fp.templates) + " templates, " +
                      std::to_string(fp.walls) + " walls, " + std::to_string(fp.inserters) +
                      " inserters, " + std::to_string(fp.removals) +
                      " removal regions; this one has " + std::to_string(mine.materials) + ", " +
                      std::to_string(mine.templates) + ", " + std::to_string(mine.walls) + ", " +
                      std::to_string(mine.inserters) + ", " + std::to_string(mine.removals) +
                      " (or another rolling model): not its set-up");
    if (fp.fast_skin != mine.fast_skin || fp.fast_skin_quantile != mine.fast_skin_quantile ||
        fp.fast_skin_ratio != mine.fast_skin_ratio)
        return refuse("written with fast_skin " + std::string(fp.fast_skin ? "on" : "off") +
                      " (quantile " + std::to_string(fp.fast_skin_quantile) + ", max ratio " +
                      std::to_string(fp.fast_skin_ratio) + "), this simulation has " +
                      (mine.fast_skin ? "on" : "off") + " (" +
                      std::to_string(mine.fast_skin_quantile) + ", " +
                      std::to_string(mine.fast_skin_ratio) + ")");
    for (std::size_t k = 0; k < cur.walls.size(); ++k) {
        std::string sig;
        r.get_string(sig, "wall signature");
        if (r.ok() && sig != wall_signature(cur.walls[k]))
            return refuse("wall " + std::to_string(k) + " was '" + sig + "', here it is '" +
                          wall_signature(cur.walls[k]) + "'");
    }
    for (std::size_t k = 0; k < cur.templates.size(); ++k) {
        std::uint64_t n = 0;
        r.get(n, "template sphere count");
        if (r.ok() && n != cur.templates[k].spheres().size())
            return refuse("clump template " + std::to_string(k) + " differs");
    }
    return {};
}

Result<void> get_bodies(ByteReader& r, Simulation::Impl& im) {
#define SOWSIM_GET(a) r.get_vec(im.el.a, "elements." #a);
    SOWSIM_DEM_ELEMENT_ARRAYS(SOWSIM_GET)
#undef SOWSIM_GET
    auto& c = im.cl;
    for (detail::DVec* v :
         {&c.x,  &c.y,  &c.z,  &c.vx, &c.vy,   &c.vz,        &c.lx,        &c.ly,       &c.lz,
          &c.qw, &c.qx, &c.qy, &c.qz, &c.wx,   &c.wy,        &c.wz,        &c.fx,       &c.fy,
          &c.fz, &c.tx, &c.ty, &c.tz, &c.mass, &c.inertia_x, &c.inertia_y, &c.inertia_z})
        r.get_vec(*v, "clumps");
    for (detail::U32Vec* v : {&c.tmpl, &c.material, &c.body_id, &c.elem_start, &c.elems})
        r.get_vec(*v, "clumps");

    std::uint64_t nb = 0;
    r.get(nb, "body count");
    if (r.ok() && nb > r.remaining() / 5)
        return refuse("body count " + std::to_string(nb) + " does not fit the bytes left");
    im.bodies.assign(static_cast<std::size_t>(nb), BodySlot{});
    for (auto& b : im.bodies) {
        std::uint8_t kind = 0;
        r.get(kind, "body kind");
        r.get(b.slot, "body slot");
        if (kind > static_cast<std::uint8_t>(BodyKind::clump))
            return refuse("body kind " + std::to_string(kind) + " is not a kind");
        b.kind = static_cast<BodyKind>(kind);
    }
    std::uint64_t live = 0;
    r.get(live, "live bodies");
    im.live_bodies = static_cast<std::size_t>(live);
    r.get(im.next_uid, "next uid");
    return {};
}

// The walls in put_walls order; a mesh wall whose bins margin differs gets its bins again.
Result<void> get_walls(ByteReader& r, Simulation::Impl& im) {
    for (auto& wall : im.walls) {
        std::uint8_t moving = 0;
        r.get(moving, "wall moving");
        wall.moving = moving != 0;
        get_pose(r, wall.pose, "wall pose");
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                r.get(wall.rot(i, j), "wall rotation");
        get_vec3(r, wall.omega, "wall omega");
        get_vec3(r, wall.v_origin, "wall velocity");
        get_vec3(r, wall.reference_world, "wall torque reference");
        get_pose(r, wall.pose_at_rebuild, "wall rebuild pose");
        r.get(wall.displacement_since_rebuild, "wall displacement");
        r.get(wall.work_j, "wall work");
        r.get(wall.s, "wall opening");
        r.get(wall.s_dot, "wall opening rate");
        r.get(wall.f_along, "wall spring force");
        get_vec3(r, wall.d_world, "wall spring direction");
        if (wall.rocking) {
            r.get(wall.psi, "wall rocking angle");
            r.get(wall.psi_dot, "wall rocking rate");
            r.get(wall.m_about, "wall rocking torque");
            get_vec3(r, wall.rock_axis_world, "wall rocking axis");
            get_vec3(r, wall.pivot_world, "wall rocking pivot");
        }
        double margin = 0.0;
        r.get(margin, "wall bins margin");
        if (r.ok() && wall.kind == detail::WallKind::mesh && margin > 0.0 &&
            margin != wall.bins_margin) {
            // Bins are a pure function of the mesh and the margin: built again, not stored.
            auto bins = geometry::MeshBins::build(wall.mesh, margin);
            if (!bins)
                return refuse("wall '" + wall.name + "': " + bins.error().message);
            wall.bins = std::move(*bins);
        }
        wall.bins_margin = margin;
    }
    return {};
}

Result<void> get_flow(ByteReader& r, Simulation::Impl& im) {
    for (auto& ins : im.flow.inserters) {
        r.get(ins.status, "inserter status");
        r.get(ins.next_time_s, "inserter next time");
        r.get(ins.rng, "inserter random stream");
    }
    for (auto& rm : im.flow.removals)
        r.get(rm.status, "removal status");
    return {};
}

Result<void> get_contacts(ByteReader& r, Simulation::Impl& im) {
    for (detail::U32Vec* v : {&im.nbrs.row_start, &im.nbrs.nbr, &im.nbrs.nbr_i})
        r.get_vec(*v, "neighbour list");
    r.get_vec(im.nbrs.hist, "contact history");
    for (detail::U32Vec* v :
         {&im.wcon.wc_start, &im.wcon.wc_wall, &im.wcon.wc_tri_start, &im.wcon.wc_tris,
          &im.wcon.ws_start, &im.wcon.ws_stamp, &im.wcon.ws_patch})
        r.get_vec(*v, "wall contacts");
    r.get_vec(im.wcon.ws_key, "wall contact keys");
    r.get_vec(im.wcon.ws_hist, "wall contact history");
    r.get_vec(im.wcon.ws_delta, "wall contact overlaps");
    r.get_vec(im.wcon.wall_elems, "wall elements");
    return {};
}

Result<void> get_grid(ByteReader& r, Simulation::Impl& im) {
    get_vec3(r, im.grid.origin, "grid origin");
    get_vec3(r, im.grid.inv_cell, "grid cell inverse");
    r.get(im.grid.cell_size, "cell size");
    r.get(im.grid.nx, "grid nx");
    r.get(im.grid.ny, "grid ny");
    r.get(im.grid.nz, "grid nz");
    r.get_vec(im.grid.cell_start, "cell start");
    r.get_vec(im.grid.cell_order, "cell order");
    r.get_vec(im.grid.elem_cell, "element cells");
    r.get(im.grid.r_max, "largest radius");
    r.get(im.grid.bins_radius, "bins radius");
    return {};
}

Result<void> get_progress(ByteReader& r, Simulation::Impl& im) {
    std::uint8_t flag = 0;
    r.get(im.step, "step");
    r.get(flag, "need rebuild");
    im.need_rebuild = flag != 0;
    r.get(flag, "forces valid");
    im.forces_valid = flag != 0;
    r.get(flag, "time step checked");
    im.time_step_checked = flag != 0;
    r.get(im.nbrs.rebuilds_since_resort, "rebuilds since re-sort");
    r.get(im.loads.touching, "touching contacts");

    std::uint64_t nl = 0;
    r.get(nl, "wall loads");
    if (r.ok() && nl != im.walls.size())
        return refuse("wall loads for " + std::to_string(nl) + " walls");
    im.loads.last.assign(im.walls.size(), WallLoad{});
    for (auto& l : im.loads.last)
        get_load(r, l, "wall loads");
    r.get(nl, "mean wall loads");
    if (r.ok() && nl != im.walls.size())
        return refuse("mean wall loads for " + std::to_string(nl) + " walls");
    im.loads.mean.assign(im.walls.size(), WallLoad{});
    for (auto& l : im.loads.mean)
        get_load(r, l, "mean wall loads");
    r.get_vec(im.loads.mean_acc, "wall load sums");
    r.get(im.loads.mean_steps, "wall load steps");

    r.get(im.timings, "timings");
    r.get(im.guards.energy, "energy guard");
    r.get(im.guards.work, "energy guard work");
    r.get(im.guards.inserted, "energy guard insertions");
    r.get(flag, "energy guard primed");
    im.guards.primed = flag != 0;
    r.get(im.guards.scale_prev, "energy guard scale");
    return {};
}

// Cross-checks: indices a corrupt-but-digest-valid (foreign build) state could put out of
// range would be read unchecked by the step loop. First the array sizes, then the indices.
Result<void> check_sizes(const Simulation::Impl& im) {
    const auto& c = im.cl;
    const std::size_t n = im.el.size();
    bool sizes = true;
#define SOWSIM_SIZE(a) sizes &= im.el.a.size() == n;
    SOWSIM_DEM_ELEMENT_ARRAYS(SOWSIM_SIZE)
#undef SOWSIM_SIZE
    const std::size_t nc = c.x.size();
    for (const detail::DVec* v :
         {&c.y,  &c.z,  &c.vx, &c.vy,   &c.vz,        &c.lx,        &c.ly,       &c.lz, &c.qw,
          &c.qx, &c.qy, &c.qz, &c.wx,   &c.wy,        &c.wz,        &c.fx,       &c.fy, &c.fz,
          &c.tx, &c.ty, &c.tz, &c.mass, &c.inertia_x, &c.inertia_y, &c.inertia_z})
        sizes &= v->size() == nc;
    sizes &= c.tmpl.size() == nc && c.material.size() == nc && c.body_id.size() == nc &&
             (nc == 0 ? c.elem_start.size() <= 1 : c.elem_start.size() == nc + 1);
    const auto hs = static_cast<std::size_t>(im.history_stride);
    const bool lists =
        im.nbrs.row_start.empty() ||
        (im.nbrs.row_start.size() <= n + 1 && im.nbrs.row_start.back() == im.nbrs.nbr.size() &&
         im.nbrs.nbr_i.size() == im.nbrs.nbr.size() &&
         im.nbrs.hist.size() == im.nbrs.nbr.size() * hs);
    const bool slots =
        im.wcon.ws_start.empty() || (im.wcon.ws_start.back() == im.wcon.ws_key.size() &&
                                     im.wcon.ws_hist.size() == im.wcon.ws_key.size() * hs &&
                                     im.wcon.ws_stamp.size() == im.wcon.ws_key.size() &&
                                     im.wcon.ws_patch.size() == im.wcon.ws_key.size());
    if (!sizes || !lists || !slots)
        return refuse("inconsistent array sizes (elements " + std::to_string(n) + ", clumps " +
                      std::to_string(nc) + ")");
    return {};
}

Result<void> check_indices(const Simulation::Impl& im) {
    const auto& c = im.cl;
    const std::size_t n = im.el.size(), nc = c.x.size();
    for (std::size_t i = 0; i < n; ++i)
        if (!(im.el.half_skin[i] >= 0.5 * im.config.skin_m) || !(im.el.skin_w2[i] > 0.0) ||
            !(im.el.skin_w2[i] <= 1.0))
            return refuse("element " + std::to_string(i) + " has half skin " +
                          std::to_string(im.el.half_skin[i]) + " m and skin weight " +
                          std::to_string(im.el.skin_w2[i]) + " (need >= skin / 2 and in (0, 1])");
    for (std::size_t i = 0; i < n; ++i)
        if (im.el.body_id[i] >= im.bodies.size() || im.el.material[i] >= im.materials.size() ||
            (im.el.owner[i] >= 0 && static_cast<std::size_t>(im.el.owner[i]) >= nc))
            return refuse("element " + std::to_string(i) +
                          " refers to a body, material or clump "
                          "that does not exist");
    for (std::uint32_t e : c.elems)
        if (e >= n)
            return refuse("a clump lists element " + std::to_string(e) + " of " +
                          std::to_string(n));
    for (std::size_t k = 0; k < nc; ++k)
        if (c.tmpl[k] >= im.templates.size() || c.elem_start[k + 1] > c.elems.size() ||
            c.elem_start[k] > c.elem_start[k + 1])
            return refuse("clump " + std::to_string(k) + " is malformed");
    for (std::uint32_t j : im.nbrs.nbr)
        if (j >= n)
            return refuse("neighbour entry " + std::to_string(j) + " out of range");
    for (const BodySlot& b : im.bodies)
        if ((b.kind == BodyKind::single && b.slot >= n) ||
            (b.kind == BodyKind::clump && b.slot >= nc))
            return refuse("a body's slot is out of range");
    // Seeds inserted since the last rebuild are appended without wall candidates (as they are
    // without neighbour rows); the pending rebuild gives them theirs before the next forces.
    const bool walls_ok = im.wcon.wc_start.empty() || im.wcon.wc_start.size() == n + 1 ||
                          (im.need_rebuild && im.wcon.wc_start.size() < n + 1);
    if (!walls_ok)
        return refuse("wall candidate lists do not match the elements");
    for (std::uint32_t e : im.wcon.wall_elems)
        if (e >= n)
            return refuse("wall element " + std::to_string(e) + " out of range");
    for (std::uint32_t wi : im.wcon.wc_wall)
        if (wi >= im.walls.size())
            return refuse("wall candidate of wall " + std::to_string(wi) + " out of range");
    const std::size_t ncell = static_cast<std::size_t>(std::max(im.grid.nx, 0)) *
                              static_cast<std::size_t>(std::max(im.grid.ny, 0)) *
                              static_cast<std::size_t>(std::max(im.grid.nz, 0));
    if (!im.grid.cell_start.empty() && im.grid.cell_start.size() != ncell + 1)
        return refuse("cell grid of " + std::to_string(im.grid.cell_start.size()) + " starts for " +
                      std::to_string(ncell) + " cells");
    return {};
}

} // namespace

Result<std::vector<std::uint8_t>> Simulation::export_state() const {
    const auto& im = *impl_;
    if (!im.flow.pending_inserted.empty() || !im.flow.pending_removed.empty() || im.guards.trip)
        return Error{ErrorCode::internal,
                     "export_state: the simulation is inside a run (events pending)",
                     {}};
    ByteWriter w;
    const Fingerprint fp = fingerprint_of(im);
    w.put(fp);
    for (const auto& wall : im.walls)
        w.put_string(wall_signature(wall));
    for (const auto& t : im.templates)
        w.put<std::uint64_t>(t.spheres().size());
    // the order of the stages is the format (kVersion)
    put_bodies(w, im);
    put_walls(w, im);
    put_flow(w, im);
    put_contacts(w, im);
    put_grid(w, im);
    put_progress(w, im);
    const Bytes payload = w.take();
    return frame(kMagic, kVersion, payload);
}

Result<void> Simulation::import_state(std::span<const std::uint8_t> bytes) {
    auto payload = unframe(bytes, kMagic, kVersion, "DEM engine checkpoint");
    if (!payload)
        return payload.take_error();
    auto& cur = *impl_;
    ByteReader r(*payload);
    Fingerprint fp;
    r.get(fp, "set-up fingerprint");
    if (!r.ok())
        return refuse(r.error());
    if (auto ok = check_setup(r, fp, cur); !ok)
        return ok;
    // Read into a copy of the engine state, so a refused checkpoint leaves this one untouched.
    auto next = std::make_unique<Impl>(cur);
    Impl& im = *next;
    im.history_stride = fp.history_stride;
    for (auto* stage :
         {&get_bodies, &get_walls, &get_flow, &get_contacts, &get_grid, &get_progress})
        if (auto ok = (*stage)(r, im); !ok)
            return ok;
    if (!r.ok())
        return refuse(r.error());
    if (!r.at_end())
        return refuse(std::to_string(r.remaining()) + " bytes left over after the state");
    if (auto ok = check_sizes(im); !ok)
        return ok;
    if (auto ok = check_indices(im); !ok)
        return ok;
    im.note_fast_skins();
    const std::size_t n = im.el.size();
    // Thread ranges follow this process's thread count (bit-identity needs the writer's count).
    im.work.nthreads = im.config.threads > 0 ? im.config.threads : omp_get_max_threads();
    if (im.work.nthreads < 1)
        im.work.nthreads = 1;
    im.work.bufs.clear();
    im.guards.trip.reset();
    im.guards.last_trip = GuardTrip{};
    im.flow.pending_inserted.clear();
    im.flow.pending_removed.clear();
    if (!im.nbrs.row_start.empty() && im.nbrs.row_start.size() == n + 1)
        im.compute_ranges();
    // What run() would derive first (pair coefficients, buffers), so the accessors that read
    // them (contacts(), energies()) answer as the exporter's did.
    im.setup_run();
    impl_ = std::move(next);
    return {};
}

} // namespace sowsim::dem
