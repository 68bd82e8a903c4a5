#include "fill_model.hpp"

#include "device_model.hpp"

#include <algorithm>

namespace sowsim::analytic {

FillModel::FillModel(const DeviceScene& scene)
    : device_(
          visit_params(scene, [](const auto& p) { return device_model::make_fill(p, p.seeds); })) {}

FillModel::FillModel(const DeviceScene& scene, const SeedPopulation& present)
    : device_(visit_params(
          scene, [&present](const auto& p) { return device_model::make_fill(p, present); })) {}

FillModel::~FillModel() = default;

double FillModel::fill_angle_rad() const {
    return device_->fill_angle_rad;
}
double FillModel::drop_radius_m() const {
    return device_->drop_radius_m;
}
int FillModel::cells() const {
    return std::max(device_->cells, 1);
}

FillProbabilities FillModel::at(const SeedSample& seed, double fill_time_s) const {
    const double t_fill = std::max(fill_time_s, 1e-9);
    const double omega = device_->fill_angle_rad / t_fill; // mean angular speed through the zone
    FillProbabilities r = device_->at(seed, t_fill, omega);
    r.p_empty = device_model::clamp01(r.p_empty);
    r.p_extra = std::min(device_model::clamp01(r.p_extra), 0.95);
    return r;
}

CountUniforms draw_count_uniforms(RandomStream& rng) {
    CountUniforms c;
    for (double& u : c.u)
        u = rng.uniform();
    return c;
}

int cell_count(const FillProbabilities& p, const CountUniforms& c) {
    if (c.u[0] < p.p_empty)
        return 0;
    for (int k = 1; k < 4; ++k)
        if (c.u[k] >= p.p_extra)
            return k;
    return 4;
}

} // namespace sowsim::analytic
