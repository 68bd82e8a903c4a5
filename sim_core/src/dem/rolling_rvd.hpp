// Rolling model `rvd`: EDEM RVD rolling friction (help.altair.com/edem "RVD Rolling Friction
// Model", after Zhou et al. 1999): tau_i = -mu_r |F_n| R* w_rel/|w_rel|, w_rel the tangential part
// of w_i - w_j (walls: w_i - w_wall, so a seed co-rotating with a wall does not roll). We apply
// tau_j = -tau_i so that angular momentum is conserved.
#pragma once
#include "hertz_mindlin.hpp"

namespace sowsim::dem::detail {

struct Rolling_rvd {
    static constexpr bool active = true;
    static constexpr int state_size = 0;
    static constexpr bool needs_inertia = false;
    static constexpr bool needs_com_lever = false;
    template <bool Wall, std::size_t Stride>
    [[gnu::always_inline]] static void apply(const ContactIn& in, const RollingIn& rs, double*,
                                             D3& tau_i, D3& tau_j) noexcept {
        D3 wr = in.wi - in.wj; // against a wall: spin relative to the wall
        wr = wr - dot(wr, in.n) * in.n;
        tau_i = (-rs.mu_r * std::abs(rs.fn) * in.reff * inv_norm_or_zero(dot(wr, wr))) * wr;
        if constexpr (!Wall)
            tau_j = -tau_i;
    }
};

} // namespace sowsim::dem::detail
