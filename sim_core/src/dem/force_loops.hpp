// The force loops, written once and instantiated per rolling model (one dispatch per run).
// Each thread writes into its own force buffer; no atomics.
#pragma once

#include "hertz_mindlin.hpp"

#include <Eigen/Core>
#include "simulation_impl.hpp"
#include "sowsim/geometry/mesh_contact.hpp"

#include <algorithm>
#include <span>

namespace sowsim::dem::detail {

using V3 = Eigen::Vector3d;

inline constexpr std::uint64_t kEmptyWallKey = ~0ull;

inline D3 d3(const Eigen::Vector3d& v) {
    return {v.x(), v.y(), v.z()};
}

// Where a thread's contact forces go. With one thread they are summed straight into the element
// arrays (zeroed by the first half kick), so the step needs no reduction pass: the sums are the
// same additions in the same order, starting from +0 as the buffers do.
struct ForceSink {
    double *fx, *fy, *fz, *tx, *ty, *tz, *pk;
};
inline ForceSink force_sink(Simulation::Impl& im, int tid) {
    if (im.work.nthreads == 1) {
        Elements& e = im.el;
        return {e.fx.data(), e.fy.data(), e.fz.data(),     e.tx.data(),
                e.ty.data(), e.tz.data(), e.peak_f2.data()};
    }
    ThreadBuffers& b = im.work.bufs[static_cast<std::size_t>(tid)];
    return {b.fx.data(), b.fy.data(), b.fz.data(), b.tx.data(),
            b.ty.data(), b.tz.data(), b.pk.data()};
}

// The element arrays the pair loop reads (and the history it updates), for its stages.
struct PairArrays {
    const double* __restrict x;
    const double* __restrict y;
    const double* __restrict z;
    const double* __restrict vx;
    const double* __restrict vy;
    const double* __restrict vz;
    const double* __restrict wx;
    const double* __restrict wy;
    const double* __restrict wz;
    const double* __restrict r;
    const double* __restrict m;
    const std::uint32_t* __restrict mat;
    const std::uint32_t* __restrict nbr;
    const std::uint32_t* __restrict ni;
    double* __restrict hist;
};
inline PairArrays pair_arrays(Simulation::Impl& im) {
    const Elements& el = im.el;
    return {el.x.data(),        el.y.data(),          el.z.data(),        el.vx.data(),
            el.vy.data(),       el.vz.data(),         el.wx.data(),       el.wy.data(),
            el.wz.data(),       el.radius.data(),     el.mass.data(),     el.material.data(),
            im.nbrs.nbr.data(), im.nbrs.nbr_i.data(), im.nbrs.hist.data()};
}

// Stage 1: the block's neighbour entries [kb, ke) tested for contact; the touching ones are
// compacted into blk_k with their history (component-major), the others' history is cleared.
// Returns how many touch.
template <std::size_t H>
inline std::size_t compact_touching(const PairArrays& a, ThreadBuffers& b, std::uint32_t kb,
                                    std::uint32_t ke) {
    constexpr std::size_t kBlock = ThreadBuffers::kBlock;
    std::uint32_t* __restrict ck = b.blk_k.data();
    double* __restrict th = b.blk_hist.data();
    std::size_t nc = 0;
    for (std::uint32_t k = kb; k < ke; ++k) {
        const std::uint32_t i = a.ni[k], j = a.nbr[k];
        const double dx = a.x[i] - a.x[j], dy = a.y[i] - a.y[j], dz = a.z[i] - a.z[j];
        const double rs = a.r[i] + a.r[j];
        double* __restrict h = a.hist + static_cast<std::size_t>(k) * H;
        if (dx * dx + dy * dy + dz * dz < rs * rs) {
            for (std::size_t q = 0; q < H; ++q)
                th[q * kBlock + nc] = h[q];
            ck[nc++] = k;
        } else {
            for (std::size_t q = 0; q < H; ++q)
                h[q] = 0.0;
        }
    }
    return nc;
}

// The contact geometry and kinematics of the touching pair (i, j); returns the overlap ratio
// delta / min(r_i, r_j).
template <class Rolling>
__attribute__((always_inline)) inline double
pair_contact_in(const PairArrays& a, const Elements& el, const RuntimeContactOptions& opt,
                std::uint32_t i, std::uint32_t j, ContactIn& in) {
    const double dx = a.x[i] - a.x[j], dy = a.y[i] - a.y[j], dz = a.z[i] - a.z[j];
    const double ri = a.r[i], rj = a.r[j], mi = a.m[i], mj = a.m[j];
    const double rs = ri + rj;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv_r = 1.0 / r;
    in.n = {dx * inv_r, dy * inv_r, dz * inv_r};
    in.delta = rs - r;
    in.reff = ri * rj / rs;
    in.meff = mi * mj / (mi + mj);
    in.ci = ri - opt.lever_overlap_share * in.delta;
    in.cj = rj - opt.lever_overlap_share * in.delta;
    in.vrel = {a.vx[i] - a.vx[j], a.vy[i] - a.vy[j], a.vz[i] - a.vz[j]};
    in.wi = {a.wx[i], a.wy[i], a.wz[i]};
    in.wj = {a.wx[j], a.wy[j], a.wz[j]};
    if constexpr (Rolling::needs_com_lever) {
        const D3 pi{el.rx[i] - in.ci * in.n.x, el.ry[i] - in.ci * in.n.y,
                    el.rz[i] - in.ci * in.n.z};
        const D3 pj{el.rx[j] + in.cj * in.n.x, el.ry[j] + in.cj * in.n.y,
                    el.rz[j] + in.cj * in.n.z};
        in.li = std::sqrt(dot(pi, pi));
        in.lj = std::sqrt(dot(pj, pj));
    } else {
        in.li = in.lj = 0.0;
    }
    if constexpr (Rolling::needs_inertia) {
        // I + m r^2 about the contact point (solid sphere: 1.4 m r^2), combined in series.
        const double ia = 1.4 * mi * ri * ri, ib = 1.4 * mj * rj * rj;
        in.ir = ia * ib / (ia + ib);
    } else {
        in.ir = 0.0;
    }
    return in.delta / (ri < rj ? ri : rj);
}

// Stage 2: the nc touching contacts evaluated in a SIMD loop (one contact per lane, gathers from
// the SoA arrays) into blk_out (force, torque on i, torque on j) and blk_ratio; returns the
// largest overlap ratio.
template <class Rolling>
inline double evaluate_touching(Simulation::Impl& im, const PairArrays& arrays, ThreadBuffers& b,
                                std::size_t nc) {
    constexpr std::size_t kBlock = ThreadBuffers::kBlock;
    const PairArrays a = arrays; // a local copy: the lanes' gathers see loop-invariant bases
    const Elements& el = im.el;
    const PairParams* __restrict PP = im.pair_params.data();
    const std::uint32_t nmat = static_cast<std::uint32_t>(im.materials.size());
    const RuntimeContactOptions opt = im.rt;
    const double dt = im.config.dt_s;
    const std::uint32_t* __restrict ck = b.blk_k.data();
    double* __restrict o = b.blk_out.data(); // 9 x kBlock: f, t_i, t_j
    double* __restrict ofx = o, * __restrict ofy = o + kBlock, * __restrict ofz = o + 2 * kBlock;
    double* __restrict oix = o + 3 * kBlock, * __restrict oiy = o + 4 * kBlock, * __restrict oiz = o + 5 * kBlock;
    double* __restrict ojx = o + 6 * kBlock, * __restrict ojy = o + 7 * kBlock, * __restrict ojz = o + 8 * kBlock;
    double* __restrict ov = b.blk_ratio.data();
    double* __restrict th = b.blk_hist.data(); // H x kBlock, component-major
    // The contact body is a lambda so that its locals (ContactIn/ContactOut, passed by
    // reference to the model) are not locals of the simd loop: OpenMP lowering, before
    // inlining, turns each addressable local of a simd loop body into a per-lane array of
    // structs, whose strided member stores GCC 12 cannot vectorise ("not suitable for scatter
    // store"), and the loop stayed scalar.
    auto contact = [&](std::size_t c) __attribute__((always_inline))->double {
        const std::uint32_t k = ck[c];
        const std::uint32_t i = a.ni[k], j = a.nbr[k];
        ContactIn in;
        const double ratio = pair_contact_in<Rolling>(a, el, opt, i, j, in);
        ov[c] = ratio;
        ContactOut out;
        hertz_mindlin<Rolling, false, kBlock>(PP[a.mat[i] * nmat + a.mat[j]], opt, dt, in, th + c,
                                              out);
        D3 ti = copy3(out.torque_i), tj = copy3(out.torque_j);
        if constexpr (Rolling::active) {
            ti = ti + out.roll_i;
            tj = tj + out.roll_j;
        }
        ofx[c] = out.force_i.x;
        ofy[c] = out.force_i.y;
        ofz[c] = out.force_i.z;
        oix[c] = ti.x;
        oiy[c] = ti.y;
        oiz[c] = ti.z;
        ojx[c] = tj.x;
        ojy[c] = tj.y;
        ojz[c] = tj.z;
        return ratio;
    };
    double worst = 0.0;
#pragma omp simd reduction(max : worst)
    for (std::size_t c = 0; c < nc; ++c) {
        const double ratio = contact(c);
        worst = worst > ratio ? worst : ratio;
    }
    return worst;
}

// Stage 3: the block's results scattered to i and j in entry order (history back, forces and
// torques summed, peak force kept).
template <std::size_t H>
inline void scatter_touching(const PairArrays& a, ThreadBuffers& b, const ForceSink& sink,
                             std::size_t nc) {
    constexpr std::size_t kBlock = ThreadBuffers::kBlock;
    const std::uint32_t* __restrict ck = b.blk_k.data();
    const double* __restrict o = b.blk_out.data();
    const double* __restrict ofx = o, * __restrict ofy = o + kBlock, * __restrict ofz = o + 2 * kBlock;
    const double* __restrict oix = o + 3 * kBlock, * __restrict oiy = o + 4 * kBlock, * __restrict oiz = o + 5 * kBlock;
    const double* __restrict ojx = o + 6 * kBlock, * __restrict ojy = o + 7 * kBlock, * __restrict ojz = o + 8 * kBlock;
    const double* __restrict th = b.blk_hist.data();
    double* __restrict FX = sink.fx;
    double* __restrict FY = sink.fy;
    double* __restrict FZ = sink.fz;
    double* __restrict TX = sink.tx;
    double* __restrict TY = sink.ty;
    double* __restrict TZ = sink.tz;
    double* __restrict PK = sink.pk;
    for (std::size_t c = 0; c < nc; ++c) {
        const std::uint32_t k = ck[c];
        const std::uint32_t i = a.ni[k], j = a.nbr[k];
        double* __restrict h = a.hist + static_cast<std::size_t>(k) * H;
        for (std::size_t q = 0; q < H; ++q)
            h[q] = th[q * kBlock + c];
        FX[i] += ofx[c];
        FY[i] += ofy[c];
        FZ[i] += ofz[c];
        TX[i] += oix[c];
        TY[i] += oiy[c];
        TZ[i] += oiz[c];
        FX[j] -= ofx[c];
        FY[j] -= ofy[c];
        FZ[j] -= ofz[c];
        TX[j] += ojx[c];
        TY[j] += ojy[c];
        TZ[j] += ojz[c];
        const double f2 = ofx[c] * ofx[c] + ofy[c] * ofy[c] + ofz[c] * ofz[c];
        PK[i] = PK[i] > f2 ? PK[i] : f2;
        PK[j] = PK[j] > f2 ? PK[j] : f2;
    }
}

// The overlap guard: the block's worst pair, when it passes the limit and the thread's worst.
inline void note_worst_pair(const PairArrays& a, ThreadBuffers& b, std::size_t nc, double worst,
                            double ov_frac) {
    if (!(worst > ov_frac && worst > b.max_overlap_ratio))
        return;
    for (std::size_t c = 0; c < nc; ++c)
        if (b.blk_ratio[c] == worst) {
            b.max_overlap_ratio = worst;
            b.max_overlap_elem = a.ni[b.blk_k[c]];
            b.max_overlap_other = a.nbr[b.blk_k[c]];
            b.max_overlap_wall = kNone;
            break;
        }
}

// Particle-particle forces over this thread's rows, in blocks of ThreadBuffers::kBlock entries,
// through the three stages above: compact the touching entries, evaluate them, scatter.
template <class Rolling> inline void pair_forces(Simulation::Impl& im, int tid) {
    constexpr std::size_t H = 3 + Rolling::state_size;
    constexpr auto kBlock = static_cast<std::uint32_t>(ThreadBuffers::kBlock);
    ThreadBuffers& b = im.work.bufs[static_cast<std::size_t>(tid)];
    const PairArrays a = pair_arrays(im);
    const ForceSink sink = force_sink(im, tid);
    const bool guard = im.config.guards.enabled;
    const double ov_frac = im.config.guards.max_overlap_fraction;
    const std::uint32_t k_begin =
        im.nbrs.row_start[im.work.pair_range[static_cast<std::size_t>(tid)]];
    const std::uint32_t k_end =
        im.nbrs.row_start[im.work.pair_range[static_cast<std::size_t>(tid) + 1]];
    std::int64_t touching = 0;
    for (std::uint32_t kb = k_begin; kb < k_end; kb += kBlock) {
        const std::uint32_t ke = std::min<std::uint32_t>(kb + kBlock, k_end);
        const std::size_t nc = compact_touching<H>(a, b, kb, ke);
        touching += static_cast<std::int64_t>(nc);
        const double worst = evaluate_touching<Rolling>(im, a, b, nc);
        scatter_touching<H>(a, b, sink, nc);
        if (guard)
            note_worst_pair(a, b, nc, worst, ov_frac);
    }
    b.contacts += touching;
}

// Element i's contacts with its candidate walls, in world coordinates, into sc (their walls in
// sw).
inline void gather_wall_contacts(const Simulation::Impl& im, std::uint32_t i, const V3& xw,
                                 double r, std::vector<geometry::SurfaceContact>& sc,
                                 std::vector<std::uint32_t>& sw) {
    sc.clear();
    sw.clear();
    for (std::uint32_t k = im.wcon.wc_start[i]; k < im.wcon.wc_start[i + 1]; ++k) {
        const std::uint32_t w = im.wcon.wc_wall[k];
        const Wall& wall = im.walls[w];
        const V3 xb = wall.moving ? wall.pose.apply_inverse(xw) : xw;
        const std::size_t before = sc.size();
        switch (wall.kind) {
        case WallKind::plane:
            wall.plane.contacts(xb, r, sc);
            break;
        case WallKind::cylinder:
            wall.cylinder.contacts(xb, r, sc);
            break;
        case WallKind::mesh: {
            const std::uint32_t t0 = im.wcon.wc_tri_start[k], t1 = im.wcon.wc_tri_start[k + 1];
            geometry::sphere_mesh_contacts(
                wall.mesh, std::span<const std::uint32_t>(im.wcon.wc_tris.data() + t0, t1 - t0), xb,
                r, sc);
            break;
        }
        }
        for (std::size_t q = before; q < sc.size(); ++q) {
            sw.push_back(w);
            if (wall.moving) {
                sc[q].point = wall.pose.apply(sc[q].point);
                sc[q].normal = wall.rot * sc[q].normal;
            }
        }
    }
}

// A slot in [s0, s1) for a contact whose key has none: (mesh) a vanished key of the same flat
// patch hands its history over, else a free slot, else one not used this step (history
// cleared); kNone when every slot is taken.
template <std::size_t H>
inline std::uint32_t pick_wall_slot(Simulation::Impl& im, std::uint32_t s0, std::uint32_t s1,
                                    std::uint32_t stamp, std::uint32_t w,
                                    const geometry::SurfaceContact& c) {
    std::uint32_t pick = kNone;
    if (im.walls[w].kind == WallKind::mesh)
        for (std::uint32_t s = s0; s < s1; ++s)
            if (im.wcon.ws_stamp[s] != stamp && im.wcon.ws_key[s] != kEmptyWallKey &&
                (im.wcon.ws_key[s] >> 40) == w && im.wcon.ws_patch[s] == c.patch) {
                pick = s;
                break;
            }
    if (pick != kNone)
        return pick;
    for (std::uint32_t s = s0; s < s1; ++s)
        if (im.wcon.ws_key[s] == kEmptyWallKey) {
            pick = s;
            break;
        }
    if (pick == kNone)
        for (std::uint32_t s = s0; s < s1; ++s)
            if (im.wcon.ws_stamp[s] != stamp) {
                pick = s;
                break;
            }
    if (pick != kNone)
        for (std::size_t h = 0; h < H; ++h)
            im.wcon.ws_hist[pick * H + h] = 0.0;
    return pick;
}

// Match element i's contacts to its history slots (ss): exact key, then pick_wall_slot; slots
// left untouched are cleared. More contacts than slots (the rebuild sizes the slots by the
// candidate features, so this should not happen) is noted for the guard, which stops the run
// naming the body.
template <std::size_t H>
inline void match_wall_slots(Simulation::Impl& im, ThreadBuffers& b, std::uint32_t i,
                             std::uint32_t stamp) {
    const auto& sc = b.scratch;
    const auto& sw = b.scratch_wall;
    auto& ss = b.scratch_slot;
    const std::uint32_t s0 = im.wcon.ws_start[i], s1 = im.wcon.ws_start[i + 1];
    ss.assign(sc.size(), kNone);
    for (std::size_t q = 0; q < sc.size(); ++q) {
        const std::uint64_t key = (static_cast<std::uint64_t>(sw[q]) << 40) | sc[q].feature;
        for (std::uint32_t s = s0; s < s1; ++s)
            if (im.wcon.ws_key[s] == key) {
                ss[q] = s;
                im.wcon.ws_stamp[s] = stamp;
                break;
            }
    }
    for (std::size_t q = 0; q < sc.size(); ++q) {
        if (ss[q] != kNone)
            continue;
        const std::uint64_t key = (static_cast<std::uint64_t>(sw[q]) << 40) | sc[q].feature;
        const std::uint32_t pick = pick_wall_slot<H>(im, s0, s1, stamp, sw[q], sc[q]);
        if (pick == kNone) {
            if (b.slot_overflow_elem == kNone) {
                b.slot_overflow_elem = i;
                b.slot_overflow_count = static_cast<std::uint32_t>(sc.size());
            }
            continue;
        }
        im.wcon.ws_key[pick] = key;
        im.wcon.ws_patch[pick] = sc[q].patch;
        im.wcon.ws_stamp[pick] = stamp;
        ss[q] = pick;
    }
    for (std::uint32_t s = s0; s < s1; ++s)
        if (im.wcon.ws_stamp[s] != stamp && im.wcon.ws_key[s] != kEmptyWallKey) {
            im.wcon.ws_key[s] = kEmptyWallKey;
            im.wcon.ws_delta[s] = 0.0;
            for (std::size_t h = 0; h < H; ++h)
                im.wcon.ws_hist[s * H + h] = 0.0;
        }
}

// The sums of one element's wall contacts.
struct WallSums {
    V3 f = V3::Zero();
    V3 t = V3::Zero();
    double pk = 0.0;
};

// Contact q of element i (slot ss[q]): the model's force and torque into the element's sums, the
// reaction into the wall's load, the overlap guard.
template <class Rolling>
inline void wall_contact(Simulation::Impl& im, ThreadBuffers& b, std::uint32_t i, std::size_t q,
                         WallSums& sums) {
    constexpr std::size_t H = 3 + Rolling::state_size;
    const Elements& el = im.el;
    const RuntimeContactOptions& opt = im.rt;
    const double r = el.radius[i];
    const double mi = el.mass[i];
    const std::uint32_t w = b.scratch_wall[q];
    const Wall& wall = im.walls[w];
    const geometry::SurfaceContact& c = b.scratch[q];
    ContactIn in;
    in.n = d3(c.normal);
    in.delta = c.overlap_m;
    in.reff = r;
    in.meff = mi;
    in.ci = r - opt.lever_overlap_share * in.delta;
    in.cj = 0.0;
    V3 vwall = V3::Zero();
    if (wall.moving)
        vwall = wall.v_origin + wall.omega.cross(c.point);
    in.vrel = d3(V3(el.vx[i], el.vy[i], el.vz[i]) - vwall);
    in.wi = d3(V3(el.wx[i], el.wy[i], el.wz[i]));
    in.wj = d3(wall.omega);
    if constexpr (Rolling::needs_com_lever) {
        in.li =
            el.owner[i] >= 0 ? (V3(el.rx[i], el.ry[i], el.rz[i]) - in.ci * c.normal).norm() : in.ci;
    } else {
        in.li = 0.0;
    }
    in.lj = 0.0;
    in.ir = Rolling::needs_inertia ? 1.4 * mi * r * r : 0.0;
    if (im.config.guards.enabled && in.delta > im.config.guards.max_overlap_fraction * r) {
        const double ratio = in.delta / r;
        if (ratio > b.max_overlap_ratio) {
            b.max_overlap_ratio = ratio;
            b.max_overlap_elem = i;
            b.max_overlap_other = kNone;
            b.max_overlap_wall = w;
        }
    }
    const std::uint32_t s = b.scratch_slot[q];
    im.wcon.ws_delta[s] = in.delta;
    ContactOut out;
    hertz_mindlin<Rolling, true>(
        im.pair_params[el.material[i] * im.materials.size() + wall.material], opt, im.config.dt_s,
        in, &im.wcon.ws_hist[s * H], out);
    const V3 force(out.force_i.x, out.force_i.y, out.force_i.z);
    sums.f += force;
    sums.pk = std::max(sums.pk, force.squaredNorm());
    sums.t += V3(out.torque_i.x, out.torque_i.y, out.torque_i.z);
    WallAccum& acc = b.walls[w];
    const V3 lever = c.point - wall.reference_world;
    const V3 tw = lever.cross(-force);
    acc.f[0] -= force.x();
    acc.f[1] -= force.y();
    acc.f[2] -= force.z();
    acc.t[0] += tw.x();
    acc.t[1] += tw.y();
    acc.t[2] += tw.z();
    if constexpr (Rolling::active) {
        sums.t += V3(out.roll_i.x, out.roll_i.y, out.roll_i.z);
        acc.tr[0] -= out.roll_i.x;
        acc.tr[1] -= out.roll_i.y;
        acc.tr[2] -= out.roll_i.z;
    }
    acc.power += force.dot(vwall);
    acc.contacts += 1;
    b.contacts += 1;
}

// Particle-wall forces over this thread's elements with wall candidates: their contacts, matched
// to history slots, evaluated one by one and summed per element.
template <class Rolling>
inline void wall_forces(Simulation::Impl& im, int tid, std::uint32_t stamp) {
    constexpr std::size_t H = 3 + Rolling::state_size;
    ThreadBuffers& b = im.work.bufs[static_cast<std::size_t>(tid)];
    const Elements& el = im.el;
    const ForceSink sink = force_sink(im, tid);
    const std::uint32_t a0 = im.work.wall_range[static_cast<std::size_t>(tid)];
    const std::uint32_t a1 = im.work.wall_range[static_cast<std::size_t>(tid) + 1];
    for (std::uint32_t a = a0; a < a1; ++a) {
        const std::uint32_t i = im.wcon.wall_elems[a];
        gather_wall_contacts(im, i, V3(el.x[i], el.y[i], el.z[i]), el.radius[i], b.scratch,
                             b.scratch_wall);
        match_wall_slots<H>(im, b, i, stamp);
        WallSums sums;
        for (std::size_t q = 0; q < b.scratch.size(); ++q)
            if (b.scratch_slot[q] != kNone)
                wall_contact<Rolling>(im, b, i, q, sums);
        sink.fx[i] += sums.f.x();
        sink.fy[i] += sums.f.y();
        sink.fz[i] += sums.f.z();
        sink.tx[i] += sums.t.x();
        sink.ty[i] += sums.t.y();
        sink.tz[i] += sums.t.z();
        sink.pk[i] = std::max(sink.pk[i], sums.pk);
    }
}

} // namespace sowsim::dem::detail
