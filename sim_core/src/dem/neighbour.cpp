// Neighbour rebuild: removal of bodies, re-sorting by cell, cell lists, the half neighbour list in
// CSR form, wall candidates, and carrying contact history over (keyed by element uid, so history
// survives re-sorting and removals).
#include "simulation_impl.hpp"

#include "sowsim/geometry/mesh_contact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace sowsim::dem {

namespace detail {

void Elements::resize(std::size_t n) {
#define SOWSIM_RESIZE(a) a.resize(n);
    SOWSIM_DEM_ELEMENT_ARRAYS(SOWSIM_RESIZE)
#undef SOWSIM_RESIZE
}

namespace {
template <class V> void permute_vec(V& v, const std::vector<std::uint32_t>& new_to_old, V& tmp) {
    tmp.resize(new_to_old.size());
    for (std::size_t k = 0; k < new_to_old.size(); ++k)
        tmp[k] = v[new_to_old[k]];
    v.swap(tmp);
}
} // namespace

void Elements::permute(const std::vector<std::uint32_t>& new_to_old) {
    DVec td;
    U32Vec tu;
    I32Vec ti;
    auto apply = [&](auto& vec) {
        using T = std::decay_t<decltype(vec)>;
        if constexpr (std::is_same_v<T, DVec>)
            permute_vec(vec, new_to_old, td);
        else if constexpr (std::is_same_v<T, U32Vec>)
            permute_vec(vec, new_to_old, tu);
        else
            permute_vec(vec, new_to_old, ti);
    };
#define SOWSIM_PERMUTE(a) apply(a);
    SOWSIM_DEM_ELEMENT_ARRAYS(SOWSIM_PERMUTE)
#undef SOWSIM_PERMUTE
}

std::vector<std::uint32_t> Clumps::compact(const std::vector<std::uint8_t>& keep) {
    std::vector<std::uint32_t> new_to_old;
    for (std::uint32_t c = 0; c < size(); ++c)
        if (keep[c])
            new_to_old.push_back(c);
    return reorder(new_to_old);
}

std::vector<std::uint32_t> Clumps::reorder(const std::vector<std::uint32_t>& new_to_old) {
    std::vector<std::uint32_t> old_to_new(size(), kNone);
    bool identity = new_to_old.size() == size();
    for (std::size_t k = 0; k < new_to_old.size(); ++k) {
        old_to_new[new_to_old[k]] = static_cast<std::uint32_t>(k);
        identity = identity && new_to_old[k] == k;
    }
    if (identity)
        return old_to_new;
    DVec td;
    U32Vec tu;
    for (DVec* v :
         {&x,  &y,  &z,  &vx, &vy, &vz, &lx, &ly, &lz, &qw,   &qx,        &qy,        &qz,
          &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &mass, &inertia_x, &inertia_y, &inertia_z})
        permute_vec(*v, new_to_old, td);
    for (U32Vec* v : {&tmpl, &material, &body_id})
        permute_vec(*v, new_to_old, tu);
    U32Vec start{0}, list;
    for (std::uint32_t c : new_to_old) {
        for (std::uint32_t k = elem_start[c]; k < elem_start[c + 1]; ++k)
            list.push_back(elems[k]);
        start.push_back(static_cast<std::uint32_t>(list.size()));
    }
    elem_start.swap(start);
    elems.swap(list);
    return old_to_new;
}

} // namespace detail

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr std::uint64_t kEmptyKey = ~0ull;

std::string fmt3(double a, double b, double c) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.5g, %.5g, %.5g)", a, b, c);
    return buf;
}

} // namespace

void Simulation::Impl::compute_ranges() {
    const auto t = static_cast<std::size_t>(work.nthreads);
    const std::size_t n = el.size();
    work.elem_range.assign(t + 1, 0);
    work.clump_range.assign(t + 1, 0);
    work.pair_range.assign(t + 1, 0);
    work.wall_range.assign(t + 1, 0);
    for (std::size_t k = 0; k <= t; ++k) {
        work.elem_range[k] = static_cast<std::uint32_t>(n * k / t);
        work.clump_range[k] = static_cast<std::uint32_t>(cl.size() * k / t);
    }
    // Pair work: balance neighbour entries (plus a per-row constant for the row overhead).
    const double total = static_cast<double>(nbrs.nbr.size()) + 2.0 * static_cast<double>(n);
    std::size_t i = 0;
    for (std::size_t k = 1; k < t; ++k) {
        const double target = total * static_cast<double>(k) / static_cast<double>(t);
        while (i < n &&
               static_cast<double>(nbrs.row_start[i]) + 2.0 * static_cast<double>(i) < target)
            ++i;
        work.pair_range[k] = static_cast<std::uint32_t>(i);
    }
    work.pair_range[t] = static_cast<std::uint32_t>(n);
    // Wall work: balance candidate counts over the elements that have any.
    const std::size_t nw = wcon.wall_elems.size();
    std::size_t cand_total = 0;
    for (std::uint32_t e : wcon.wall_elems)
        cand_total += wcon.wc_start[e + 1] - wcon.wc_start[e];
    std::size_t acc = 0, pos = 0;
    for (std::size_t k = 1; k < t; ++k) {
        const std::size_t target = cand_total * k / t;
        while (pos < nw && acc < target) {
            acc += wcon.wc_start[wcon.wall_elems[pos] + 1] - wcon.wc_start[wcon.wall_elems[pos]];
            ++pos;
        }
        work.wall_range[k] = static_cast<std::uint32_t>(pos);
    }
    work.wall_range[t] = static_cast<std::uint32_t>(nw);
}

Result<void> Simulation::Impl::rebuild() {
    if (auto r = rebuild_begin(); !r)
        return r;
    const auto parts = static_cast<std::uint32_t>(std::max(work.nthreads, 1));
    for (std::uint32_t t = 0; t < parts; ++t)
        rebuild_search(t, parts);
    rebuild_merge(parts);
    for (std::uint32_t t = 0; t < parts; ++t)
        rebuild_place(t, parts);
    return rebuild_end();
}

Result<void> Simulation::Impl::rebuild_begin() {
    auto t_start = Clock::now();
    const std::size_t n_old = el.size();
    // Histories keyed by uid first: the element order changes below.
    keep_old_pair_histories(n_old);
    keep_old_wall_histories(n_old);
    if (auto r = remove_leaving_bodies(); !r)
        return r;
    size_grid(n_old);
    const bool resort =
        config.resort_every > 0 && ++nbrs.rebuilds_since_resort >= config.resort_every;
    if (resort)
        nbrs.rebuilds_since_resort = 0;
    reorder_elements(new_element_order(n_old, resort), resort);
    bin_elements();
    if (config.fast_skin.enabled)
        assign_skins();
    // the searches of rebuild_search write their rows' local offsets here, part by part
    nbrs.row_start.assign(el.size() + 1, 0);
    nbrs.scratch.parts.resize(static_cast<std::size_t>(std::max(work.nthreads, 1)));
    timings.binning_s += seconds_since(t_start);
    nbrs.scratch.t_neighbour = Clock::now();
    return {};
}

// Old touching histories keyed by (smaller uid, larger uid), oriented from the smaller, sorted
// by key. Rows exist for the elements present at the last rebuild; elements inserted since are
// appended after them and have no history yet.
void Simulation::Impl::keep_old_pair_histories(std::size_t n_old) {
    auto& rs = nbrs.scratch;
    const int hs = history_stride;
    const auto hsz = static_cast<std::size_t>(hs);
    std::vector<std::uint64_t> old_keys;
    std::vector<double>& old_h = rs.old_h;
    old_h.clear();
    const std::size_t rows_old = nbrs.row_start.empty() ? 0 : nbrs.row_start.size() - 1;
    if (rows_old > 0 && rows_old <= n_old && nbrs.hist.size() == nbrs.nbr.size() * hsz) {
        for (std::size_t i = 0; i < rows_old; ++i)
            for (std::uint32_t k = nbrs.row_start[i]; k < nbrs.row_start[i + 1]; ++k) {
                const double* h = &nbrs.hist[k * hsz];
                bool any = false;
                for (int q = 0; q < hs; ++q)
                    any |= h[q] != 0.0;
                if (!any)
                    continue;
                const std::uint32_t ui = el.uid[i], uj = el.uid[nbrs.nbr[k]];
                const double sign = ui < uj ? 1.0 : -1.0;
                old_keys.push_back((static_cast<std::uint64_t>(std::min(ui, uj)) << 32) |
                                   std::max(ui, uj));
                for (int q = 0; q < hs; ++q)
                    old_h.push_back(sign * h[q]);
            }
    }
    std::vector<std::uint32_t>& old_order = rs.old_order;
    old_order.resize(old_keys.size());
    std::iota(old_order.begin(), old_order.end(), 0u);
    std::sort(old_order.begin(), old_order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return old_keys[a] < old_keys[b]; });
    std::vector<std::uint64_t>& sorted_keys = rs.sorted_keys;
    sorted_keys.resize(old_keys.size());
    for (std::size_t k = 0; k < old_order.size(); ++k)
        sorted_keys[k] = old_keys[old_order[k]];
}

// Old wall contact slots keyed by (uid, wall key), sorted, with their histories.
void Simulation::Impl::keep_old_wall_histories(std::size_t n_old) {
    auto& rs = nbrs.scratch;
    const auto hsz = static_cast<std::size_t>(history_stride);
    using OldWall = detail::RebuildScratch::OldWall;
    std::vector<OldWall>& old_walls = rs.old_walls;
    old_walls.clear();
    const std::size_t wall_rows_old = wcon.ws_start.empty() ? 0 : wcon.ws_start.size() - 1;
    if (wall_rows_old > 0 && wall_rows_old <= n_old) {
        for (std::size_t i = 0; i < wall_rows_old; ++i)
            for (std::uint32_t s = wcon.ws_start[i]; s < wcon.ws_start[i + 1]; ++s)
                if (wcon.ws_key[s] != kEmptyKey)
                    old_walls.push_back({el.uid[i], wcon.ws_key[s], wcon.ws_patch[s], s});
    }
    std::sort(old_walls.begin(), old_walls.end(), [](const OldWall& a, const OldWall& b) {
        return a.uid != b.uid ? a.uid < b.uid : a.key < b.key;
    });
    std::vector<double>& old_wall_h = rs.old_wall_h;
    old_wall_h.resize(old_walls.size() * hsz);
    for (std::size_t k = 0; k < old_walls.size(); ++k)
        for (std::size_t q = 0; q < hsz; ++q)
            old_wall_h[k * hsz + q] = wcon.ws_hist[old_walls[k].src * hsz + q];
}

// Bodies in a removal region, escapes and bodies removed by the caller leave the body table
// (events and energy bookkeeping); an escape is an error under EscapePolicy::error.
Result<void> Simulation::Impl::remove_leaving_bodies() {
    const double t_now = time_s();
    for (std::uint32_t b = 0; b < bodies.size(); ++b) {
        BodySlot& bs = bodies[b];
        if (bs.kind == BodyKind::none)
            continue;
        Vec3 p, v;
        double m;
        if (bs.kind == BodyKind::single) {
            p = {el.x[bs.slot], el.y[bs.slot], el.z[bs.slot]};
            v = {el.vx[bs.slot], el.vy[bs.slot], el.vz[bs.slot]};
            m = el.mass[bs.slot];
        } else {
            p = {cl.x[bs.slot], cl.y[bs.slot], cl.z[bs.slot]};
            v = {cl.vx[bs.slot], cl.vy[bs.slot], cl.vz[bs.slot]};
            m = cl.mass[bs.slot];
        }
        RegionIdx region{};
        bool remove = false;
        for (std::uint32_t r = 0; r < flow.removals.size(); ++r)
            if (flow.removals[r].config.region.contains(p)) {
                region = RegionIdx{r};
                remove = true;
                flow.removals[r].status.removed++;
                flow.removals[r].status.removed_mass_kg += m;
                break;
            }
        if (!remove && !(config.domain.contains(p))) {
            if (config.guards.escape == EscapePolicy::error || !p.allFinite()) {
                guards.last_trip = {GuardKind::escape, step, BodyId{b}, BodyId{},
                                    WallIdx{},         0.0,  0.0};
                return Error{ErrorCode::simulation_diverged,
                             "step " + std::to_string(step) + ": body " + std::to_string(b) +
                                 " left the domain box: position " + fmt3(p.x(), p.y(), p.z()) +
                                 " m, velocity " + fmt3(v.x(), v.y(), v.z()) + " m/s",
                             {}};
            }
            remove = true;
        }
        if (remove) {
            double pk = 0.0;
            if (bs.kind == BodyKind::single)
                pk = el.peak_f2[bs.slot];
            else
                for (std::uint32_t k = cl.elem_start[bs.slot]; k < cl.elem_start[bs.slot + 1]; ++k)
                    pk = std::max(pk, el.peak_f2[cl.elems[k]]);
            flow.pending_removed.push_back({t_now, BodyId{b}, region, p, v, m, std::sqrt(pk)});
            const double speed2 = v.squaredNorm();
            guards.inserted -= 0.5 * m * speed2 - m * config.gravity_m_s2.dot(p);
            bs.kind = BodyKind::none;
            --live_bodies;
        }
    }

    return {};
}

// Cells at least 2 r_max + skin, total capped near 8 n.
void Simulation::Impl::size_grid(std::size_t n_old) {
    grid.r_max = 0.0;
    for (std::size_t i = 0; i < n_old; ++i)
        grid.r_max = std::max(grid.r_max, el.radius[i]);
    const Vec3 ext = config.domain.max - config.domain.min;
    double cs = std::max(2.0 * grid.r_max + config.skin_m, 1e-12);
    const double cell_cap = std::max(8.0 * static_cast<double>(n_old), 4096.0);
    while ((std::floor(ext.x() / cs) + 1) * (std::floor(ext.y() / cs) + 1) *
               (std::floor(ext.z() / cs) + 1) >
           cell_cap)
        cs *= 1.25;
    grid.nx = std::max(1, static_cast<int>(std::floor(ext.x() / cs)));
    grid.ny = std::max(1, static_cast<int>(std::floor(ext.y() / cs)));
    grid.nz = std::max(1, static_cast<int>(std::floor(ext.z() / cs)));
    grid.cell_size = cs;
    grid.origin = config.domain.min;
    grid.inv_cell = Vec3(grid.nx / ext.x(), grid.ny / ext.y(), grid.nz / ext.z());
}

// New element order: kept elements, by cell when re-sorting is due (counting sort, stable).
std::vector<std::uint32_t> Simulation::Impl::new_element_order(std::size_t n_old,
                                                               bool resort) const {
    const std::size_t ncell = grid.cell_count();
    auto cell_of = [&](double px, double py, double pz) { return grid.cell_of(px, py, pz); };
    std::vector<std::uint32_t> new_to_old;
    new_to_old.reserve(n_old);
    std::vector<std::uint32_t> cells_old(n_old);
    for (std::size_t i = 0; i < n_old; ++i)
        cells_old[i] = cell_of(el.x[i], el.y[i], el.z[i]);
    auto kept = [&](std::size_t i) { return bodies[el.body_id[i]].kind != BodyKind::none; };
    if (resort) {
        // A clump moves as one unit: its components go together, in template order, into the
        // cell of its first component, so the integration reads and writes them in sequence
        // (scattered over the cells they cost a cache miss each, twice a step).
        auto unit_of = [&](std::size_t i) -> std::int32_t { // -1: a single sphere
            return el.owner[i];
        };
        auto leads = [&](std::size_t i) {
            const std::int32_t c = unit_of(i);
            return c < 0 || cl.elems[cl.elem_start[static_cast<std::size_t>(c)]] == i;
        };
        auto size_of = [&](std::size_t i) {
            const std::int32_t c = unit_of(i);
            if (c < 0)
                return 1u;
            const auto u = static_cast<std::size_t>(c);
            return cl.elem_start[u + 1] - cl.elem_start[u];
        };
        std::vector<std::uint32_t> count(ncell + 1, 0);
        for (std::size_t i = 0; i < n_old; ++i)
            if (kept(i) && leads(i))
                count[cells_old[i] + 1] += size_of(i);
        for (std::size_t c = 0; c < ncell; ++c)
            count[c + 1] += count[c];
        new_to_old.resize(count[ncell]);
        for (std::size_t i = 0; i < n_old; ++i) {
            if (!kept(i) || !leads(i))
                continue;
            std::uint32_t& at = count[cells_old[i]];
            const std::int32_t c = unit_of(i);
            if (c < 0) {
                new_to_old[at++] = static_cast<std::uint32_t>(i);
                continue;
            }
            const auto u = static_cast<std::size_t>(c);
            for (std::uint32_t k = cl.elem_start[u]; k < cl.elem_start[u + 1]; ++k)
                new_to_old[at++] = cl.elems[k];
        }
    } else {
        for (std::size_t i = 0; i < n_old; ++i)
            if (kept(i))
                new_to_old.push_back(static_cast<std::uint32_t>(i));
    }
    return new_to_old;
}

// Elements, clumps and the body table follow new_to_old (slot k takes old slot new_to_old[k]).
void Simulation::Impl::reorder_elements(const std::vector<std::uint32_t>& new_to_old, bool resort) {
    const std::size_t n_old = el.size();
    bool identity = new_to_old.size() == n_old;
    for (std::size_t k = 0; identity && k < new_to_old.size(); ++k)
        identity = new_to_old[k] == k;
    if (!identity) {
        std::vector<std::uint32_t> old_to_new(n_old, detail::kNone);
        for (std::size_t k = 0; k < new_to_old.size(); ++k)
            old_to_new[new_to_old[k]] = static_cast<std::uint32_t>(k);
        el.permute(new_to_old);
        const std::size_t n_new = new_to_old.size();
        // clumps: drop removed ones, remap component slots and owners; after a re-sort the
        // clumps follow their components' order, so the integration walks both in sequence
        std::vector<std::uint32_t> clump_old_to_new;
        if (resort) {
            std::vector<std::uint32_t> clump_new_to_old;
            clump_new_to_old.reserve(cl.size());
            for (std::size_t k = 0; k < n_new; ++k)
                if (el.owner[k] >= 0 && el.component[k] == 0)
                    clump_new_to_old.push_back(static_cast<std::uint32_t>(el.owner[k]));
            clump_old_to_new = cl.reorder(clump_new_to_old);
        } else {
            std::vector<std::uint8_t> keep_clump(cl.size(), 0);
            for (std::uint32_t c = 0; c < cl.size(); ++c)
                keep_clump[c] = bodies[cl.body_id[c]].kind != BodyKind::none;
            clump_old_to_new = cl.compact(keep_clump);
        }
        for (auto& e : cl.elems)
            e = old_to_new[e];
        for (std::size_t e = 0; e < el.size(); ++e)
            if (el.owner[e] >= 0)
                el.owner[e] = static_cast<std::int32_t>(
                    clump_old_to_new[static_cast<std::size_t>(el.owner[e])]);
        for (auto& bs : bodies) {
            if (bs.kind == BodyKind::single)
                bs.slot = old_to_new[bs.slot];
            else if (bs.kind == BodyKind::clump)
                bs.slot = clump_old_to_new[bs.slot];
        }
    }
}

// Each element's cell and the elements by cell (CSR).
void Simulation::Impl::bin_elements() {
    const std::size_t ncell = grid.cell_count();
    auto cell_of = [&](double px, double py, double pz) { return grid.cell_of(px, py, pz); };
    const std::size_t n = el.size();
    grid.elem_cell.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        grid.elem_cell[i] = cell_of(el.x[i], el.y[i], el.z[i]);
    grid.cell_start.assign(ncell + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
        ++grid.cell_start[grid.elem_cell[i] + 1];
    for (std::size_t c = 0; c < ncell; ++c)
        grid.cell_start[c + 1] += grid.cell_start[c];
    grid.cell_order.resize(n);
    {
        std::vector<std::uint32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            grid.cell_order[fill[grid.elem_cell[i]]++] = static_cast<std::uint32_t>(i);
    }
}

// FastSkin: a sphere faster than the reference speed gets a half skin in proportion to its speed
// (config.hpp). Its expected time to use it up is then the reference sphere's, so the scene's
// slower bulk, not its fastest sphere, sets the rebuild rate.
void Simulation::Impl::assign_skins() {
    const std::size_t n = el.size();
    const double hs = 0.5 * config.skin_m;
    const FastSkin& fs = config.fast_skin;
    auto& speed = nbrs.scratch.speed;
    auto& sorted = nbrs.scratch.speed_sorted;
    speed.resize(n);
    double vmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double v2 = el.vx[i] * el.vx[i] + el.vy[i] * el.vy[i] + el.vz[i] * el.vz[i];
        // a non-finite state trips its own guard; it must not disorder the quantile
        speed[i] = std::isfinite(v2) ? std::sqrt(v2) : 0.0;
        vmax = std::max(vmax, speed[i]);
    }
    double vref = 0.0;
    if (n > 0) {
        sorted = speed;
        const auto k =
            static_cast<std::size_t>(std::ceil(fs.speed_quantile * static_cast<double>(n)) - 1.0);
        const auto kth = sorted.begin() + static_cast<std::ptrdiff_t>(std::min(k, n - 1));
        std::nth_element(sorted.begin(), kth, sorted.end());
        vref = std::max(*kth, vmax / fs.max_ratio);
    }
    for (std::size_t i = 0; i < n; ++i) {
        const double ratio = vref > 0.0 ? std::min(speed[i] / vref, fs.max_ratio) : 1.0;
        if (ratio > 1.0) {
            el.half_skin[i] = hs * ratio;
            // a few ulps heavier, so the rounding of the skin test never lets the sphere pass
            // its half skin
            el.skin_w2[i] = (1.0 + 8.0 * std::numeric_limits<double>::epsilon()) / (ratio * ratio);
        } else {
            el.half_skin[i] = hs;
            el.skin_w2[i] = 1.0;
        }
    }
    note_fast_skins();
}

void Simulation::Impl::note_fast_skins() {
    const double hs = 0.5 * config.skin_m;
    nbrs.any_fast = false;
    nbrs.half_skin_max = hs;
    for (std::size_t i = 0; i < el.half_skin.size(); ++i) {
        nbrs.any_fast |= el.half_skin[i] > hs;
        nbrs.half_skin_max = std::max(nbrs.half_skin_max, el.half_skin[i]);
    }
}

// The pairs of a sphere with a FastSkin: every sphere within the sum of the radii and the half
// skins, from every cell that the largest such distance reaches (the 27-cell stencil assumes one
// skin). A fast partner earlier in the order has the pair in its own row.
void Simulation::Impl::search_fast_row(std::uint32_t i, std::vector<std::uint32_t>& out) const {
    const double* __restrict X = el.x.data();
    const double* __restrict Y = el.y.data();
    const double* __restrict Z = el.z.data();
    const double* __restrict R = el.radius.data();
    const double* __restrict H = el.half_skin.data();
    const double* __restrict W2 = el.skin_w2.data();
    const std::int32_t* __restrict O = el.owner.data();
    const double xi = X[i], yi = Y[i], zi = Z[i], ri = R[i] + H[i];
    const std::int32_t oi = O[i];
    const double reach = ri + grid.r_max + nbrs.half_skin_max;
    auto range = [&](double p, double o, double inv, int cells, int& lo, int& hi) {
        lo = std::clamp(static_cast<int>(std::floor((p - reach - o) * inv)), 0, cells - 1);
        hi = std::clamp(static_cast<int>(std::floor((p + reach - o) * inv)), 0, cells - 1);
    };
    int x0, x1, y0, y1, z0, z1;
    range(xi, grid.origin.x(), grid.inv_cell.x(), grid.nx, x0, x1);
    range(yi, grid.origin.y(), grid.inv_cell.y(), grid.ny, y0, y1);
    range(zi, grid.origin.z(), grid.inv_cell.z(), grid.nz, z0, z1);
    for (int cz = z0; cz <= z1; ++cz)
        for (int cy = y0; cy <= y1; ++cy)
            for (int cx = x0; cx <= x1; ++cx) {
                const std::size_t c = (static_cast<std::size_t>(cz) * grid.ny + cy) * grid.nx + cx;
                for (std::uint32_t k = grid.cell_start[c]; k < grid.cell_start[c + 1]; ++k) {
                    const std::uint32_t j = grid.cell_order[k];
                    if (j == i || (W2[j] < 1.0 && j < i) || (oi >= 0 && oi == O[j]))
                        continue;
                    const double dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
                    const double cut = ri + R[j] + H[j];
                    if (dx * dx + dy * dy + dz * dz < cut * cut)
                        out.push_back(j);
                }
            }
}

// The pairs of rows [i0, i1): same cell with j > i, plus the 13 forward cells. Each part of the
// rows is searched on its own (in parallel in the step loop) and the parts are joined in row
// order, so the list is the same at any thread count. With FastSkin a fast sphere's pairs are in
// its own row (search_fast_row) and the other rows skip it.
void Simulation::Impl::rebuild_search(std::uint32_t part, std::uint32_t parts) {
    static constexpr int kStencil[13][3] = {
        {1, 0, 0},  {-1, 1, 0}, {0, 1, 0}, {1, 1, 0},  {-1, -1, 1}, {0, -1, 1}, {1, -1, 1},
        {-1, 0, 1}, {0, 0, 1},  {1, 0, 1}, {-1, 1, 1}, {0, 1, 1},   {1, 1, 1}};
    auto& rs = nbrs.scratch;
    const std::size_t n = el.size();
    const auto i0 = static_cast<std::uint32_t>(n * part / parts);
    const auto i1 = static_cast<std::uint32_t>(n * (part + 1) / parts);
    std::vector<std::uint32_t>& out = rs.parts[part];
    out.clear();
    const double skin = config.skin_m;
    const double* __restrict X = el.x.data();
    const double* __restrict Y = el.y.data();
    const double* __restrict Z = el.z.data();
    const double* __restrict R = el.radius.data();
    const std::int32_t* __restrict O = el.owner.data();
    const double* __restrict W2 = el.skin_w2.data();
    const std::uint32_t* __restrict order = grid.cell_order.data();
    const auto unx = static_cast<std::uint32_t>(grid.nx), uny = static_cast<std::uint32_t>(grid.ny);
    const bool fast = nbrs.any_fast;
    for (std::uint32_t i = i0; i < i1; ++i) {
        nbrs.row_start[i] = static_cast<std::uint32_t>(out.size()); // local until rebuild_place
        if (fast && W2[i] < 1.0) {
            search_fast_row(i, out);
            continue;
        }
        const double xi = X[i], yi = Y[i], zi = Z[i], ri = R[i] + skin;
        const std::int32_t oi = O[i];
        const std::uint32_t c = grid.elem_cell[i];
        const int cx = static_cast<int>(c % unx);
        const int cy = static_cast<int>((c / unx) % uny);
        const int cz = static_cast<int>(c / (unx * uny));
        auto test = [&](std::uint32_t j) {
            const double dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
            const double cut = ri + R[j];
            if (dx * dx + dy * dy + dz * dz < cut * cut && (oi < 0 || oi != O[j]) &&
                !(fast && W2[j] < 1.0))
                out.push_back(j);
        };
        for (std::uint32_t k = grid.cell_start[c]; k < grid.cell_start[c + 1]; ++k) {
            const std::uint32_t j = order[k];
            if (j > i)
                test(j);
        }
        for (const auto& st : kStencil) {
            const int x2 = cx + st[0], y2 = cy + st[1], z2 = cz + st[2];
            if (x2 < 0 || x2 >= grid.nx || y2 < 0 || y2 >= grid.ny || z2 >= grid.nz)
                continue;
            const std::size_t c2 = (static_cast<std::size_t>(z2) * grid.ny + y2) * grid.nx + x2;
            for (std::uint32_t k = grid.cell_start[c2]; k < grid.cell_start[c2 + 1]; ++k)
                test(order[k]);
        }
    }
}

// Offsets of the parts in the joined list (one thread; the parts are searched).
void Simulation::Impl::rebuild_merge(std::uint32_t parts) {
    auto& rs = nbrs.scratch;
    rs.part_base.assign(parts + 1, 0);
    for (std::uint32_t t = 0; t < parts; ++t)
        rs.part_base[t + 1] = rs.part_base[t] + static_cast<std::uint32_t>(rs.parts[t].size());
    const std::size_t total = rs.part_base[parts];
    nbrs.row_start[el.size()] = static_cast<std::uint32_t>(total);
    nbrs.nbr.resize(total);
    nbrs.nbr_i.resize(total);
    nbrs.hist.resize(total * static_cast<std::size_t>(history_stride));
}

// Part `part` of the joined list: its entries, their rows, and the history each pair carries over
// from the last list (looked up by the pair's uids).
void Simulation::Impl::rebuild_place(std::uint32_t part, std::uint32_t parts) {
    auto& rs = nbrs.scratch;
    const std::size_t n = el.size();
    const auto hsz = static_cast<std::size_t>(history_stride);
    const auto i0 = static_cast<std::uint32_t>(n * part / parts);
    const auto i1 = static_cast<std::uint32_t>(n * (part + 1) / parts);
    const std::uint32_t base = rs.part_base[part];
    const std::vector<std::uint32_t>& src = rs.parts[part];
    std::copy(src.begin(), src.end(), nbrs.nbr.begin() + base);
    for (std::uint32_t i = i0; i < i1; ++i)
        nbrs.row_start[i] += base;
    for (std::uint32_t i = i0; i < i1; ++i) {
        const std::uint32_t k1 = i + 1 < i1 ? nbrs.row_start[i + 1] : rs.part_base[part + 1];
        for (std::uint32_t k = nbrs.row_start[i]; k < k1; ++k)
            nbrs.nbr_i[k] = i;
    }
    const std::uint32_t kb = base, ke = rs.part_base[part + 1];
    std::fill(nbrs.hist.begin() + static_cast<std::ptrdiff_t>(kb * hsz),
              nbrs.hist.begin() + static_cast<std::ptrdiff_t>(ke * hsz), 0.0);
    const auto& sorted_keys = rs.sorted_keys;
    if (sorted_keys.empty())
        return;
    for (std::uint32_t k = kb; k < ke; ++k) {
        const std::uint32_t ui = el.uid[nbrs.nbr_i[k]], uj = el.uid[nbrs.nbr[k]];
        const std::uint64_t key =
            (static_cast<std::uint64_t>(std::min(ui, uj)) << 32) | std::max(ui, uj);
        const auto it = std::lower_bound(sorted_keys.begin(), sorted_keys.end(), key);
        if (it == sorted_keys.end() || *it != key)
            continue;
        const std::size_t from = rs.old_order[static_cast<std::size_t>(it - sorted_keys.begin())];
        const double sign = ui < uj ? 1.0 : -1.0;
        for (std::size_t q = 0; q < hsz; ++q)
            nbrs.hist[k * hsz + q] = sign * rs.old_h[from * hsz + q];
    }
}

// Mesh walls' triangle bins, rebuilt when the largest reach (radius plus skin) outgrew them. A
// fast sphere's wall reach (its radius plus twice its half skin) can pass the bins' margin: it
// looks its triangles up in bins built once for the largest FastSkin allowed.
Result<void> Simulation::Impl::ensure_wall_bins() {
    const double skin = config.skin_m;
    const double max_r = grid.r_max;
    const double fast_margin = max_r + config.fast_skin.max_ratio * skin;
    for (auto& w : walls) {
        if (w.kind != detail::WallKind::mesh)
            continue;
        if (w.bins_margin < max_r + skin) {
            auto b = geometry::MeshBins::build(w.mesh, max_r + skin);
            if (!b)
                return b.take_error();
            w.bins = std::move(*b);
            w.bins_margin = max_r + skin;
        }
        if (nbrs.any_fast && w.bins_fast_margin < fast_margin) {
            auto b = geometry::MeshBins::build(w.mesh, fast_margin);
            if (!b)
                return b.take_error();
            w.bins_fast = std::move(*b);
            w.bins_fast_margin = fast_margin;
        }
    }
    return {};
}

// The contact slots wall `wall` needs for a sphere of reach rr at xb (the wall's t = 0 frame):
// one for a plane, three for a cylinder, one per mesh triangle within reach (appended to
// wc_tris; each contact has one owner triangle, so a sphere in a many-faceted pocket keeps all
// its contacts).
std::uint32_t Simulation::Impl::wall_slot_count(const detail::Wall& wall, const Vec3& xb, double rr,
                                                std::vector<geometry::SurfaceContact>& scratch) {
    switch (wall.kind) {
    case detail::WallKind::plane:
        return wall.plane.signed_distance(xb) < rr ? 1 : 0;
    case detail::WallKind::cylinder:
        scratch.clear();
        return wall.cylinder.contacts(xb, rr, scratch) > 0 ? 3 : 0;
    case detail::WallKind::mesh: {
        const auto tri_begin = wcon.wc_tris.size();
        const auto& bins = rr > wall.bins_margin ? wall.bins_fast : wall.bins;
        for (std::uint32_t t : bins.candidates(xb)) {
            const auto cp = geometry::closest_point_on_triangle(
                xb, wall.mesh.corner(t, 0), wall.mesh.corner(t, 1), wall.mesh.corner(t, 2));
            if ((cp.point - xb).squaredNorm() < rr * rr)
                wcon.wc_tris.push_back(t);
        }
        return static_cast<std::uint32_t>(wcon.wc_tris.size() - tri_begin);
    }
    }
    return 0;
}

// Every element's candidate walls (and triangles) and its contact slots, emptied.
void Simulation::Impl::list_wall_candidates() {
    const std::size_t n = el.size();
    const auto hsz = static_cast<std::size_t>(history_stride);
    wcon.wc_start.assign(n + 1, 0);
    wcon.wc_wall.clear();
    wcon.wc_tri_start.clear();
    wcon.wc_tris.clear();
    wcon.ws_start.assign(n + 1, 0);
    wcon.wall_elems.clear();
    std::vector<geometry::SurfaceContact> scratch;
    std::uint32_t slots = 0;
    for (std::size_t i = 0; i < n; ++i) {
        wcon.wc_start[i] = static_cast<std::uint32_t>(wcon.wc_wall.size());
        wcon.ws_start[i] = slots;
        const Vec3 xw(el.x[i], el.y[i], el.z[i]);
        // 2 (skin / 2) is skin exactly, so without FastSkin this is radius + skin as before
        const double rr = el.radius[i] + 2.0 * el.half_skin[i];
        for (std::uint32_t w = 0; w < walls.size(); ++w) {
            const auto& wall = walls[w];
            const Vec3 xb = wall.moving ? wall.pose.apply_inverse(xw) : xw;
            const auto tri_begin = static_cast<std::uint32_t>(wcon.wc_tris.size());
            const std::uint32_t cap = wall_slot_count(wall, xb, rr, scratch);
            if (cap == 0)
                continue;
            wcon.wc_wall.push_back(w);
            wcon.wc_tri_start.push_back(tri_begin);
            slots += cap;
        }
        if (wcon.wc_wall.size() > wcon.wc_start[i])
            wcon.wall_elems.push_back(static_cast<std::uint32_t>(i));
    }
    wcon.wc_start[n] = static_cast<std::uint32_t>(wcon.wc_wall.size());
    wcon.wc_tri_start.push_back(static_cast<std::uint32_t>(wcon.wc_tris.size()));
    wcon.ws_start[n] = slots;
    wcon.ws_key.assign(slots, kEmptyKey);
    wcon.ws_stamp.assign(slots, 0);
    wcon.ws_patch.assign(slots, 0);
    wcon.ws_hist.assign(static_cast<std::size_t>(slots) * hsz, 0.0);
    wcon.ws_delta.assign(slots, 0.0);
}

// The wall contacts kept by rebuild_begin go back into the slots of their element, where the
// wall is still a candidate (in the old order, as many as the element has slots).
void Simulation::Impl::restore_wall_histories() {
    using OldWall = detail::RebuildScratch::OldWall;
    const std::vector<OldWall>& old_walls = nbrs.scratch.old_walls;
    const std::vector<double>& old_wall_h = nbrs.scratch.old_wall_h;
    if (old_walls.empty())
        return;
    const std::size_t n = el.size();
    const auto hsz = static_cast<std::size_t>(history_stride);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t u = el.uid[i];
        auto it = std::lower_bound(old_walls.begin(), old_walls.end(), u,
                                   [](const OldWall& a, std::uint32_t v) { return a.uid < v; });
        std::uint32_t s = wcon.ws_start[i];
        for (; it != old_walls.end() && it->uid == u && s < wcon.ws_start[i + 1]; ++it) {
            const auto wall = static_cast<std::uint32_t>(it->key >> 40);
            bool candidate = false;
            for (std::uint32_t k = wcon.wc_start[i]; k < wcon.wc_start[i + 1]; ++k)
                candidate |= wcon.wc_wall[k] == wall;
            if (!candidate)
                continue;
            wcon.ws_key[s] = it->key;
            wcon.ws_patch[s] = it->patch;
            const std::size_t src = static_cast<std::size_t>(it - old_walls.begin());
            for (std::size_t q = 0; q < hsz; ++q)
                wcon.ws_hist[s * hsz + q] = old_wall_h[src * hsz + q];
            ++s;
        }
    }
}

// The skin test's reference state: positions and wall poses at this rebuild.
void Simulation::Impl::set_skin_reference() {
    const std::size_t n = el.size();
    for (std::size_t i = 0; i < n; ++i) {
        el.x0[i] = el.x[i];
        el.y0[i] = el.y[i];
        el.z0[i] = el.z[i];
    }
    for (auto& w : walls) {
        w.pose_at_rebuild = w.pose;
        w.displacement_since_rebuild = 0.0;
    }
}

// Wall candidates, contact slots and their history, the skin test's reference state and the
// threads' work ranges (one thread).
Result<void> Simulation::Impl::rebuild_end() {
    if (auto r = ensure_wall_bins(); !r)
        return r;
    list_wall_candidates();
    restore_wall_histories();
    set_skin_reference();
    const std::size_t n = el.size();
    for (auto& b : work.bufs)
        if (b.fx.size() != n)
            for (auto* v : {&b.fx, &b.fy, &b.fz, &b.tx, &b.ty, &b.tz, &b.pk})
                v->assign(n, 0.0);
    compute_ranges();
    need_rebuild = false;
    ++timings.rebuilds;
    timings.neighbour_s += seconds_since(nbrs.scratch.t_neighbour);
    return {};
}

} // namespace sowsim::dem
