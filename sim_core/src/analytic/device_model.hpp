// Internal: the analytic model of one device is one file, sim_core/src/analytic/device_<id>.cpp.
// This header declares what each such file defines, one set per SOWSIM_DEVICES row, and the
// small tools those definitions share with the device-generic code that calls them (fill_model,
// kinematics, disclosure, scene). A row without its file does not link.
#pragma once

#include "fill_model.hpp"
#include "seed_sampling.hpp"
#include "sowsim/analytic/disclosure.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/scene.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace sowsim::analytic::device_model {

inline constexpr double pi = std::numbers::pi;
inline constexpr double deg = pi / 180.0;

// --- fill (fill_model.hpp) -----------------------------------------------------------------------

// A device's per-cell fill with what it precomputes from the scene; `at` is called once per cell.
class DeviceFill {
public:
    virtual ~DeviceFill() = default;
    // t_fill: the cell's time in the fill zone; omega: the mean angular speed there.
    virtual FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const = 0;
    int cells = 1;
    double fill_angle_rad = 1.0;
    double drop_radius_m = 0.1; // radius of the drop point (the release speed's surface speed)
};

// Shared shapes of the fill models (inline: they sit on every cell's path).
inline double logistic(double x) {
    return 1.0 / (1.0 + std::exp(-x));
}
inline double clamp01(double x) {
    return std::clamp(x, 0.0, 1.0);
}
// Janssen: the vertical stress under a seed column h high saturates as 1 - exp(-h / h_J); the
// ratio to the stress at the reference height.
inline double janssen_ratio(double h_mm, double h_ref_mm, double h_j_mm) {
    if (!(h_j_mm > 0.0))
        return h_mm / h_ref_mm; // no wall friction: hydrostatic
    return (1.0 - std::exp(-h_mm / h_j_mm)) / (1.0 - std::exp(-h_ref_mm / h_j_mm));
}
// exp(-(v / v_lim)^m): entry gets harder toward the limit speed and fails well above it.
inline double speed_factor(double v, double v_lim, double m) {
    if (!(v_lim > 0.0))
        return 0.0;
    const double x = v / v_lim;
    // Integer exponents without pow (the hot path of every cell).
    if (m == 2.0)
        return std::exp(-x * x);
    if (m == 4.0)
        return std::exp(-(x * x) * (x * x));
    return std::exp(-std::pow(x, m));
}

// --- derived kinematics (kinematics.cpp)
// ----------------------------------------------------------

struct KinematicsBuilder {
    DerivedKinematics k;
    double nominal_dx_m = 0.0;
    double drop_height_m = 0.0;
    void add(const char* name, double value) { k.values.push_back({name, value}); }
    void operating(const OperatingValues& ov);
    // The release's flight at the surface speed (release speed, flight time, landing offset).
    void flight(const ReleaseParams& rel, double planter_speed_m_s, double surface_speed_m_s);
};

// --- disclosure (disclosure.cpp)
// -------------------------------------------------------------------

class NotModelledList {
public:
    // `changed`: the scene's value differs from the device default (the user set it).
    void add(std::string field, std::string reason, bool changed) {
        list_.push_back({std::move(field), std::move(reason), changed});
    }
    std::vector<NotModelled> take() { return std::move(list_); }

private:
    std::vector<NotModelled> list_;
};

class Assumptions {
public:
    void add(std::string name, double value, std::string basis) {
        list_.push_back({std::move(name), value, {}, std::move(basis)});
    }
    void text(std::string name, std::string value, std::string basis) {
        list_.push_back({std::move(name), 0.0, std::move(value), std::move(basis)});
    }
    void release(const ReleaseParams& r, const char* speed_basis);
    void compensation(const CompensationParams& c);
    std::vector<Assumption> take() { return std::move(list_); }

private:
    std::vector<Assumption> list_;
};

inline bool differs(double a, double b) {
    return !(a == b);
}
// The published defaults every device's entries compare against.
const DeviceScene& published_defaults();
// Mass enters only the finger spoon's clamping balance; the other fill models work on sizes.
void seed_mass_not_modelled(NotModelledList& l, const SeedPopulation& seeds,
                            const SeedPopulation& defaults);

// --- semantic checks (scene.cpp) -----------------------------------------------------------------

class Checker {
public:
    explicit Checker(std::vector<FieldError>& out) : out_(out) {}
    void positive(const std::string& path, double v);
    void non_negative(const std::string& path, double v);
    void range(const std::string& path, double v, double lo, double hi);
    void fail(const std::string& path, std::string message);
    void operating(const std::string& base, const OperatingPoint& op, int cells);
    void seeds(const std::string& base, const SeedPopulation& p);
    void release(const std::string& base, const ReleaseParams& r);
    static std::string fmt(double v);

private:
    std::vector<FieldError>& out_;
};

// Self-compensation decides a boost from cells up to two pitches behind the outlet; the model needs
// those cells to have left the fill zone (ended at least 3 pitches before the outlet).
bool fill_zone_clear_of_boost(double centre_pitches, double zone_deg, int cells);

// --- what each device_<id>.cpp defines
// --------------------------------------------------------------

#define SOWSIM_ANALYTIC_DEVICE_MODEL(id, name, params)                                             \
    /* present: the seeds in the meter (the scene's population, or the sizes a DEM run drew) */    \
    std::unique_ptr<const DeviceFill> make_fill(const params& p, const SeedPopulation& present);   \
    void device_kinematics(KinematicsBuilder& b, const params& p);                                 \
    void device_not_modelled(NotModelledList& l, const params& p, const DeviceScene& scene);       \
    void device_assumptions(Assumptions& a, const params& p, const DeviceScene& scene);            \
    void check_device(Checker& c, const params& p, const DeviceScene& scene);                      \
    /* self-compensation's boost cells have left the fill zone */                                  \
    bool boost_clear_of_fill(const params& p);
SOWSIM_DEVICES(SOWSIM_ANALYTIC_DEVICE_MODEL)
#undef SOWSIM_ANALYTIC_DEVICE_MODEL

} // namespace sowsim::analytic::device_model
