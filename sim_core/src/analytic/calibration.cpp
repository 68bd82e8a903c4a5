// The fill model's expected rates, the log-linear fill surface and its maximum-likelihood fit to
// DEM cell counts (formulas at sowsim/analytic/calibration.hpp).
#include "sowsim/analytic/calibration.hpp"

#include "fill_model.hpp"
#include "seed_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace sowsim::analytic {
namespace {

constexpr double pi = std::numbers::pi;
// The seeds of the expected-rate average come from one fixed stream: the same seeds at every
// evaluation make the likelihood a smooth function of the coefficients (common random numbers).
constexpr std::uint64_t kRateSeed = 0x5eedca11b4a7e5ULL;
// exp() of a log-coefficient is kept inside e^+-40: the fill formulas saturate long before, and a
// flat direction must not overflow.
constexpr double kLogLimit = 40.0;
// Weak prior on the intercepts around the device's shipped value (sd 10 on the log scale, a
// factor e^10): it only keeps the curvature matrix invertible when a parameter has no effect on
// the data (a cell too short for a second seed leaves the extra rate undetermined).
constexpr double kInterceptPriorSd = 10.0;

const OperatingPoint& point_of(const DeviceScene& s) {
    return visit_params(s,
                        [](const auto& p) -> const OperatingPoint& { return p.operating.point; });
}

const SeedPopulation& population_of(const DeviceScene& s) {
    return visit_params(s, [](const auto& p) -> const SeedPopulation& { return p.seeds; });
}

double* parameter_slot(DeviceScene& s, std::string_view name) {
    return visit_params(s, [name](auto& p) -> double* {
        for (const auto& c : p.calibrated_fill)
            if (c.name == name)
                return &(p.fill.*c.value);
        return nullptr;
    });
}

Error unknown_parameter(const DeviceScene& s, std::string_view name) {
    // Appended piecewise: GCC 12's -Wrestrict misfires on a chain of operator+ here.
    std::string path = "/scene/fill/";
    path.append(name);
    std::string message(name);
    message.append(" is not a calibrated fill parameter of the ");
    message.append(device_name(s.device));
    return Error::at(ErrorCode::invalid_value, std::move(path), std::move(message));
}

// The seeds in the meter: the DEM run's drawn sizes where the observation has them.
const SeedPopulation& present_of(const DeviceScene& scene, const SeedPopulation& drawn) {
    return drawn.classes.empty() ? population_of(scene) : drawn;
}

std::vector<SeedSample> draw_seeds(const DeviceScene& scene, const SeedPopulation& present, int n) {
    SeedSampler sampler(present,
                        visit_params(scene, [](const auto& p) { return p.draws_seed_mass; }));
    RandomStream rng(kRateSeed, 1);
    NormalSource normal(rng);
    std::vector<SeedSample> seeds(static_cast<std::size_t>(std::max(n, 1)));
    for (auto& s : seeds)
        s = sampler.draw(rng, normal);
    return seeds;
}

// The cell count law of cell_count(): P(0) = p_empty, P(>= 2 | filled) = p_extra.
FillRates rates_over(const DeviceScene& scene, const SeedPopulation& present,
                     const std::vector<SeedSample>& seeds) {
    const FillModel model(scene, present);
    const OperatingValues ov = operating_values(point_of(scene), model.cells());
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double t_fill = model.fill_angle_rad() / std::max(omega, 1e-9);
    FillRates r;
    for (const SeedSample& s : seeds) {
        const FillProbabilities p = model.at(s, t_fill);
        r.empty += p.p_empty;
        r.multiple += (1.0 - p.p_empty) * p.p_extra;
    }
    const double n = static_cast<double>(seeds.size());
    r.empty /= n;
    r.multiple /= n;
    r.single = std::max(0.0, 1.0 - r.empty - r.multiple);
    return r;
}

std::vector<double> coded(const std::vector<CalibrationFactor>& f, const std::vector<double>& x) {
    std::vector<double> z(f.size());
    for (std::size_t i = 0; i < f.size(); ++i)
        z[i] = (x[i] - f[i].centre) / f[i].half_range;
    return z;
}

// Coefficients as one vector: parameter j occupies [j * stride, (j + 1) * stride), intercept
// first.
struct Layout {
    std::size_t params = 0, stride = 1;
    std::size_t size() const { return params * stride; }
};

void write_surface(const Layout& L, const std::vector<double>& theta, FillSurface& s) {
    for (std::size_t j = 0; j < L.params; ++j) {
        CalibratedParameter& p = s.parameters[j];
        p.log_intercept = theta[j * L.stride];
        p.log_slopes.assign(theta.begin() + static_cast<std::ptrdiff_t>(j * L.stride + 1),
                            theta.begin() + static_cast<std::ptrdiff_t>((j + 1) * L.stride));
    }
}

void set_values(const FillSurface& s, const std::vector<double>& z, DeviceScene& scene) {
    for (const CalibratedParameter& p : s.parameters) {
        double v = p.log_intercept;
        for (std::size_t i = 0; i < p.log_slopes.size() && i < z.size(); ++i)
            v += p.log_slopes[i] * z[i];
        if (double* slot = parameter_slot(scene, p.name))
            *slot = std::exp(std::clamp(v, -kLogLimit, kLogLimit));
    }
}

struct Point {
    DeviceScene scene; // a working copy the objective writes the parameters into
    SeedPopulation present;
    std::vector<double> z;
    std::vector<SeedSample> seeds;
    double n[3] = {};
};

double log_likelihood(const FillRates& r, const double n[3]) {
    const double floor = 1e-12;
    return n[0] * std::log(std::max(r.empty, floor)) + n[1] * std::log(std::max(r.single, floor)) +
           n[2] * std::log(std::max(r.multiple, floor));
}

class Objective {
public:
    Objective(Layout layout, FillSurface surface, std::vector<Point> points,
              std::vector<double> prior_centre, double slope_sd)
        : L_(layout), surface_(std::move(surface)), points_(std::move(points)),
          centre_(std::move(prior_centre)), slope_sd_(slope_sd) {}

    double operator()(const std::vector<double>& theta) {
        ++evaluations_;
        write_surface(L_, theta, surface_);
        double nll = 0.0;
        for (Point& p : points_) {
            set_values(surface_, p.z, p.scene);
            nll -= log_likelihood(rates_over(p.scene, p.present, p.seeds), p.n);
        }
        for (std::size_t k = 0; k < theta.size(); ++k) {
            const bool intercept = k % L_.stride == 0;
            const double sd = intercept ? kInterceptPriorSd : slope_sd_;
            const double d = theta[k] - (intercept ? centre_[k / L_.stride] : 0.0);
            nll += 0.5 * d * d / (sd * sd);
        }
        return nll;
    }
    int evaluations() const { return evaluations_; }
    std::vector<Point>& points() { return points_; }
    FillSurface& surface() { return surface_; }

private:
    Layout L_;
    FillSurface surface_;
    std::vector<Point> points_;
    std::vector<double> centre_;
    double slope_sd_;
    int evaluations_ = 0;
};

// Nelder-Mead (Nelder & Mead 1965; the adaptive coefficients of Gao & Han 2012 for the
// dimension) from x0 with initial steps `step`; returns the best vertex.
template <class F>
std::vector<double> nelder_mead(F& f, std::vector<double> x0, double step, int max_evals,
                                bool& converged) {
    const std::size_t n = x0.size();
    const double dn = static_cast<double>(n);
    const double alpha = 1.0, beta = 1.0 + 2.0 / dn, gamma = 0.75 - 0.5 / dn,
                 delta = 1.0 - 1.0 / dn;
    std::vector<std::vector<double>> x(n + 1, x0);
    std::vector<double> fx(n + 1);
    for (std::size_t i = 0; i < n; ++i)
        x[i + 1][i] += step;
    for (std::size_t i = 0; i <= n; ++i)
        fx[i] = f(x[i]);
    int evals = static_cast<int>(n + 1);
    std::vector<std::size_t> order(n + 1);
    converged = false;
    while (evals < max_evals) {
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](auto a, auto b) { return fx[a] < fx[b]; });
        const std::size_t best = order[0], worst = order[n], second = order[n - 1];
        double size = 0.0;
        for (std::size_t i = 0; i <= n; ++i)
            for (std::size_t k = 0; k < n; ++k)
                size = std::max(size, std::abs(x[i][k] - x[best][k]));
        if (fx[worst] - fx[best] < 1e-10 * (1.0 + std::abs(fx[best])) && size < 1e-6) {
            converged = true;
            break;
        }
        std::vector<double> c(n, 0.0);
        for (std::size_t i = 0; i <= n; ++i)
            if (i != worst)
                for (std::size_t k = 0; k < n; ++k)
                    c[k] += x[i][k] / dn;
        auto along = [&](double t) {
            std::vector<double> y(n);
            for (std::size_t k = 0; k < n; ++k)
                y[k] = c[k] + t * (x[worst][k] - c[k]);
            return y;
        };
        std::vector<double> xr = along(-alpha);
        const double fr = f(xr);
        ++evals;
        if (fr < fx[best]) {
            std::vector<double> xe = along(-alpha * beta);
            const double fe = f(xe);
            ++evals;
            if (fe < fr) {
                x[worst] = std::move(xe);
                fx[worst] = fe;
            } else {
                x[worst] = std::move(xr);
                fx[worst] = fr;
            }
            continue;
        }
        if (fr < fx[second]) {
            x[worst] = std::move(xr);
            fx[worst] = fr;
            continue;
        }
        const bool outside = fr < fx[worst];
        std::vector<double> xc = along(outside ? -alpha * gamma : gamma);
        const double fc = f(xc);
        ++evals;
        if (fc < std::min(fr, fx[worst])) {
            x[worst] = std::move(xc);
            fx[worst] = fc;
            continue;
        }
        for (std::size_t i = 0; i <= n; ++i) {
            if (i == best)
                continue;
            for (std::size_t k = 0; k < n; ++k)
                x[i][k] = x[best][k] + delta * (x[i][k] - x[best][k]);
            fx[i] = f(x[i]);
            ++evals;
        }
    }
    const auto it = std::min_element(fx.begin(), fx.end());
    return x[static_cast<std::size_t>(it - fx.begin())];
}

// Inverse of a symmetric positive-definite matrix by Gauss-Jordan with partial pivoting; empty
// when singular or not positive definite.
std::vector<std::vector<double>> invert_spd(std::vector<std::vector<double>> a) {
    const std::size_t n = a.size();
    std::vector<std::vector<double>> inv(n, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i)
        inv[i][i] = 1.0;
    double scale = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        scale = std::max(scale, std::abs(a[i][i]));
    for (std::size_t col = 0; col < n; ++col) {
        std::size_t piv = col;
        for (std::size_t r = col + 1; r < n; ++r)
            if (std::abs(a[r][col]) > std::abs(a[piv][col]))
                piv = r;
        if (!(std::abs(a[piv][col]) > 1e-12 * std::max(scale, 1e-300)))
            return {};
        std::swap(a[piv], a[col]);
        std::swap(inv[piv], inv[col]);
        const double d = a[col][col];
        for (std::size_t k = 0; k < n; ++k) {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for (std::size_t r = 0; r < n; ++r) {
            if (r == col || a[r][col] == 0.0)
                continue;
            const double m = a[r][col];
            for (std::size_t k = 0; k < n; ++k) {
                a[r][k] -= m * a[col][k];
                inv[r][k] -= m * inv[col][k];
            }
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        if (!(inv[i][i] > 0.0) || !std::isfinite(inv[i][i]))
            return {};
    return inv;
}

// Lower Cholesky factor; empty when not positive definite.
std::vector<std::vector<double>> cholesky(const std::vector<std::vector<double>>& a) {
    const std::size_t n = a.size();
    std::vector<std::vector<double>> l(n, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j <= i; ++j) {
            double s = a[i][j];
            for (std::size_t k = 0; k < j; ++k)
                s -= l[i][k] * l[j][k];
            if (i == j) {
                if (!(s > 0.0))
                    return {};
                l[i][i] = std::sqrt(s);
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    return l;
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

} // namespace

std::vector<std::string> calibrated_fill_parameters(Device device) {
    const DeviceScene scene = default_scene(device);
    return visit_params(scene, [](const auto& p) {
        std::vector<std::string> names;
        for (const auto& c : p.calibrated_fill)
            names.emplace_back(c.name);
        return names;
    });
}

Result<double> fill_parameter(const DeviceScene& scene, std::string_view name) {
    double* slot = parameter_slot(const_cast<DeviceScene&>(scene), name);
    if (!slot)
        return unknown_parameter(scene, name);
    return *slot;
}

Result<void> set_fill_parameter(DeviceScene& scene, std::string_view name, double value) {
    double* slot = parameter_slot(scene, name);
    if (!slot)
        return unknown_parameter(scene, name);
    if (!(value >= 0.0) || !std::isfinite(value))
        return Error::at(ErrorCode::invalid_value, "/scene/fill/" + std::string(name),
                         "a fill parameter must be finite and >= 0");
    *slot = value;
    return {};
}

FillRates expected_fill_rates(const DeviceScene& scene, int seeds) {
    return expected_fill_rates(scene, population_of(scene), seeds);
}

FillRates expected_fill_rates(const DeviceScene& scene, const SeedPopulation& present, int seeds) {
    const SeedPopulation& pop = present_of(scene, present);
    return rates_over(scene, pop, draw_seeds(scene, pop, seeds));
}

Result<void> apply_fill_surface(const FillSurface& surface, const std::vector<double>& x,
                                DeviceScene& scene) {
    if (surface.device != scene.device)
        return Error::at(ErrorCode::invalid_value, "/calibration/device",
                         "the calibration is for the " + std::string(device_name(surface.device)) +
                             ", the scene is a " + std::string(device_name(scene.device)));
    if (x.size() != surface.factors.size())
        return Error{ErrorCode::internal, "calibration: one factor value per factor", {}};
    for (std::size_t i = 0; i < x.size(); ++i)
        if (!std::isfinite(x[i]))
            return Error::at(ErrorCode::invalid_value, surface.factors[i].pointer,
                             "the calibration's factor has no finite value in this job");
    for (const CalibratedParameter& p : surface.parameters)
        if (!parameter_slot(scene, p.name))
            return unknown_parameter(scene, p.name);
    set_values(surface, coded(surface.factors, x), scene);
    return {};
}

Result<FillFit> fit_fill_surface(Device device, std::vector<CalibrationFactor> factors,
                                 const std::vector<FillObservation>& observations,
                                 const FitOptions& options) {
    const std::vector<std::string> names = calibrated_fill_parameters(device);
    if (names.empty())
        return Error::at(ErrorCode::invalid_value, "/device",
                         "the " + std::string(device_name(device)) +
                             " has no calibrated fill parameters (its DEM level does not "
                             "complete yet)");
    if (observations.empty())
        return Error::at(ErrorCode::invalid_value, "/design", "no design point to fit");
    for (std::size_t i = 0; i < factors.size(); ++i)
        if (!(factors[i].half_range > 0.0) || !std::isfinite(factors[i].centre))
            return Error::at(ErrorCode::invalid_value, "/design/factors/" + std::to_string(i),
                             "a factor needs a finite centre and a half range > 0 (low < high)");
    const Layout L{names.size(), options.linear ? factors.size() + 1 : 1};
    const int dof = 2 * static_cast<int>(observations.size()) - static_cast<int>(L.size());
    if (dof < 0)
        return Error::at(ErrorCode::invalid_value, "/design",
                         std::to_string(observations.size()) + " design points give " +
                             std::to_string(2 * observations.size()) + " fill rates for " +
                             std::to_string(L.size()) +
                             " coefficients: add points or use a constant surface");

    FillSurface surface;
    surface.device = device;
    surface.factors = std::move(factors);
    std::vector<double> theta(L.size(), 0.0), centre(L.params, 0.0);
    for (std::size_t j = 0; j < L.params; ++j) {
        CalibratedParameter p;
        p.name = names[j];
        surface.parameters.push_back(p);
        const DeviceScene defaults = default_scene(device);
        centre[j] = std::log(std::max(*fill_parameter(defaults, names[j]), 1e-12));
        theta[j * L.stride] = centre[j];
    }

    std::vector<Point> points;
    double saturated = 0.0;
    for (std::size_t i = 0; i < observations.size(); ++i) {
        const FillObservation& o = observations[i];
        const std::string at = "/points/" + std::to_string(i);
        if (o.scene.device != device)
            return Error::at(ErrorCode::invalid_value, at + "/scene/device",
                             "every design point must be a " + std::string(device_name(device)));
        if (o.factor_values.size() != surface.factors.size())
            return Error::at(ErrorCode::invalid_value, at,
                             "one factor value per calibration factor");
        if (o.n_empty < 0 || o.n_single < 0 || o.n_multiple < 0 ||
            o.n_empty + o.n_single + o.n_multiple == 0)
            return Error::at(ErrorCode::invalid_value, at,
                             "the DEM run counted no cell (no fill rates to fit)");
        Point p;
        p.scene = o.scene;
        p.z = coded(surface.factors, o.factor_values);
        p.present = present_of(o.scene, o.drawn_seeds);
        p.seeds = draw_seeds(o.scene, p.present, options.seeds_per_point);
        p.n[0] = static_cast<double>(o.n_empty);
        p.n[1] = static_cast<double>(o.n_single);
        p.n[2] = static_cast<double>(o.n_multiple);
        const double total = p.n[0] + p.n[1] + p.n[2];
        for (double c : p.n)
            if (c > 0.0)
                saturated += c * std::log(c / total);
        points.push_back(std::move(p));
    }

    Objective f(L, surface, std::move(points), centre, options.slope_prior_sd);
    bool converged = false;
    // A restart from the first optimum with smaller steps recovers from a collapsed simplex.
    std::vector<double> best = nelder_mead(f, theta, 0.7, options.max_evaluations / 2, converged);
    best = nelder_mead(f, best, 0.1, options.max_evaluations / 2, converged);

    FillFit fit;
    fit.converged = converged;
    fit.neg_log_likelihood = f(best);
    write_surface(L, best, f.surface());
    fit.surface = f.surface();
    double ll = 0.0;
    for (Point& p : f.points()) {
        set_values(fit.surface, p.z, p.scene);
        const FillRates r = rates_over(p.scene, p.present, p.seeds);
        fit.predicted.push_back(r);
        ll += log_likelihood(r, p.n);
    }
    fit.deviance = 2.0 * (saturated - ll);
    fit.degrees_of_freedom = dof;

    // Curvature by central differences of the objective (prior included, so it stays invertible
    // along directions the data leave free).
    const std::size_t n = L.size();
    const double h = 1e-3;
    std::vector<std::vector<double>> hess(n, std::vector<double>(n, 0.0));
    const double f0 = fit.neg_log_likelihood;
    auto shifted = [&](std::size_t a, double da, std::size_t b, double db) {
        std::vector<double> t = best;
        t[a] += da;
        t[b] += db;
        return f(t);
    };
    for (std::size_t a = 0; a < n; ++a) {
        hess[a][a] = (shifted(a, h, a, 0.0) - 2.0 * f0 + shifted(a, -h, a, 0.0)) / (h * h);
        for (std::size_t b = 0; b < a; ++b) {
            const double v = (shifted(a, h, b, h) - shifted(a, h, b, -h) - shifted(a, -h, b, h) +
                              shifted(a, -h, b, -h)) /
                             (4.0 * h * h);
            hess[a][b] = hess[b][a] = v;
        }
    }
    fit.covariance = invert_spd(hess);
    for (std::size_t j = 0; j < L.params; ++j) {
        auto& se = fit.surface.parameters[j].standard_errors;
        se.assign(L.stride, std::nan(""));
        if (!fit.covariance.empty())
            for (std::size_t k = 0; k < L.stride; ++k)
                se[k] = std::sqrt(fit.covariance[j * L.stride + k][j * L.stride + k]);
    }
    fit.evaluations = f.evaluations();
    return fit;
}

Result<RatesWithInterval> predict_fill_rates(const FillFit& fit, const FillObservation& point,
                                             int draws, std::uint64_t seed) {
    const FillSurface& s = fit.surface;
    if (point.factor_values.size() != s.factors.size())
        return Error::at(ErrorCode::invalid_value, "/held_back",
                         "one factor value per calibration factor");
    const SeedPopulation& present = present_of(point.scene, point.drawn_seeds);
    const std::vector<SeedSample> seeds = draw_seeds(point.scene, present, 256);
    const std::vector<double> z = coded(s.factors, point.factor_values);
    DeviceScene scene = point.scene;
    if (auto ok = apply_fill_surface(s, point.factor_values, scene); !ok)
        return ok.take_error();
    RatesWithInterval out;
    out.mean = out.low = out.high = rates_over(scene, present, seeds);
    const auto l = cholesky(fit.covariance);
    if (l.empty() || draws < 2)
        return out;
    const std::size_t stride = s.parameters.empty() ? 1 : s.parameters[0].log_slopes.size() + 1;
    std::vector<double> theta;
    for (const auto& p : s.parameters) {
        theta.push_back(p.log_intercept);
        theta.insert(theta.end(), p.log_slopes.begin(), p.log_slopes.end());
    }
    if (theta.size() != l.size())
        return out;
    RandomStream rng(seed, 0xca11b);
    std::vector<double> e, one, many;
    FillSurface drawn = s;
    for (int d = 0; d < draws; ++d) {
        std::vector<double> u(theta.size());
        for (double& v : u)
            v = rng.normal();
        std::vector<double> t = theta;
        for (std::size_t i = 0; i < t.size(); ++i)
            for (std::size_t k = 0; k <= i; ++k)
                t[i] += l[i][k] * u[k];
        write_surface(Layout{s.parameters.size(), stride}, t, drawn);
        set_values(drawn, z, scene);
        const FillRates r = rates_over(scene, present, seeds);
        e.push_back(r.empty);
        one.push_back(r.single);
        many.push_back(r.multiple);
    }
    out.low = {quantile(e, 0.025), quantile(one, 0.025), quantile(many, 0.025)};
    out.high = {quantile(e, 0.975), quantile(one, 0.975), quantile(many, 0.975)};
    return out;
}

} // namespace sowsim::analytic
