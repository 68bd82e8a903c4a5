// Rolling model `cdt_liggghts`: LIGGGHTS 3.8 rolling_friction cdt (bench/liggghts/RESULTS.md,
// "What LIGGGHTS 3.8.0 computes"): elastic normal force k_n delta only; particle-particle
// w_r = w_i - w_j with lever R*; walls w_i - w_wall with lever c_i (LIGGGHTS takes w_i alone, the
// same for its static walls; against a moving wall the seed's spin relative to the wall is what
// rolls); the torsional part is removed.
#pragma once
#include "hertz_mindlin.hpp"

namespace sowsim::dem::detail {

struct Rolling_cdt_liggghts {
    static constexpr bool active = true;
    static constexpr int state_size = 0;
    static constexpr bool needs_inertia = false;
    static constexpr bool needs_com_lever = false;
    template <bool Wall, std::size_t Stride>
    [[gnu::always_inline]] static void apply(const ContactIn& in, const RollingIn& rs, double*,
                                             D3& tau_i, D3& tau_j) noexcept {
        const D3 wr = in.wi - in.wj;
        const double lever = Wall ? in.ci : in.reff;
        D3 t = (rs.mu_r * rs.fn_elastic * lever * inv_norm_or_zero(dot(wr, wr))) * wr;
        t = t - dot(t, in.n) * in.n;
        tau_i = -t;
        if constexpr (!Wall)
            tau_j = copy3(t);
    }
};

} // namespace sowsim::dem::detail
