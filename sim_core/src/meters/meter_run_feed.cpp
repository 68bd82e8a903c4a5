// Top-up insertion: seeds dropped into the seed source until the seed region holds the declared
// layer again, each at a place of the source with room for the largest seed and at a uniform
// orientation, from the run's insertion stream.
#include "meter_run_state.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;

// Seeds near enough to the source that a new one could overlap them.
std::vector<std::pair<Vec3, double>> occupied_near_source(const MeterRun& r) {
    std::vector<std::pair<Vec3, double>> occupied;
    const double grow = r.seeds.largest_bounding_radius_m;
    for (dem::BodyId id : r.sim.body_ids()) {
        const Vec3 p = r.sim.position(id);
        const double rad = r.sim.radius(id);
        dem::Box grown{r.geo.seed_source.min - Vec3::Constant(rad + grow),
                       r.geo.seed_source.max + Vec3::Constant(rad + grow)};
        if (grown.contains(p))
            occupied.push_back({p, rad});
    }
    return occupied;
}

// Whether a seed of bounding radius `room` at p clears every occupied sphere.
bool is_free(const std::vector<std::pair<Vec3, double>>& occupied, const Vec3& p, double room) {
    for (const auto& [q, rq] : occupied)
        if ((p - q).squaredNorm() < (room + rq) * (room + rq))
            return false;
    return true;
}

// A try's seed centre from three uniforms: in the box shrunk by the largest seed, or, where the
// geometry gives a ring sector, area-uniform in it at the shrunk box's heights. Either way three
// draws, so a one-box source's stream and points are what they were.
Vec3 source_point(const MeterGeometry& geo, double room, RandomStream& irng) {
    const dem::Box& source = geo.seed_source;
    double u[3];
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
        u[k] = irng.uniform();
        const double lo = source.min[k] + room, hi = source.max[k] - room;
        p[k] = lo + (hi - lo) * u[k];
    }
    if (!geo.seed_source_sector)
        return p;
    const MeterGeometry::SourceSector& s = *geo.seed_source_sector;
    const double r_lo2 = s.r_min_m * s.r_min_m, r_hi2 = s.r_max_m * s.r_max_m;
    const double r = std::sqrt(r_lo2 + u[0] * (r_hi2 - r_lo2));
    const double a = s.a_min_rad + u[1] * (s.a_max_rad - s.a_min_rad);
    return Vec3(r * std::cos(a), r * std::sin(a), p.z());
}

Result<dem::BodyId> add_seed(MeterRun& r, int v, const Vec3& p, const dem::Quat& q) {
    const auto& var = r.seeds.variants[static_cast<std::size_t>(v)];
    if (var.plain_sphere && !r.b.class_materials.empty()) {
        dem::SphereSpec spec;
        spec.radius_m = var.sphere_radius_m;
        spec.material = r.b.class_materials[static_cast<std::size_t>(var.class_index)];
        spec.position_m = p;
        return r.sim.add_sphere(spec);
    }
    dem::ClumpSpec spec;
    spec.clump = r.b.templates[static_cast<std::size_t>(v)];
    spec.material = r.b.seed_material;
    spec.position_m = p;
    spec.orientation = q.normalized();
    return r.sim.add_clump(spec);
}

} // namespace

int seeds_in(const dem::Simulation& sim, const dem::Box& box) {
    int n = 0;
    for (dem::BodyId id : sim.body_ids())
        if (box.contains(sim.position(id)))
            ++n;
    return n;
}

// Each try draws a size and a place in the source; the place is taken when the largest seed would
// fit there, so whether a try succeeds does not depend on the size drawn and the inserted seeds
// keep the sizes' drawn shares. (Testing each try with its own size inserted the small sizes,
// which fit more gaps, at up to 1.7 times their share; keeping a drawn size until a place was
// found for it stalled the feed behind a large seed in a crowded box.)
Result<void> top_up(MeterRun& r) {
    int want = r.geo.seeds_to_keep - seeds_in(r.sim, r.geo.seed_region);
    if (want <= 0)
        return {};
    std::vector<std::pair<Vec3, double>> occupied = occupied_near_source(r);
    RandomStream& irng = r.feed.irng;
    const double room = r.seeds.largest_bounding_radius_m;
    for (int attempts = 0; want > 0 && attempts < 20 * want; ++attempts) {
        const int v = r.seeds.pick(irng);
        const auto& var = r.seeds.variants[static_cast<std::size_t>(v)];
        const double rad = var.clump.bounding_radius_m();
        const Vec3 p = source_point(r.geo, room, irng);
        // Orientation uniform on SO(3) (Shoemake 1992); drawn for every try so the stream's
        // position does not depend on which tries were free.
        const double u1 = irng.uniform(), u2 = irng.uniform(), u3 = irng.uniform();
        if (!is_free(occupied, p, room))
            continue;
        const dem::Quat q(
            std::sqrt(u1) * std::cos(2 * pi * u3), std::sqrt(1 - u1) * std::sin(2 * pi * u2),
            std::sqrt(1 - u1) * std::cos(2 * pi * u2), std::sqrt(u1) * std::sin(2 * pi * u3));
        Result<dem::BodyId> id = add_seed(r, v, p, q);
        if (!id)
            return id.take_error();
        if (r.setup.fall_in_dem)
            r.feed.touch_radius[id.value().value] = var.plain_sphere ? var.sphere_radius_m : rad;
        occupied.push_back({p, rad});
        ++r.rec.seeds_inserted;
        --want;
    }
    return {};
}

} // namespace sowsim::meters::detail
