// The time-step loop: velocity Verlet (LIGGGHTS nve/sphere order) with one OpenMP parallel region
// per chunk of steps, static work split, per-thread force buffers reduced in thread order.
#include "force_loops.hpp"
#include "rolling_models.hpp"
#include "simulation_impl.hpp"
#include "wall_rocking_state.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace sowsim::dem {

namespace {
using Clock = std::chrono::steady_clock;
double secs(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// One exact sub-rotation of the free-rotor splitting about body axis a by time tau: the body-frame
// angular momentum pi rotates by -theta about e_a, the orientation by +theta (Dullweber,
// Leimkuhler & McLachlan 1997).
inline void rotor_substep(int a, double tau, const Vec3& inertia, Vec3& pi, Quat& q) {
    const double theta = tau * pi[a] / inertia[a];
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const double cs = std::cos(theta), sn = std::sin(theta);
    const double pb = pi[b], pc = pi[c];
    pi[b] = cs * pb + sn * pc;
    pi[c] = -sn * pb + cs * pc;
    const double hs = std::sin(0.5 * theta), hc = std::cos(0.5 * theta);
    Quat r(hc, 0.0, 0.0, 0.0);
    r.coeffs()[a] = hs; // coeffs() = (x, y, z, w)
    q = q * r;
}
} // namespace

// Sums the thread buffers of element i into el.f/el.t (and zeroes them); keeps the peak force.
static inline void reduce_element(Simulation::Impl& im, std::size_t i) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0, pk = im.el.peak_f2[i];
    for (auto& b : im.work.bufs) {
        pk = std::max(pk, b.pk[i]);
        b.pk[i] = 0;
        fx += b.fx[i];
        fy += b.fy[i];
        fz += b.fz[i];
        tx += b.tx[i];
        ty += b.ty[i];
        tz += b.tz[i];
        b.fx[i] = 0;
        b.fy[i] = 0;
        b.fz[i] = 0;
        b.tx[i] = 0;
        b.ty[i] = 0;
        b.tz[i] = 0;
    }
    im.el.fx[i] = fx;
    im.el.fy[i] = fy;
    im.el.fz[i] = fz;
    im.el.tx[i] = tx;
    im.el.ty[i] = ty;
    im.el.tz[i] = tz;
    im.el.peak_f2[i] = pk;
}

// Index of the first removal region holding p, or -1.
static inline int region_of(const std::vector<Box>& boxes, double x, double y, double z) {
    int hit = -1;
    for (std::size_t r = boxes.size(); r-- > 0;) {
        const Box& b = boxes[r];
        // int, not bool, operands: a branch-free test clang does not take for a mistyped &&.
        const int in = int(x >= b.min.x()) & int(x <= b.max.x()) & int(y >= b.min.y()) &
                       int(y <= b.max.y()) & int(z >= b.min.z()) & int(z <= b.max.z());
        hit = in ? static_cast<int>(r) : hit;
    }
    return hit;
}

static inline double e_peak(const detail::Elements& el, std::uint32_t e) {
    return el.peak_f2[e];
}

// Turns the bodies flagged in a removal region at the last reduction into removals, in thread
// order sorted by body id (the same events at any thread count).
void Simulation::Impl::apply_step_removals() {
    const std::size_t first = flow.pending_removed.size();
    for (auto& b : work.bufs) {
        for (const BodyRemoved& ev : b.removed) {
            BodySlot& bs = bodies[ev.id.value];
            if (bs.kind == BodyKind::none)
                continue;
            auto& st = flow.removals[ev.region.value].status;
            st.removed++;
            st.removed_mass_kg += ev.mass_kg;
            guards.inserted -= 0.5 * ev.mass_kg * ev.velocity_m_s.squaredNorm() -
                               ev.mass_kg * config.gravity_m_s2.dot(ev.position_m);
            bs.kind = BodyKind::none;
            --live_bodies;
            flow.pending_removed.push_back(ev);
            need_rebuild = true;
        }
        b.removed.clear();
    }
    std::sort(flow.pending_removed.begin() + static_cast<std::ptrdiff_t>(first),
              flow.pending_removed.end(), [](const BodyRemoved& a, const BodyRemoved& b) {
                  return a.time_s != b.time_s ? a.time_s < b.time_s : a.id < b.id;
              });
}

// Total force and torque about the centre of mass of clump c from its components.
static inline void gather_clump(Simulation::Impl& im, std::size_t c) {
    auto& el = im.el;
    auto& cl = im.cl;
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::uint32_t k = cl.elem_start[c]; k < cl.elem_start[c + 1]; ++k) {
        const std::uint32_t e = cl.elems[k];
        const Vec3 fe(el.fx[e], el.fy[e], el.fz[e]);
        f += fe;
        t += Vec3(el.tx[e], el.ty[e], el.tz[e]) + Vec3(el.rx[e], el.ry[e], el.rz[e]).cross(fe);
    }
    cl.fx[c] = f.x();
    cl.fy[c] = f.y();
    cl.fz[c] = f.z();
    cl.tx[c] = t.x();
    cl.ty[c] = t.y();
    cl.tz[c] = t.z();
}

// w = R I^-1 R^T L, with r the rotation matrix of the clump's current orientation.
static inline void clump_omega(Simulation::Impl& im, std::size_t c, const Eigen::Matrix3d& r) {
    auto& cl = im.cl;
    const Vec3 inertia(cl.inertia_x[c], cl.inertia_y[c], cl.inertia_z[c]);
    const Vec3 w = r * (r.transpose() * Vec3(cl.lx[c], cl.ly[c], cl.lz[c])).cwiseQuotient(inertia);
    cl.wx[c] = w.x();
    cl.wy[c] = w.y();
    cl.wz[c] = w.z();
}

// One axis of the first half kick and drift over [i0, i1) (Pass 0, 1, 2 = x, y, z): the squared
// displacement is summed in d2 (an L1-resident block), and pass 2 returns its largest value over
// the single spheres. One axis at a time keeps each loop's base pointers in registers (all three
// at once spilled them and reloaded them from the stack every iteration). Clump components are
// left to their clump (masked stores: another thread may be writing them). Direct: the forces are
// read, then zeroed for the force loops to sum into (one thread, no reduction pass).
template <bool Direct, bool Weighted, int Pass>
[[gnu::always_inline]] static inline double kick_drift_axis(
    double* __restrict X, double* __restrict V, double* __restrict W, double* __restrict F,
    double* __restrict T, const double* __restrict X0, const double* __restrict IM,
    const double* __restrict II, const std::int32_t* __restrict OW, const double* __restrict SW,
    double* __restrict d2, std::size_t i0, std::size_t i1, double dt, double h, double g) {
    double d2max = 0.0;
    // a size_t index: with a 32-bit one GCC cannot rule out wrap-around and gathers every load
#pragma omp simd reduction(max : d2max)
    for (std::size_t i = i0; i < i1; ++i) {
        const double v = V[i] + h * (F[i] * IM[i] + g);
        const double x = X[i] + dt * v;
        const double w = W[i] + h * T[i] * II[i];
        const double dx = x - X0[i];
        double s = dx * dx;
        if constexpr (Pass > 0)
            s = d2[i - i0] + s;
        if constexpr (Pass < 2)
            d2[i - i0] = s;
        if constexpr (Pass == 2 && Weighted)
            s *= SW[i];
        if (OW[i] < 0) {
            V[i] = v;
            X[i] = x;
            W[i] = w;
            if constexpr (Pass == 2)
                d2max = d2max < s ? s : d2max;
        }
        if constexpr (Direct) {
            F[i] = 0.0;
            T[i] = 0.0;
        }
    }
    return d2max;
}

// First half kick and drift of the single spheres in [i0, i1); returns the largest squared
// displacement since the last rebuild (summed x, y, z in that order, as before the split).
// Weighted (FastSkin): each displacement scaled by its sphere's skin weight, so the largest is
// measured in units of the common half skin.
template <bool Direct, bool Weighted>
static double kick_drift(detail::Elements& e, std::uint32_t i0, std::uint32_t i1, double dt,
                         double h, double gx, double gy, double gz) {
    constexpr std::size_t kB = 512;
    double d2[kB];
    double d2max = 0.0;
    const double* IM = e.inv_mass.data();
    const double* II = e.inv_inertia.data();
    const std::int32_t* OW = e.owner.data();
    const double* SW = e.skin_w2.data();
    for (std::size_t b = i0; b < i1; b += kB) {
        const std::size_t be = std::min<std::size_t>(b + kB, i1);
        kick_drift_axis<Direct, Weighted, 0>(e.x.data(), e.vx.data(), e.wx.data(), e.fx.data(),
                                             e.tx.data(), e.x0.data(), IM, II, OW, SW, d2, b, be,
                                             dt, h, gx);
        kick_drift_axis<Direct, Weighted, 1>(e.y.data(), e.vy.data(), e.wy.data(), e.fy.data(),
                                             e.ty.data(), e.y0.data(), IM, II, OW, SW, d2, b, be,
                                             dt, h, gy);
        const double m = kick_drift_axis<Direct, Weighted, 2>(e.z.data(), e.vz.data(), e.wz.data(),
                                                              e.fz.data(), e.tz.data(), e.z0.data(),
                                                              IM, II, OW, SW, d2, b, be, dt, h, gz);
        d2max = d2max < m ? m : d2max;
    }
    return d2max;
}

// One axis of the second half kick over [i0, i1); returns the sum of the single spheres' v, w
// and x on that axis (finite iff every value is: the non-finite screen, so the order of the sum
// does not matter). One axis at a time for the same reason as kick_drift_axis.
[[gnu::always_inline]] static inline double
second_kick_axis(const double* __restrict X, double* __restrict V, double* __restrict W,
                 const double* __restrict F, const double* __restrict T,
                 const double* __restrict IM, const double* __restrict II,
                 const std::int32_t* __restrict OW, std::size_t i0, std::size_t i1, double h,
                 double g) {
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (std::size_t i = i0; i < i1; ++i) {
        const double v = V[i] + h * (F[i] * IM[i] + g);
        const double w = W[i] + h * T[i] * II[i];
        if (OW[i] < 0) {
            V[i] = v;
            W[i] = w;
            sum += v + w + X[i];
        }
    }
    return sum;
}

// Second half kick of the single spheres in [i0, i1); returns the sum of their state.
static double second_kick(detail::Elements& e, std::uint32_t i0, std::uint32_t i1, double h,
                          double gx, double gy, double gz) {
    const double* IM = e.inv_mass.data();
    const double* II = e.inv_inertia.data();
    const std::int32_t* OW = e.owner.data();
    return second_kick_axis(e.x.data(), e.vx.data(), e.wx.data(), e.fx.data(), e.tx.data(), IM, II,
                            OW, i0, i1, h, gx) +
           second_kick_axis(e.y.data(), e.vy.data(), e.wy.data(), e.fy.data(), e.ty.data(), IM, II,
                            OW, i0, i1, h, gy) +
           second_kick_axis(e.z.data(), e.vz.data(), e.wz.data(), e.fz.data(), e.tz.data(), IM, II,
                            OW, i0, i1, h, gz);
}

// One axis of the second half kick of step n fused with the first half kick and drift of step
// n + 1 (velocity Verlet kicks twice with the same force between two force evaluations): one
// pass over the arrays instead of two, the same operations in the same order as second_kick_axis
// then kick_drift_axis. Returns the largest squared displacement (pass 2) and adds the kicked
// state of step n to sum (the non-finite screen).
template <bool Direct, bool Weighted, int Pass>
[[gnu::always_inline]] static inline double
kick_kick_drift_axis(double* __restrict X, double* __restrict V, double* __restrict W,
                     double* __restrict F, double* __restrict T, const double* __restrict X0,
                     const double* __restrict IM, const double* __restrict II,
                     const std::int32_t* __restrict OW, const double* __restrict SW,
                     double* __restrict d2, std::size_t i0, std::size_t i1, double dt, double h,
                     double g, double& sum_out) {
    double d2max = 0.0, sum = 0.0;
#pragma omp simd reduction(max : d2max) reduction(+ : sum)
    for (std::size_t i = i0; i < i1; ++i) {
        const double a = F[i] * IM[i] + g;
        const double v1 = V[i] + h * a;
        const double w1 = W[i] + h * T[i] * II[i];
        const double x1 = X[i];
        const double v = v1 + h * a;
        const double x = x1 + dt * v;
        const double w = w1 + h * T[i] * II[i];
        const double dx = x - X0[i];
        double s = dx * dx;
        if constexpr (Pass > 0)
            s = d2[i - i0] + s;
        if constexpr (Pass < 2)
            d2[i - i0] = s;
        if constexpr (Pass == 2 && Weighted)
            s *= SW[i];
        if (OW[i] < 0) {
            V[i] = v;
            X[i] = x;
            W[i] = w;
            sum += v1 + w1 + x1;
            if constexpr (Pass == 2)
                d2max = d2max < s ? s : d2max;
            // a clump component's force is still to be gathered: the clump's kick zeroes it
            if constexpr (Direct) {
                F[i] = 0.0;
                T[i] = 0.0;
            }
        }
    }
    sum_out += sum;
    return d2max;
}

// second_kick then kick_drift in one pass (kick_kick_drift_axis); returns the largest squared
// displacement after the drift, and the state sum of the kicked step in sum.
template <bool Direct, bool Weighted>
static double kick_kick_drift(detail::Elements& e, std::uint32_t i0, std::uint32_t i1, double dt,
                              double h, double gx, double gy, double gz, double& sum) {
    constexpr std::size_t kB = 512;
    double d2[kB];
    double d2max = 0.0;
    const double* IM = e.inv_mass.data();
    const double* II = e.inv_inertia.data();
    const std::int32_t* OW = e.owner.data();
    const double* SW = e.skin_w2.data();
    for (std::size_t b = i0; b < i1; b += kB) {
        const std::size_t be = std::min<std::size_t>(b + kB, i1);
        kick_kick_drift_axis<Direct, Weighted, 0>(e.x.data(), e.vx.data(), e.wx.data(), e.fx.data(),
                                                  e.tx.data(), e.x0.data(), IM, II, OW, SW, d2, b,
                                                  be, dt, h, gx, sum);
        kick_kick_drift_axis<Direct, Weighted, 1>(e.y.data(), e.vy.data(), e.wy.data(), e.fy.data(),
                                                  e.ty.data(), e.y0.data(), IM, II, OW, SW, d2, b,
                                                  be, dt, h, gy, sum);
        const double m = kick_kick_drift_axis<Direct, Weighted, 2>(
            e.z.data(), e.vz.data(), e.wz.data(), e.fz.data(), e.tz.data(), e.z0.data(), IM, II, OW,
            SW, d2, b, be, dt, h, gz, sum);
        d2max = d2max < m ? m : d2max;
    }
    return d2max;
}

// The four instances of a kick pass, chosen once per step.
template <bool Weighted>
static double first_pass(bool direct, detail::Elements& e, std::uint32_t i0, std::uint32_t i1,
                         double dt, double h, double gx, double gy, double gz) {
    return direct ? kick_drift<true, Weighted>(e, i0, i1, dt, h, gx, gy, gz)
                  : kick_drift<false, Weighted>(e, i0, i1, dt, h, gx, gy, gz);
}
template <bool Weighted>
static double fused_pass(bool direct, detail::Elements& e, std::uint32_t i0, std::uint32_t i1,
                         double dt, double h, double gx, double gy, double gz, double& sum) {
    return direct ? kick_kick_drift<true, Weighted>(e, i0, i1, dt, h, gx, gy, gz, sum)
                  : kick_kick_drift<false, Weighted>(e, i0, i1, dt, h, gx, gy, gz, sum);
}

detail::StepPlan Simulation::Impl::plan_chunk(std::int64_t nsteps) const {
    detail::StepPlan p;
    p.nsteps = nsteps;
    p.dt = config.dt_s;
    p.h = 0.5 * p.dt;
    p.gx = config.gravity_m_s2.x();
    p.gy = config.gravity_m_s2.y();
    p.gz = config.gravity_m_s2.z();
    p.skin = config.skin_m;
    p.guard = config.guards.enabled;
    p.ov_frac = config.guards.max_overlap_fraction;
    p.any_moving =
        std::any_of(walls.begin(), walls.end(), [](const detail::Wall& w) { return w.moving; });
    p.any_sprung = std::any_of(walls.begin(), walls.end(),
                               [](const detail::Wall& w) { return w.sprung || w.rocking; });
    for (const auto& r : flow.removals)
        p.region_boxes.push_back(r.config.region);
    p.any_region = !p.region_boxes.empty();
    p.direct = work.nthreads == 1; // forces summed into el.f* (detail::force_sink)
    p.region_union = Box{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
    for (const Box& b : p.region_boxes) {
        p.region_union.min = p.region_union.min.cwiseMin(b.min);
        p.region_union.max = p.region_union.max.cwiseMax(b.max);
    }
    return p;
}

// Phase A for this thread's single spheres: the first half kick and drift, or the part the last
// step's fused pass already did. Returns the largest weighted squared displacement.
double Simulation::Impl::first_half(const detail::StepPlan& p, detail::ThreadStep& ts) {
    const std::uint32_t i0 = work.elem_range[ts.ut], i1 = work.elem_range[ts.ut + 1];
    double d2max;
    if (ts.drifted) // the single spheres' part ran with the last step's second kick
        d2max = ts.d2max_drifted;
    else if (nbrs.any_fast) // read at every step: a rebuild may change it
        d2max = first_pass<true>(p.direct, el, i0, i1, p.dt, p.h, p.gx, p.gy, p.gz);
    else
        d2max = first_pass<false>(p.direct, el, i0, i1, p.dt, p.h, p.gx, p.gy, p.gz);
    ts.drifted = false;
    return first_half_clumps(p, ts.ut, d2max);
}

// Phase A for this thread's clumps: half kick of v and L, drift, the splitting rotor for the
// orientation, then the components placed; d2max grows by their displacements.
double Simulation::Impl::first_half_clumps(const detail::StepPlan& p, std::size_t ut,
                                           double d2max) {
    const double h = p.h, dt = p.dt;
    auto& e = el;
    auto& c = cl;
    for (std::uint32_t k = work.clump_range[ut]; k < work.clump_range[ut + 1]; ++k) {
        const double inv_m = 1.0 / c.mass[k];
        c.vx[k] += h * (c.fx[k] * inv_m + p.gx);
        c.vy[k] += h * (c.fy[k] * inv_m + p.gy);
        c.vz[k] += h * (c.fz[k] * inv_m + p.gz);
        c.lx[k] += h * c.tx[k];
        c.ly[k] += h * c.ty[k];
        c.lz[k] += h * c.tz[k];
        c.x[k] += dt * c.vx[k];
        c.y[k] += dt * c.vy[k];
        c.z[k] += dt * c.vz[k];
        Quat q(c.qw[k], c.qx[k], c.qy[k], c.qz[k]);
        const Vec3 inertia(c.inertia_x[k], c.inertia_y[k], c.inertia_z[k]);
        Vec3 pi = q.toRotationMatrix().transpose() * Vec3(c.lx[k], c.ly[k], c.lz[k]);
        rotor_substep(0, h, inertia, pi, q);
        rotor_substep(1, h, inertia, pi, q);
        rotor_substep(2, dt, inertia, pi, q);
        rotor_substep(1, h, inertia, pi, q);
        rotor_substep(0, h, inertia, pi, q);
        q.normalize();
        c.qw[k] = q.w();
        c.qx[k] = q.x();
        c.qy[k] = q.y();
        c.qz[k] = q.z();
        // one rotation matrix of the new orientation for w and the component offsets
        const Eigen::Matrix3d r = q.toRotationMatrix();
        clump_omega(*this, k, r);
        update_clump_components(k, r);
        for (std::uint32_t m = c.elem_start[k]; m < c.elem_start[k + 1]; ++m) {
            const std::uint32_t i = c.elems[m];
            const double dx = e.x[i] - e.x0[i], dy = e.y[i] - e.y0[i], dz = e.z[i] - e.z0[i];
            d2max = std::max(d2max, (dx * dx + dy * dy + dz * dz) * e.skin_w2[i]);
        }
    }
    return d2max;
}

// Whether this step rebuilds the neighbour list (same data, same answer on every thread); bad:
// some thread found a non-finite state at the last reduction.
bool Simulation::Impl::rebuild_due(const detail::StepPlan& p, bool& bad) const {
    bool removed = false;
    double dmax2 = 0.0;
    bad = false;
    for (const auto& b : work.bufs) {
        dmax2 = std::max(dmax2, b.max_disp2);
        bad |= b.bad_elem != detail::kNone;
        removed |= !b.removed.empty();
    }
    if (bad)
        return false;
    const double dmax = std::sqrt(dmax2);
    return need_rebuild || removed || 2.0 * dmax > p.skin ||
           (p.any_moving && dmax + max_wall_displacement() > p.skin);
}

// The rebuild inside the parallel region: the pair search and the history carry-over run on
// every thread (a part of the rows each, joined in row order); sorting, cells and walls on one.
// False when a stage tripped.
bool Simulation::Impl::rebuild_in_step(int tid) {
    const auto parts = static_cast<std::uint32_t>(work.nthreads);
#pragma omp barrier
    if (tid == 0) {
        apply_step_removals();
        auto r = rebuild_begin();
        if (!r)
            guards.trip = r.take_error();
    }
#pragma omp barrier
    if (guards.trip)
        return false;
    rebuild_search(static_cast<std::uint32_t>(tid), parts);
#pragma omp barrier
    if (tid == 0)
        rebuild_merge(parts);
#pragma omp barrier
    rebuild_place(static_cast<std::uint32_t>(tid), parts);
#pragma omp barrier
    if (tid == 0) {
        auto r = rebuild_end();
        if (!r)
            guards.trip = r.take_error();
    }
#pragma omp barrier
    return !guards.trip;
}

// Phase C on this thread: pair forces, then wall forces, timed on thread 0.
template <class Rolling>
void Simulation::Impl::forces_in_step(detail::ThreadStep& ts, std::int64_t step_now, double& t_pair,
                                      double& t_wall) {
    Clock::time_point tc;
    if (ts.tid == 0)
        tc = Clock::now();
    detail::ThreadBuffers& tb = work.bufs[ts.ut];
    tb.max_overlap_ratio = 0.0;
    tb.max_overlap_elem = detail::kNone;
    tb.max_overlap_other = detail::kNone;
    tb.max_overlap_wall = detail::kNone;
    detail::pair_forces<Rolling>(*this, ts.tid);
    Clock::time_point tw;
    if (ts.tid == 0) {
        tw = Clock::now();
        t_pair += secs(tc, tw);
    }
    detail::wall_forces<Rolling>(*this, ts.tid, static_cast<std::uint32_t>(step_now + 1));
    if (ts.tid == 0)
        t_wall += secs(tw, Clock::now());
}

// A wall contact slot overflow seen by any thread; thread 0 records the trip. True: stop.
bool Simulation::Impl::slot_overflow_tripped(int tid, std::int64_t step_now) {
    std::uint32_t over = detail::kNone, count = 0;
    for (const auto& b : work.bufs)
        if (b.slot_overflow_elem != detail::kNone && over == detail::kNone) {
            over = b.slot_overflow_elem;
            count = b.slot_overflow_count;
        }
    if (over == detail::kNone)
        return false;
    if (tid == 0) {
        const std::uint32_t slots = wcon.ws_start[over + 1] - wcon.ws_start[over];
        guards.last_trip = {GuardKind::wall_slots,
                            step_now + 1,
                            BodyId{el.body_id[over]},
                            BodyId{},
                            WallIdx{},
                            static_cast<double>(count),
                            static_cast<double>(slots)};
        guards.trip = Error{ErrorCode::simulation_diverged,
                            "step " + std::to_string(step_now + 1) + ": body " +
                                std::to_string(el.body_id[over]) + " has " + std::to_string(count) +
                                " simultaneous wall contacts but only " + std::to_string(slots) +
                                " contact slots",
                            {}};
    }
    return true;
}

// The overlap guard over every thread's largest overlap; thread 0 records the trip. True: stop.
bool Simulation::Impl::overlap_tripped(const detail::StepPlan& p, int tid, std::int64_t step_now) {
    double worst = 0.0;
    std::uint32_t worst_e = detail::kNone, worst_o = detail::kNone, worst_w = detail::kNone;
    for (const auto& b : work.bufs)
        if (b.max_overlap_ratio > worst) {
            worst = b.max_overlap_ratio;
            worst_e = b.max_overlap_elem;
            worst_o = b.max_overlap_other;
            worst_w = b.max_overlap_wall;
        }
    if (worst <= p.ov_frac)
        return false;
    if (tid == 0) {
        guards.last_trip = {GuardKind::overlap,
                            step_now + 1,
                            BodyId{el.body_id[worst_e]},
                            worst_o != detail::kNone ? BodyId{el.body_id[worst_o]} : BodyId{},
                            worst_w != detail::kNone ? WallIdx{worst_w} : WallIdx{},
                            worst,
                            p.ov_frac};
        guards.trip =
            Error{ErrorCode::simulation_diverged,
                  "step " + std::to_string(step_now + 1) +
                      " (t = " + fmt(static_cast<double>(step_now + 1) * p.dt) +
                      " s): overlap of body " + std::to_string(el.body_id[worst_e]) + " reached " +
                      fmt(worst) + " of its radius (guard limit " + fmt(p.ov_frac) +
                      "); the time step is too large or the contact too soft for the speeds",
                  {}};
    }
    return true;
}

// Phase D for this thread's single spheres: the force reduction, then the second half kick,
// fused with the next step's first kick and drift when nothing reads the positions in between
// (removal regions do) and the chunk goes on (last: this is the chunk's last step).
void Simulation::Impl::second_half(const detail::StepPlan& p, detail::ThreadStep& ts, bool last,
                                   std::int64_t step_now) {
    const std::uint32_t i0 = work.elem_range[ts.ut], i1 = work.elem_range[ts.ut + 1];
    if (!p.direct)
        for (std::uint32_t i = i0; i < i1; ++i)
            reduce_element(*this, i);
    double sum = 0.0;
    if (!p.any_region && !last) {
        ts.d2max_drifted =
            nbrs.any_fast
                ? fused_pass<true>(p.direct, el, i0, i1, p.dt, p.h, p.gx, p.gy, p.gz, sum)
                : fused_pass<false>(p.direct, el, i0, i1, p.dt, p.h, p.gx, p.gy, p.gz, sum);
        ts.drifted = true;
    } else {
        sum = second_kick(el, i0, i1, p.h, p.gx, p.gy, p.gz);
    }
    detail::ThreadBuffers& tb = work.bufs[ts.ut];
    if (p.any_region)
        screen_regions(p, ts.ut, static_cast<double>(step_now + 1) * p.dt, tb);
    if (!std::isfinite(sum))
        for (std::uint32_t i = i0; i < i1; ++i)
            if (!std::isfinite(el.vx[i] + el.vy[i] + el.vz[i] + el.wx[i] + el.wy[i] + el.wz[i] +
                               el.x[i] + el.y[i] + el.z[i])) {
                tb.bad_elem = i;
                break;
            }
}

// Single spheres of this thread's range whose centre lies in a removal region: a vectorised
// screen against the regions' bounding box, then the exact test only when a centre lies in it.
void Simulation::Impl::screen_regions(const detail::StepPlan& p, std::size_t ut, double t_s,
                                      detail::ThreadBuffers& tb) const {
    const auto& e = el;
    const double* __restrict px = e.x.data();
    const double* __restrict py = e.y.data();
    const double* __restrict pz = e.z.data();
    const double x0 = p.region_union.min.x(), x1 = p.region_union.max.x();
    const double y0 = p.region_union.min.y(), y1 = p.region_union.max.y();
    const double z0 = p.region_union.min.z(), z1 = p.region_union.max.z();
    int near = 0;
#pragma omp simd reduction(| : near)
    for (std::uint32_t i = work.elem_range[ut]; i < work.elem_range[ut + 1]; ++i)
        near |= (px[i] >= x0) & (px[i] <= x1) & (py[i] >= y0) & (py[i] <= y1) & (pz[i] >= z0) &
                (pz[i] <= z1);
    if (!near)
        return;
    for (std::uint32_t i = work.elem_range[ut]; i < work.elem_range[ut + 1]; ++i) {
        if (e.owner[i] >= 0)
            continue;
        const int r = region_of(p.region_boxes, e.x[i], e.y[i], e.z[i]);
        if (r >= 0)
            tb.removed.push_back({t_s, BodyId{e.body_id[i]},
                                  RegionIdx{static_cast<std::uint32_t>(r)},
                                  Vec3(e.x[i], e.y[i], e.z[i]), Vec3(e.vx[i], e.vy[i], e.vz[i]),
                                  e.mass[i], std::sqrt(e.peak_f2[i])});
    }
}

// Phase D for this thread's clumps: gather the components' forces, second half kick of v and L,
// the components' velocities; a clump whose centre lies in a removal region is flagged.
void Simulation::Impl::second_half_clumps(const detail::StepPlan& p, detail::ThreadStep& ts,
                                          std::int64_t step_now) {
    const double h = p.h;
    auto& c = cl;
    detail::ThreadBuffers& tb = work.bufs[ts.ut];
    for (std::uint32_t k = work.clump_range[ts.ut]; k < work.clump_range[ts.ut + 1]; ++k) {
        gather_clump(*this, k);
        if (p.direct && ts.drifted)
            for (std::uint32_t m = c.elem_start[k]; m < c.elem_start[k + 1]; ++m) {
                const std::uint32_t i = c.elems[m];
                el.fx[i] = el.fy[i] = el.fz[i] = el.tx[i] = el.ty[i] = el.tz[i] = 0.0;
            }
        const double inv_m = 1.0 / c.mass[k];
        c.vx[k] += h * (c.fx[k] * inv_m + p.gx);
        c.vy[k] += h * (c.fy[k] * inv_m + p.gy);
        c.vz[k] += h * (c.fz[k] * inv_m + p.gz);
        c.lx[k] += h * c.tx[k];
        c.ly[k] += h * c.ty[k];
        c.lz[k] += h * c.tz[k];
        const Quat q(c.qw[k], c.qx[k], c.qy[k], c.qz[k]);
        clump_omega(*this, k, q.toRotationMatrix());
        update_clump_velocities(k);
        if (!std::isfinite(c.x[k] + c.vx[k] + c.lx[k] + c.ly[k] + c.lz[k] + c.vy[k] + c.vz[k]))
            tb.bad_elem = c.elems[c.elem_start[k]];
        if (!p.any_region)
            continue;
        const int r = region_of(p.region_boxes, c.x[k], c.y[k], c.z[k]);
        if (r < 0)
            continue;
        double pk = 0.0;
        for (std::uint32_t m = c.elem_start[k]; m < c.elem_start[k + 1]; ++m)
            pk = std::max(pk, e_peak(el, c.elems[m]));
        tb.removed.push_back({static_cast<double>(step_now + 1) * p.dt, BodyId{c.body_id[k]},
                              RegionIdx{static_cast<std::uint32_t>(r)},
                              Vec3(c.x[k], c.y[k], c.z[k]), Vec3(c.vx[k], c.vy[k], c.vz[k]),
                              c.mass[k], std::sqrt(pk)});
    }
}

// This step's wall loads summed over the threads in thread order (thread 0 only): the last load,
// the running mean, wall work, the sprung and rocking walls' particle force and moment, and the
// number of touching contacts.
void Simulation::Impl::sum_wall_loads(double dt) {
    for (std::size_t w = 0; w < walls.size(); ++w) {
        WallLoad l;
        detail::WallAccum& m = loads.mean_acc[w];
        for (auto& b : work.bufs) {
            detail::WallAccum& a = b.walls[w];
            for (int q = 0; q < 3; ++q) {
                l.force_n[q] += a.f[q];
                l.torque_nm[q] += a.t[q];
                l.rolling_torque_nm[q] += a.tr[q];
            }
            l.power_w += a.power;
            l.contacts += a.contacts;
            a = detail::WallAccum{};
        }
        for (int q = 0; q < 3; ++q) {
            m.f[q] += l.force_n[q];
            m.t[q] += l.torque_nm[q];
            m.tr[q] += l.rolling_torque_nm[q];
        }
        m.power += l.power_w;
        m.contacts += l.contacts;
        walls[w].work_j += l.power_w * dt;
        if (walls[w].sprung)
            walls[w].f_along = l.force_n.dot(walls[w].d_world);
        if (walls[w].rocking)
            walls[w].m_about =
                detail::rocking_moment(walls[w], l.force_n, l.torque_nm, l.rolling_torque_nm);
        guards.work += l.power_w * dt;
        loads.last[w] = l;
    }
    ++loads.mean_steps;
    std::int64_t touching = 0;
    for (auto& b : work.bufs) {
        touching += b.contacts;
        b.contacts = 0;
    }
    loads.touching = touching;
}

// A non-finite state found in the last reduction becomes the trip (unless another one came
// first); the threads' flags are cleared for the next chunk.
void Simulation::Impl::note_non_finite(std::int64_t done) {
    if (!guards.trip)
        for (auto& b : work.bufs)
            if (b.bad_elem != detail::kNone) {
                const std::uint32_t e = b.bad_elem;
                guards.last_trip = {GuardKind::non_finite,
                                    step + done,
                                    BodyId{el.body_id[e]},
                                    BodyId{},
                                    WallIdx{},
                                    0.0,
                                    0.0};
                guards.trip =
                    Error{ErrorCode::simulation_diverged,
                          "step " + std::to_string(step + done) + ": body " +
                              std::to_string(el.body_id[e]) +
                              " has a non-finite position or velocity (position (" + fmt(el.x[e]) +
                              ", " + fmt(el.y[e]) + ", " + fmt(el.z[e]) + "), velocity (" +
                              fmt(el.vx[e]) + ", " + fmt(el.vy[e]) + ", " + fmt(el.vz[e]) + "))",
                          {}};
                break;
            }
    for (auto& b : work.bufs) {
        b.bad_elem = detail::kNone;
        b.slot_overflow_elem = detail::kNone;
    }
}

// The chunk's steps in one OpenMP parallel region: A (first half kick and drift), the rebuild
// when due, C (forces) and the guards, D (reduction and second half kick) and the wall loads.
// done counts the completed steps (written by thread 0 only; a trip step is not counted).
template <class Rolling> void Simulation::Impl::run_steps(std::int64_t nsteps) {
    const detail::StepPlan p = plan_chunk(nsteps);
    std::int64_t done = 0;
    double t_int = 0, t_pair = 0, t_wall = 0;
    const auto t_begin = Clock::now();

#pragma omp parallel num_threads(work.nthreads)
    {
        detail::ThreadStep ts;
        ts.tid = omp_get_thread_num();
        ts.ut = static_cast<std::size_t>(ts.tid);
        for (std::int64_t s = 0; s < nsteps; ++s) {
            const std::int64_t step_now = step + s;
            Clock::time_point ta;
            if (ts.tid == 0)
                ta = Clock::now();
            work.bufs[ts.ut].max_disp2 = first_half(p, ts);
            if (ts.tid == 0) {
                if (p.any_sprung)
                    advance_springs(static_cast<double>(step_now + 1) * p.dt);
                if (p.any_moving)
                    update_wall_kinematics(static_cast<double>(step_now + 1) * p.dt);
                t_int += secs(ta, Clock::now());
            }
#pragma omp barrier
            bool bad = false;
            if (rebuild_due(p, bad) && !rebuild_in_step(ts.tid))
                break;
            if (bad)
                break;
            forces_in_step<Rolling>(ts, step_now, t_pair, t_wall);
#pragma omp barrier
            if (slot_overflow_tripped(ts.tid, step_now) ||
                (p.guard && overlap_tripped(p, ts.tid, step_now))) {
                if (ts.tid == 0)
                    done = s; // the trip step is not counted as completed
                break;
            }
            if (ts.tid == 0)
                ta = Clock::now();
            second_half(p, ts, s + 1 >= nsteps, step_now);
            if (!cl.x.empty()) {
#pragma omp barrier
                second_half_clumps(p, ts, step_now);
            }
            if (ts.tid == 0) {
                sum_wall_loads(p.dt);
                done = s + 1;
                t_int += secs(ta, Clock::now());
            }
        }
    }
    note_non_finite(done);
    apply_step_removals();
    step += done;
    timings.steps += done;
    timings.particle_steps += done * static_cast<std::int64_t>(live_bodies);
    timings.integration_s += t_int;
    timings.pair_force_s += t_pair;
    timings.wall_force_s += t_wall;
    timings.total_s += secs(t_begin, Clock::now());
}

// Forces at the current state (no kick, history restored) so the first half kick has them.
template <class Rolling> void Simulation::Impl::prime_forces() {
    if (!walls.empty())
        update_wall_kinematics(time_s());
    if (need_rebuild) {
        auto r = rebuild();
        if (!r) {
            guards.trip = r.take_error();
            return;
        }
    }
    const detail::DVec hist_saved = nbrs.hist, ws_hist_saved = wcon.ws_hist,
                       ws_delta_saved = wcon.ws_delta;
    const auto ws_key_saved = wcon.ws_key;
    const auto ws_stamp_saved = wcon.ws_stamp;
    const auto ws_patch_saved = wcon.ws_patch;
    const bool direct = work.nthreads == 1;
    if (direct)
        for (auto* v : {&el.fx, &el.fy, &el.fz, &el.tx, &el.ty, &el.tz})
            std::fill(v->begin(), v->end(), 0.0);
#pragma omp parallel num_threads(work.nthreads)
    {
        const int tid = omp_get_thread_num();
        detail::pair_forces<Rolling>(*this, tid);
        detail::wall_forces<Rolling>(*this, tid, 0xfffffffeu);
#pragma omp barrier
        const auto ut = static_cast<std::size_t>(tid);
        if (!direct)
            for (std::uint32_t i = work.elem_range[ut]; i < work.elem_range[ut + 1]; ++i)
                reduce_element(*this, i);
#pragma omp barrier
        for (std::uint32_t k = work.clump_range[ut]; k < work.clump_range[ut + 1]; ++k)
            gather_clump(*this, k);
    }
    for (std::size_t w = 0; w < walls.size(); ++w) {
        if (walls[w].rocking)
            walls[w].m_about = detail::rocking_moment(walls[w], work.bufs, w);
        if (!walls[w].sprung)
            continue;
        Vec3 f = Vec3::Zero();
        for (const auto& b : work.bufs)
            f += Vec3(b.walls[w].f[0], b.walls[w].f[1], b.walls[w].f[2]);
        walls[w].f_along = f.dot(walls[w].d_world);
    }
    for (auto& b : work.bufs) {
        b.max_overlap_ratio = 0.0;
        b.contacts = 0;
        b.slot_overflow_elem = detail::kNone;
        for (auto& a : b.walls)
            a = detail::WallAccum{};
    }
    nbrs.hist = hist_saved;
    wcon.ws_hist = ws_hist_saved;
    wcon.ws_delta = ws_delta_saved;
    wcon.ws_key = ws_key_saved;
    wcon.ws_stamp = ws_stamp_saved;
    wcon.ws_patch = ws_patch_saved;
    forces_valid = true;
}

Result<void> Simulation::Impl::run_chunk(std::int64_t n) {
    switch (config.contact.rolling) {
#define SOWSIM_DEM_DISPATCH(name)                                                                  \
    case RollingModel::name:                                                                       \
        run_steps<detail::Rolling_##name>(n);                                                      \
        break;
        SOWSIM_DEM_ROLLING_MODELS(SOWSIM_DEM_DISPATCH)
#undef SOWSIM_DEM_DISPATCH
    }
    if (guards.trip) {
        Error e = std::move(*guards.trip);
        guards.trip.reset();
        return e;
    }
    return {};
}

Result<void> Simulation::Impl::prime() {
    switch (config.contact.rolling) {
#define SOWSIM_DEM_DISPATCH(name)                                                                  \
    case RollingModel::name:                                                                       \
        prime_forces<detail::Rolling_##name>();                                                    \
        break;
        SOWSIM_DEM_ROLLING_MODELS(SOWSIM_DEM_DISPATCH)
#undef SOWSIM_DEM_DISPATCH
    }
    if (guards.trip) {
        Error e = std::move(*guards.trip);
        guards.trip.reset();
        return e;
    }
    return {};
}

} // namespace sowsim::dem
