// Internal: the per-cell stochastic fill model (each device's formulas are documented at its
// *FillModel struct of the public headers and live in device_<id>.cpp). A cell's count is drawn
// from
//   P(0) = p_empty, P(k + 1 | filled) = (1 - p_extra) p_extra^k   (k extra seeds, at most 3).
#pragma once

#include "seed_sampling.hpp"
#include "sowsim/analytic/scene.hpp"

#include <memory>

namespace sowsim::analytic {

struct FillProbabilities {
    double p_empty = 0.0;
    double p_extra = 0.0;
};

namespace device_model {
class DeviceFill;
}

class FillModel {
public:
    explicit FillModel(const DeviceScene& scene);
    // present: the seeds in the meter where they are not the scene's population (a DEM run's
    // drawn size variants, which a calibration compares against); the cell geometry still
    // follows the scene's population, as the DEM builder's does.
    FillModel(const DeviceScene& scene, const SeedPopulation& present);
    ~FillModel();
    FillModel(const FillModel&) = delete;
    FillModel& operator=(const FillModel&) = delete;
    // fill_time_s: the time this cell spent in the fill zone (fill angle / mean omega there).
    FillProbabilities at(const SeedSample& seed, double fill_time_s) const;
    double fill_angle_rad() const;
    // Radius of the drop point, for the surface speed that sets the release speed.
    double drop_radius_m() const;
    int cells() const;

private:
    // The device's own part (device_<id>.cpp, make_fill), made once per scene.
    std::unique_ptr<const device_model::DeviceFill> device_;
};

// A cell's count from four uniforms drawn up front (always four, so a changed probability never
// shifts later draws; the uniforms can be kept and reused at other probabilities).
struct CountUniforms {
    double u[4] = {};
};
CountUniforms draw_count_uniforms(RandomStream& rng);
int cell_count(const FillProbabilities& p, const CountUniforms& u);

} // namespace sowsim::analytic
