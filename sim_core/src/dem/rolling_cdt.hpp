// Rolling model `cdt`: EDEM standard rolling friction (constant directional torque, Ai et al. 2011
// type A; help.altair.com/edem "Standard Rolling Friction Model"): tau_i = -mu_r |F_n| R_i
// w_i/|w_i|, R_i = distance from the contact point to the body's centre of mass, each body its own
// w (against a wall: w_i - w_wall).
#pragma once
#include "hertz_mindlin.hpp"

namespace sowsim::dem::detail {

struct Rolling_cdt {
    static constexpr bool active = true;
    static constexpr int state_size = 0;
    static constexpr bool needs_inertia = false;
    static constexpr bool needs_com_lever = true;
    template <bool Wall, std::size_t Stride>
    [[gnu::always_inline]] static void apply(const ContactIn& in, const RollingIn& rs, double*,
                                             D3& tau_i, D3& tau_j) noexcept {
        const double m = rs.mu_r * std::abs(rs.fn);
        if constexpr (Wall) {
            // spin relative to the wall (a seed co-rotating with a rotating cell is not braked)
            const D3 wr = in.wi - in.wj;
            tau_i = (-m * in.li * inv_norm_or_zero(dot(wr, wr))) * wr;
        } else {
            tau_i = (-m * in.li * inv_norm_or_zero(dot(in.wi, in.wi))) * in.wi;
        }
        if constexpr (!Wall)
            tau_j = (-m * in.lj * inv_norm_or_zero(dot(in.wj, in.wj))) * in.wj;
    }
};

} // namespace sowsim::dem::detail
