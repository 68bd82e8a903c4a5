// Internal: the per-cell stochastic fill models of the four devices (formulas documented at the
// *FillModel structs of the public headers). A cell's count is drawn from
//   P(0) = p_empty, P(k + 1 | filled) = (1 - p_extra) p_extra^k   (k extra seeds, at most 3).
#pragma once

#include "seed_sampling.hpp"
#include "sowsim/analytic/scene.hpp"

namespace sowsim::analytic {

struct FillProbabilities {
    double p_empty = 0.0;
    double p_extra = 0.0;
};

class FillModel {
public:
    explicit FillModel(const DeviceScene& scene);
    // fill_time_s: the time this cell spent in the fill zone (fill angle / mean omega there).
    FillProbabilities at(const SeedSample& seed, double fill_time_s) const;
    double fill_angle_rad() const { return fill_angle_rad_; }
    // Radius of the drop point, for the surface speed that sets the release speed.
    double drop_radius_m() const { return drop_radius_m_; }
    int cells() const { return cells_; }

private:
    // Each device's own part, one overload per SOWSIM_DEVICES row (dispatched by visit_params).
#define SOWSIM_FILL_MODEL_DEVICE(id, name, params)                                                 \
    void init(const params& p);                                                                    \
    FillProbabilities device_at(const params& p, const SeedSample& seed, double t_fill,            \
                                double omega) const;
    SOWSIM_DEVICES(SOWSIM_FILL_MODEL_DEVICE)
#undef SOWSIM_FILL_MODEL_DEVICE

    const DeviceScene* scene_;
    int cells_ = 1;
    double fill_angle_rad_ = 1.0;
    double drop_radius_m_ = 0.1;
    // precomputed per device
    double opening_m_ = 0.0;      // cell wheel D_n; disc cell length
    double agitation_ = 1.0;      // cell wheel hull factor x layer factor
    double pressure_ = 1.0;       // cell wheel h / h_opt
    double brush_keep_ = 0.3;     // cell wheel share of extras the brush leaves
    double cell_length_mm_ = 0.0; // cell wheel A, disc cell length: room for a second seed
    double cell_width_mm_ = 0.0;  // cell wheel B
    double cell_depth_mm_ = 0.0;  // cell wheel C
    static constexpr int k_gap_samples = 24;
    double gaps_mm_[k_gap_samples] = {}; // finger spoon opening along the filling zone
    double gap_mm_ = 6.0;                // finger spoon mean opening over the filling zone
    double gap_factor_ = 1.0;            // finger spoon gap_gain^(gap - gap_ref)
    bool clamp_stable_ = true;           // finger spoon at this omega
    double splint_m_ = 0.157;            // pickup D
    double extra_returns_ = 0.0;         // pickup: 1 when the clearing trajectory hits the guard
};

// A cell's count from four uniforms drawn up front (always four, so a changed probability never
// shifts later draws; the uniforms can be kept and reused at other probabilities).
struct CountUniforms {
    double u[4] = {};
};
CountUniforms draw_count_uniforms(RandomStream& rng);
int cell_count(const FillProbabilities& p, const CountUniforms& u);

} // namespace sowsim::analytic
