// The per-element integration and force-reduction passes of the step loop, written on raw
// pointers so that they vectorise (the Elements arrays are separate allocations; through the
// vectors GCC reloads every data pointer after each store and the loops stayed scalar).
// Every pass computes exactly the expressions of the scalar loops it replaced, in the same order
// per element (the library is built without FMA contraction), so the results are bit-identical.
#pragma once

#include "state.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace sowsim::dem::detail {

struct Gravity {
    double x, y, z;
};

// First half kick and drift of the single spheres in [b, e) (clump components, owner >= 0, are
// moved by their clump); returns the largest squared displacement since the last rebuild.
inline double kick_drift_singles(Elements& el, std::uint32_t b, std::uint32_t e, double h,
                                 double dt, Gravity g) {
    double* __restrict x = el.x.data();
    double* __restrict y = el.y.data();
    double* __restrict z = el.z.data();
    double* __restrict vx = el.vx.data();
    double* __restrict vy = el.vy.data();
    double* __restrict vz = el.vz.data();
    double* __restrict wx = el.wx.data();
    double* __restrict wy = el.wy.data();
    double* __restrict wz = el.wz.data();
    const double* __restrict fx = el.fx.data();
    const double* __restrict fy = el.fy.data();
    const double* __restrict fz = el.fz.data();
    const double* __restrict tx = el.tx.data();
    const double* __restrict ty = el.ty.data();
    const double* __restrict tz = el.tz.data();
    const double* __restrict im = el.inv_mass.data();
    const double* __restrict ii = el.inv_inertia.data();
    const double* __restrict x0 = el.x0.data();
    const double* __restrict y0 = el.y0.data();
    const double* __restrict z0 = el.z0.data();
    const std::int32_t* __restrict owner = el.owner.data();
    double d2max = 0.0;
#pragma omp simd reduction(max : d2max)
    for (std::uint32_t i = b; i < e; ++i) {
        if (owner[i] < 0) {
            const double ux = vx[i] + h * (fx[i] * im[i] + g.x);
            const double uy = vy[i] + h * (fy[i] * im[i] + g.y);
            const double uz = vz[i] + h * (fz[i] * im[i] + g.z);
            vx[i] = ux;
            vy[i] = uy;
            vz[i] = uz;
            const double px = x[i] + dt * ux, py = y[i] + dt * uy, pz = z[i] + dt * uz;
            x[i] = px;
            y[i] = py;
            z[i] = pz;
            wx[i] += h * tx[i] * ii[i];
            wy[i] += h * ty[i] * ii[i];
            wz[i] += h * tz[i] * ii[i];
            const double dx = px - x0[i], dy = py - y0[i], dz = pz - z0[i];
            const double d2 = dx * dx + dy * dy + dz * dz;
            d2max = d2max > d2 ? d2max : d2;
        }
    }
    return d2max;
}

// out[i] = 0 + buf_0[i] + buf_1[i] + ... in thread order, each buffer entry zeroed: the
// deterministic reduction of the per-thread force buffers. Blocked so that `out` stays in L1
// across the buffers.
inline void sum_buffers(double* __restrict out, std::vector<ThreadBuffers>& bufs,
                        DVec ThreadBuffers::*member, std::uint32_t b, std::uint32_t e) {
    constexpr std::uint32_t kChunk = 512;
    for (std::uint32_t c0 = b; c0 < e; c0 += kChunk) {
        const std::uint32_t c1 = std::min(e, c0 + kChunk);
#pragma omp simd
        for (std::uint32_t i = c0; i < c1; ++i)
            out[i] = 0.0;
        for (auto& tb : bufs) {
            double* __restrict s = (tb.*member).data();
#pragma omp simd
            for (std::uint32_t i = c0; i < c1; ++i) {
                out[i] += s[i];
                s[i] = 0.0;
            }
        }
    }
}

// Largest contact force of each element: its own peak and every thread's of this step.
inline void max_buffers(double* __restrict peak, std::vector<ThreadBuffers>& bufs, std::uint32_t b,
                        std::uint32_t e) {
    for (auto& tb : bufs) {
        double* __restrict s = tb.pk.data();
#pragma omp simd
        for (std::uint32_t i = b; i < e; ++i) {
            peak[i] = peak[i] < s[i] ? s[i] : peak[i];
            s[i] = 0.0;
        }
    }
}

// The reduction of elements [b, e): total force, torque and peak force of this step.
inline void reduce_elements(Elements& el, std::vector<ThreadBuffers>& bufs, std::uint32_t b,
                            std::uint32_t e) {
    sum_buffers(el.fx.data(), bufs, &ThreadBuffers::fx, b, e);
    sum_buffers(el.fy.data(), bufs, &ThreadBuffers::fy, b, e);
    sum_buffers(el.fz.data(), bufs, &ThreadBuffers::fz, b, e);
    sum_buffers(el.tx.data(), bufs, &ThreadBuffers::tx, b, e);
    sum_buffers(el.ty.data(), bufs, &ThreadBuffers::ty, b, e);
    sum_buffers(el.tz.data(), bufs, &ThreadBuffers::tz, b, e);
    max_buffers(el.peak_f2.data(), bufs, b, e);
}

// Second half kick of the single spheres in [b, e); returns a sum of their state that is finite
// exactly when every one is (the caller searches for the culprit only when it is not).
inline double kick_singles(Elements& el, std::uint32_t b, std::uint32_t e, double h, Gravity g) {
    const double* __restrict x = el.x.data();
    const double* __restrict y = el.y.data();
    const double* __restrict z = el.z.data();
    double* __restrict vx = el.vx.data();
    double* __restrict vy = el.vy.data();
    double* __restrict vz = el.vz.data();
    double* __restrict wx = el.wx.data();
    double* __restrict wy = el.wy.data();
    double* __restrict wz = el.wz.data();
    const double* __restrict fx = el.fx.data();
    const double* __restrict fy = el.fy.data();
    const double* __restrict fz = el.fz.data();
    const double* __restrict tx = el.tx.data();
    const double* __restrict ty = el.ty.data();
    const double* __restrict tz = el.tz.data();
    const double* __restrict im = el.inv_mass.data();
    const double* __restrict ii = el.inv_inertia.data();
    const std::int32_t* __restrict owner = el.owner.data();
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t i = b; i < e; ++i) {
        if (owner[i] < 0) {
            const double ux = vx[i] + h * (fx[i] * im[i] + g.x);
            const double uy = vy[i] + h * (fy[i] * im[i] + g.y);
            const double uz = vz[i] + h * (fz[i] * im[i] + g.z);
            const double sx = wx[i] + h * tx[i] * ii[i];
            const double sy = wy[i] + h * ty[i] * ii[i];
            const double sz = wz[i] + h * tz[i] * ii[i];
            vx[i] = ux;
            vy[i] = uy;
            vz[i] = uz;
            wx[i] = sx;
            wy[i] = sy;
            wz[i] = sz;
            sum += ux + uy + uz + sx + sy + sz + x[i] + y[i] + z[i];
        }
    }
    return sum;
}

} // namespace sowsim::dem::detail
