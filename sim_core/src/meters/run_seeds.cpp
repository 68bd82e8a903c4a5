#include "run_seeds.hpp"

#include "sowsim/meters/one_sphere_seed.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::meters {

const char* to_string(OneSphereRule rule) {
    switch (rule) {
    case OneSphereRule::volume_equivalent:
        return "volume_equivalent";
    case OneSphereRule::arithmetic_mean_diameter:
        return "arithmetic_mean_diameter";
    case OneSphereRule::thickness_clump:
        return "thickness_clump";
    }
    return "volume_equivalent";
}

std::string describe(OneSphereRule rule) {
    switch (rule) {
    case OneSphereRule::volume_equivalent:
        return "volume-equivalent sphere";
    case OneSphereRule::arithmetic_mean_diameter:
        return "sphere of the seed's arithmetic mean diameter (L + W + T) / 3 (Mohsenin 1986), "
               "mass kept";
    case OneSphereRule::thickness_clump:
        return "clump of spheres of the seed's thickness T spanning its length (2) or its "
               "length and width (3: a pair across the width at the crown, one at the tip), so "
               "it is T thick wherever it is touched; its volume is the spheres' union, below "
               "the seed's; mass kept";
    }
    return "volume-equivalent sphere";
}

double one_sphere_diameter_m(OneSphereRule rule, SeedShape shape, const SeedSize& size) {
    switch (rule) {
    case OneSphereRule::volume_equivalent:
        if (auto fit = fit_seed_clump(shape, size, 1))
            return 2.0 * fit.value().spheres.front().radius_m;
        return 0.0;
    case OneSphereRule::arithmetic_mean_diameter:
        if (!(size.thickness_m > 0.0) || !(size.width_m >= size.thickness_m) ||
            !(size.length_m >= size.width_m))
            return 0.0;
        return (size.length_m + size.width_m + size.thickness_m) / 3.0;
    case OneSphereRule::thickness_clump:
        if (auto fit = fit_thickness_clump(shape, size, 3))
            return 2.0 * fit.value().spheres.front().radius_m;
        return 0.0;
    }
    return 0.0;
}

} // namespace sowsim::meters

namespace sowsim::meters::detail {
namespace {

double truncated_normal(RandomStream& rng, const analytic::SizeDistribution& d) {
    if (!(d.sd > 0.0))
        return d.mean;
    const double lo = std::max(d.mean - 3.0 * d.sd, 0.3 * d.mean), hi = d.mean + 3.0 * d.sd;
    for (int k = 0; k < 64; ++k) {
        const double x = rng.normal(d.mean, d.sd);
        if (x >= lo && x <= hi)
            return x;
    }
    return d.mean;
}

bool is_count_error(const Error& e) {
    return !e.fields.empty() && e.fields.front().path == "/spheres";
}

// A seed drawn thinner than `spheres` spheres can fill (spheres no larger than T/2 leave holes
// in a wide, thin seed another seed's sphere could slip into): the thinnest T' in (T, W] at which
// the count meets the fit's tolerances, and its clump; L and W are kept. Stepped up from T, then
// bisected, because near T = W a count can fail again (the layout turns to one row, overfilled).
Result<SeedClumpFit> fit_thickened(SeedShape shape, SeedSize& size, int spheres) {
    const double step = 0.05 * size.thickness_m;
    double lo = size.thickness_m, hi = lo;
    Result<SeedClumpFit> hi_fit = fit_seed_clump(shape, size, spheres);
    while (!hi_fit && hi < size.width_m) {
        lo = hi;
        hi = std::min(hi + step, size.width_m);
        SeedSize s = size;
        s.thickness_m = hi;
        hi_fit = fit_seed_clump(shape, s, spheres);
    }
    if (!hi_fit)
        return hi_fit;
    for (int it = 0; it < 8; ++it) {
        SeedSize mid = size;
        mid.thickness_m = 0.5 * (lo + hi);
        if (auto f = fit_seed_clump(shape, mid, spheres)) {
            hi = mid.thickness_m;
            hi_fit = std::move(f);
        } else {
            lo = mid.thickness_m;
        }
    }
    size.thickness_m = hi;
    return hi_fit;
}

} // namespace

int SeedTemplates::pick(RandomStream& rng) const {
    const double u = rng.uniform();
    int c = 0;
    while (c + 1 < static_cast<int>(class_cumulative_weight.size()) &&
           u >= class_cumulative_weight[static_cast<std::size_t>(c)])
        ++c;
    const int v = std::min(per_class - 1, static_cast<int>(rng.uniform() * per_class));
    return c * per_class + v;
}

Result<SeedTemplates> make_seed_templates(const analytic::SeedPopulation& population, int spheres,
                                          int variants, RandomStream& rng, bool thicken_thin_seeds,
                                          int max_spheres, OneSphereRule one_sphere_rule) {
    if (population.classes.empty())
        return Error::at(ErrorCode::invalid_value, "/scene/seeds", "no seed class");
    if (variants < 1 || spheres < 1)
        return Error{ErrorCode::invalid_value, "seed variants and spheres must be >= 1", {}};
    SeedTemplates t;
    t.per_class = variants;
    const bool thickness_clump =
        one_sphere_rule == OneSphereRule::thickness_clump && thickness_clump_spheres(spheres);
    t.plain_spheres = spheres == 1;
    double wsum = 0.0;
    for (const auto& c : population.classes)
        wsum += std::max(c.weight, 0.0);
    if (!(wsum > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds", "class weights sum to zero");
    double acc = 0.0, mass_acc = 0.0;
    t.smallest_sphere_m = 1e9;
    for (std::size_t ci = 0; ci < population.classes.size(); ++ci) {
        const auto& c = population.classes[ci];
        acc += std::max(c.weight, 0.0) / wsum;
        t.class_cumulative_weight.push_back(ci + 1 == population.classes.size() ? 1.0 : acc);
        const SeedShape shape = shape_of_class(c.name);
        {
            double m[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
            std::sort(m, m + 3, [](double a, double b) { return a > b; });
            auto mean_fit = fit_seed_clump(shape, {m[0] * 1e-3, m[1] * 1e-3, m[2] * 1e-3}, 1);
            t.class_names.push_back(c.name);
            t.class_implied_density_kg_m3.push_back(
                mean_fit ? c.mass_g.mean * 1e-3 / mean_fit.value().shape_volume_m3 : 0.0);
        }
        double class_mass = 0.0, class_volume = 0.0;
        for (int v = 0; v < variants; ++v) {
            double s[3] = {truncated_normal(rng, c.length_mm), truncated_normal(rng, c.width_mm),
                           truncated_normal(rng, c.thickness_mm)};
            std::sort(s, s + 3, [](double a, double b) { return a > b; });
            SeedSize size{s[0] * 1e-3, s[1] * 1e-3, s[2] * 1e-3};
            const double mass = truncated_normal(rng, c.mass_g) * 1e-3;
            const double drawn_thickness_m = size.thickness_m;
            const int cap = std::max(spheres, max_spheres);
            auto fit = thickness_clump ? fit_thickness_clump(shape, size, spheres)
                       : spheres > 1 && cap > spheres
                           ? fit_seed_clump_near(shape, size, spheres, cap)
                           : fit_seed_clump(shape, size, spheres);
            if (!fit && thicken_thin_seeds && spheres > 1 && is_count_error(fit.error()))
                if (auto thick = fit_thickened(shape, size, cap))
                    fit = std::move(thick);
            if (!fit)
                return Error{fit.error().code, "seed class " + c.name + ": " + fit.error().message,
                             fit.error().fields};
            if (t.plain_spheres && one_sphere_rule != OneSphereRule::volume_equivalent) {
                const double r = 0.5 * one_sphere_diameter_m(one_sphere_rule, shape, size);
                fit.value().spheres = {{dem::Vec3::Zero(), r}};
                fit.value().clump_volume_m3 = 4.0 / 3.0 * std::numbers::pi * r * r * r;
            }
            const double vol = fit.value().clump_volume_m3;
            if (!(vol > 0.0) || !(mass > 0.0))
                return Error{ErrorCode::invalid_value,
                             "seed class " + c.name + ": clump volume or mass not positive",
                             {}};
            auto clump = dem::ClumpTemplate::create(fit.value().spheres, mass / vol);
            if (!clump)
                return clump.take_error();
            SeedVariant sv{
                static_cast<int>(ci),    shape, size, mass, mass / vol, fit.value().shape_volume_m3,
                std::move(clump.value())};
            sv.drawn_thickness_m = drawn_thickness_m;
            sv.spheres = static_cast<int>(sv.clump.spheres().size());
            t.min_spheres = t.variants.empty() ? sv.spheres : std::min(t.min_spheres, sv.spheres);
            t.max_spheres = std::max(t.max_spheres, sv.spheres);
            if (size.thickness_m > drawn_thickness_m) {
                ++t.thickened;
                t.largest_thickening_m =
                    std::max(t.largest_thickening_m, size.thickness_m - drawn_thickness_m);
            }
            t.smallest_sphere_m = std::min(t.smallest_sphere_m, sv.clump.min_radius_m());
            t.largest_bounding_radius_m =
                std::max(t.largest_bounding_radius_m, sv.clump.bounding_radius_m());
            if (t.plain_spheres) {
                sv.plain_sphere = true;
                sv.sphere_radius_m = sv.clump.min_radius_m();
                class_volume += 4.0 / 3.0 * std::numbers::pi * std::pow(sv.sphere_radius_m, 3);
            }
            class_mass += mass;
            t.variants.push_back(std::move(sv));
        }
        if (t.plain_spheres) {
            const double rho = class_mass / class_volume;
            t.class_density_kg_m3.push_back(rho);
            for (int v = 0; v < variants; ++v)
                t.variants[t.variants.size() - static_cast<std::size_t>(variants) +
                           static_cast<std::size_t>(v)]
                    .density_kg_m3 = rho;
        }
        mass_acc += std::max(c.weight, 0.0) / wsum * class_mass / variants;
    }
    t.mean_mass_kg = mass_acc;
    return t;
}

} // namespace sowsim::meters::detail
