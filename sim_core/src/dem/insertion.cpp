// Inserters (random non-overlapping placement at a rate) and removal regions.
#include "simulation_impl.hpp"
#include "sowsim/geometry/mesh_contact.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace sowsim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

Quat random_rotation(RandomStream& rng) {
    // uniform on SO(3): a normalised 4-vector of standard normals
    Quat q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    const double n = q.norm();
    return n > 1e-12 ? Quat(q.coeffs() / n) : Quat::Identity();
}
} // namespace

Result<InserterIdx> Simulation::add_inserter(const InserterConfig& config) {
    auto& im = *impl_;
    if (!config.region.valid())
        return Error::at(ErrorCode::invalid_value, "/inserter/region",
                         "inserter region needs max > min on every axis");
    if (!(config.rate > 0.0) || !std::isfinite(config.rate))
        return Error::at(ErrorCode::invalid_value, "/inserter/rate",
                         "insertion rate must be positive");
    if (!(config.interval_s > 0.0))
        return Error::at(ErrorCode::invalid_value, "/inserter/interval_s",
                         "insertion interval must be positive");
    if (auto v = im.validate_material(config.material, "inserter"); !v)
        return v.take_error();
    if (config.clump) {
        if (!config.clump->valid() || config.clump->value >= im.templates.size())
            return Error::at(ErrorCode::invalid_value, "/inserter/clump", "unknown clump template");
    } else if (!config.diameters.valid()) {
        return Error::at(ErrorCode::invalid_value, "/inserter/diameters",
                         "invalid size distribution");
    }
    if (config.max_attempts < 1)
        return Error::at(ErrorCode::invalid_value, "/inserter/max_attempts",
                         "max_attempts must be >= 1");
    detail::InserterState s;
    s.config = config;
    s.next_time_s = std::max(config.start_s, im.time_s());
    s.rng = RandomStream(config.seed, 0x1a5e77e5ULL + im.flow.inserters.size());
    im.flow.inserters.push_back(std::move(s));
    return InserterIdx{static_cast<std::uint32_t>(im.flow.inserters.size() - 1)};
}

Result<RegionIdx> Simulation::add_removal_region(const RemovalRegionConfig& config) {
    auto& im = *impl_;
    if (!config.region.valid())
        return Error::at(ErrorCode::invalid_value, "/removal/region",
                         "removal region needs max > min on every axis");
    im.flow.removals.push_back({config, {}});
    im.need_rebuild = true;
    return RegionIdx{static_cast<std::uint32_t>(im.flow.removals.size() - 1)};
}

bool Simulation::Impl::overlaps_existing(const Vec3& c, double r, const std::vector<Vec3>& batch_c,
                                         const std::vector<double>& batch_r) const {
    for (std::size_t k = 0; k < batch_c.size(); ++k)
        if ((batch_c[k] - c).squaredNorm() < (r + batch_r[k]) * (r + batch_r[k]))
            return true;
    auto hit = [&](std::size_t j) {
        if (bodies[el.body_id[j]].kind == BodyKind::none)
            return false;
        const double dx = el.x[j] - c.x(), dy = el.y[j] - c.y(), dz = el.z[j] - c.z();
        const double rr = r + el.radius[j];
        return dx * dx + dy * dy + dz * dz < rr * rr;
    };
    const std::size_t binned =
        grid.cell_start.empty() ? 0 : std::min(grid.elem_cell.size(), el.size());
    if (binned > 0 && grid.cell_order.size() == binned) {
        // elements moved less than skin/2 since binning, so search that much further
        const double reach = r + grid.r_max + config.skin_m;
        int lo[3], hi[3];
        const int nn[3] = {grid.nx, grid.ny, grid.nz};
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::clamp(
                static_cast<int>(std::floor((c[a] - reach - grid.origin[a]) * grid.inv_cell[a])), 0,
                nn[a] - 1);
            hi[a] = std::clamp(
                static_cast<int>(std::floor((c[a] + reach - grid.origin[a]) * grid.inv_cell[a])), 0,
                nn[a] - 1);
        }
        for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y)
                for (int x = lo[0]; x <= hi[0]; ++x) {
                    const std::size_t cell =
                        (static_cast<std::size_t>(z) * grid.ny + y) * grid.nx + x;
                    for (std::uint32_t k = grid.cell_start[cell]; k < grid.cell_start[cell + 1];
                         ++k)
                        if (hit(grid.cell_order[k]))
                            return true;
                }
        for (std::size_t j = binned; j < el.size(); ++j)
            if (hit(j))
                return true;
        return false;
    }
    for (std::size_t j = 0; j < el.size(); ++j)
        if (hit(j))
            return true;
    return false;
}

namespace {

// Whether the inserter still owes a body at `elapsed` seconds since its start: under its count
// limit and behind its rate (particles, or mass, per second).
bool body_owed(const detail::InserterState& ins, double elapsed) {
    const auto& c = ins.config;
    if (c.max_count >= 0 && ins.status.inserted >= c.max_count)
        return false;
    if (c.unit == RateUnit::particles_per_s) {
        const auto owed = static_cast<std::int64_t>(std::floor(c.rate * elapsed + 1e-9)) + 1;
        return ins.status.inserted < owed;
    }
    return ins.status.inserted_mass_kg < c.rate * elapsed;
}

// A body drawn for insertion: its component spheres about the centre (world orientation).
struct DrawnBody {
    double r_body = 0.0;
    std::vector<ClumpSphere> comps;
    Quat q = Quat::Identity();
    double mass = 0.0;
};

DrawnBody draw_body(detail::InserterState& ins, const std::vector<ClumpTemplate>& templates,
                    double rho) {
    const auto& c = ins.config;
    DrawnBody b;
    if (c.clump) {
        const ClumpTemplate& tp = templates[c.clump->value];
        if (c.random_orientation)
            b.q = random_rotation(ins.rng);
        b.r_body = tp.bounding_radius_m();
        b.mass = rho * tp.volume_m3();
        // the ClumpSpec orientation is of the given frame: compose with the principal frame
        const Eigen::Matrix3d rot = (b.q * tp.principal_rotation()).toRotationMatrix();
        for (const auto& s : tp.spheres())
            b.comps.push_back({rot * s.offset_m, s.radius_m});
    } else {
        const double d = c.diameters.sample_diameter_m(ins.rng);
        b.r_body = 0.5 * d;
        b.mass = rho * 4.0 / 3.0 * kPi * b.r_body * b.r_body * b.r_body;
        b.comps.push_back({Vec3::Zero(), b.r_body});
    }
    return b;
}

// Whether a sphere of radius r at p touches any wall at time t (a mesh: every triangle).
bool touches_wall(const std::vector<detail::Wall>& walls, const Vec3& p, double r, double t,
                  std::vector<geometry::SurfaceContact>& sc) {
    for (const auto& w : walls) {
        const Vec3 xb = w.moving ? w.pose_at(t).apply_inverse(p) : p;
        sc.clear();
        std::size_t n = 0;
        switch (w.kind) {
        case detail::WallKind::plane:
            n = w.plane.contacts(xb, r, sc);
            break;
        case detail::WallKind::cylinder:
            n = w.cylinder.contacts(xb, r, sc);
            break;
        case detail::WallKind::mesh: {
            std::vector<std::uint32_t> all(w.mesh.triangle_count());
            for (std::uint32_t k = 0; k < all.size(); ++k)
                all[k] = k;
            n = geometry::sphere_mesh_contacts(w.mesh, all, xb, r, sc);
            break;
        }
        }
        if (n > 0)
            return true;
    }
    return false;
}

// Bodies placed by the running batch (they are not elements yet).
struct InsertionBatch {
    std::vector<Vec3> centres;
    std::vector<double> radii;
};

// Up to max_attempts uniform positions in the region (shrunk by the body's radius); the first
// inside the domain where no component overlaps a body, the batch or a wall.
std::optional<Vec3> find_free_position(const Simulation::Impl& im, detail::InserterState& ins,
                                       const DrawnBody& b, const InsertionBatch& batch, double t,
                                       std::vector<geometry::SurfaceContact>& sc) {
    const auto& c = ins.config;
    Vec3 pos = Vec3::Zero();
    for (int a = 0; a < c.max_attempts; ++a) {
        for (int k = 0; k < 3; ++k) {
            const double lo = c.region.min[k] + b.r_body, hi = c.region.max[k] - b.r_body;
            pos[k] = hi > lo ? ins.rng.uniform(lo, hi) : 0.5 * (c.region.min[k] + c.region.max[k]);
        }
        if (!im.config.domain.contains(pos))
            continue;
        bool free = true;
        for (const auto& s : b.comps) {
            const Vec3 p = pos + s.offset_m;
            if (im.overlaps_existing(p, s.radius_m, batch.centres, batch.radii) ||
                touches_wall(im.walls, p, s.radius_m, t, sc)) {
                free = false;
                break;
            }
        }
        if (free)
            return pos;
    }
    return std::nullopt;
}

// The drawn body placed at pos: its velocity (the jitter drawn now), the body, the batch and the
// counters, the energy guard's inflow and the event.
void insert_drawn(Simulation::Impl& im, std::uint32_t idx, const DrawnBody& b, const Vec3& pos,
                  double t, InsertionBatch& batch) {
    auto& ins = im.flow.inserters[idx];
    const auto& c = ins.config;
    Vec3 v = c.velocity_m_s;
    if (c.velocity_jitter_m_s > 0.0)
        for (int k = 0; k < 3; ++k)
            v[k] += ins.rng.uniform(-c.velocity_jitter_m_s, c.velocity_jitter_m_s);
    BodyId id;
    if (c.clump) {
        id = im.insert_clump_body({*c.clump, c.material, pos, b.q, v, Vec3::Zero()});
    } else {
        id = im.insert_sphere_body({b.r_body, c.material, pos, v, Vec3::Zero()});
    }
    for (const auto& s : b.comps) {
        batch.centres.push_back(pos + s.offset_m);
        batch.radii.push_back(s.radius_m);
    }
    ins.status.inserted++;
    ins.status.inserted_mass_kg += b.mass;
    im.guards.inserted += 0.5 * b.mass * v.squaredNorm() - b.mass * im.config.gravity_m_s2.dot(pos);
    im.flow.pending_inserted.push_back({t, id, InserterIdx{idx}});
}

// One inserter's batch at t: the bodies owed, placed until one does not fit; then the deficit of
// a rate in particles per second. Whether it inserted any.
bool insert_batch(Simulation::Impl& im, std::uint32_t idx, double t,
                  std::vector<geometry::SurfaceContact>& sc) {
    auto& ins = im.flow.inserters[idx];
    const auto& c = ins.config;
    const double elapsed = std::min(t, c.stop_s) - c.start_s;
    InsertionBatch batch;
    ins.status.deficit = 0;
    const double rho = im.materials.material(c.material).density_kg_m3;
    bool inserted_any = false;
    for (int guard_loop = 0; guard_loop < 1000000; ++guard_loop) {
        if (!body_owed(ins, elapsed))
            break;
        const DrawnBody b = draw_body(ins, im.templates, rho);
        const std::optional<Vec3> pos = find_free_position(im, ins, b, batch, t, sc);
        if (!pos) {
            ins.status.deficit = 1;
            break;
        }
        insert_drawn(im, idx, b, *pos, t, batch);
        inserted_any = true;
    }
    // owed bodies beyond what fitted
    if (c.unit == RateUnit::particles_per_s) {
        const auto owed = static_cast<std::int64_t>(std::floor(c.rate * elapsed + 1e-9)) + 1;
        std::int64_t target = owed;
        if (c.max_count >= 0)
            target = std::min(target, c.max_count);
        ins.status.deficit = std::max<std::int64_t>(0, target - ins.status.inserted);
    }
    return inserted_any;
}

} // namespace

void Simulation::Impl::do_insertions(double t) {
    const bool forces_were_valid = forces_valid;
    bool inserted_any = false;
    std::vector<geometry::SurfaceContact> sc;
    for (std::uint32_t idx = 0; idx < flow.inserters.size(); ++idx) {
        auto& ins = flow.inserters[idx];
        if (ins.next_time_s > ins.config.stop_s || ins.next_time_s > t + 0.5 * config.dt_s)
            continue;
        inserted_any |= insert_batch(*this, idx, t, sc);
        ins.next_time_s += ins.config.interval_s;
    }
    if (inserted_any) {
        need_rebuild = true;
        forces_valid = forces_were_valid;
    }
}

} // namespace sowsim::dem
