// Read-outs: energies, snapshots, contact listing, and the energy-balance guard.
#include "force_loops.hpp"
#include "rolling_models.hpp"
#include "simulation_impl.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::dem {

namespace {
std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}
// Normal Hertz energy (8/15) E* sqrt(R*) d^(5/2) plus the tangential spring 1/2 k_t |s|^2.
double contact_energy(const detail::PairParams& p, double reff, double delta, const double* h) {
    const double sqrt_rd = std::sqrt(reff * delta);
    const double kt = 8.0 * p.g_eff * sqrt_rd;
    const double s2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
    return (8.0 / 15.0) * p.e_eff * sqrt_rd * delta * delta + 0.5 * kt * s2;
}
} // namespace

Energies Simulation::Impl::energies() const {
    Energies e;
    const Vec3 g = config.gravity_m_s2;
    for (std::size_t i = 0; i < el.size(); ++i) {
        if (el.owner[i] >= 0 || bodies[el.body_id[i]].kind == BodyKind::none)
            continue;
        const double m = el.mass[i];
        e.translational_j +=
            0.5 * m * (el.vx[i] * el.vx[i] + el.vy[i] * el.vy[i] + el.vz[i] * el.vz[i]);
        e.rotational_j += 0.5 * (el.wx[i] * el.wx[i] + el.wy[i] * el.wy[i] + el.wz[i] * el.wz[i]) /
                          el.inv_inertia[i];
        e.gravitational_j -= m * (g.x() * el.x[i] + g.y() * el.y[i] + g.z() * el.z[i]);
    }
    for (std::size_t c = 0; c < cl.size(); ++c) {
        if (bodies[cl.body_id[c]].kind == BodyKind::none)
            continue;
        const double m = cl.mass[c];
        e.translational_j +=
            0.5 * m * (cl.vx[c] * cl.vx[c] + cl.vy[c] * cl.vy[c] + cl.vz[c] * cl.vz[c]);
        e.rotational_j += 0.5 * (cl.wx[c] * cl.lx[c] + cl.wy[c] * cl.ly[c] + cl.wz[c] * cl.lz[c]);
        e.gravitational_j -= m * (g.x() * cl.x[c] + g.y() * cl.y[c] + g.z() * cl.z[c]);
    }
    if (nbrs.row_start.size() == el.size() + 1 && !pair_params.empty()) {
        const std::size_t hs = static_cast<std::size_t>(history_stride);
        const std::size_t nm = materials.size();
        for (std::size_t i = 0; i < el.size(); ++i)
            for (std::uint32_t k = nbrs.row_start[i]; k < nbrs.row_start[i + 1]; ++k) {
                const std::uint32_t j = nbrs.nbr[k];
                const double dx = el.x[i] - el.x[j], dy = el.y[i] - el.y[j], dz = el.z[i] - el.z[j];
                const double rs = el.radius[i] + el.radius[j];
                const double delta = rs - std::sqrt(dx * dx + dy * dy + dz * dz);
                if (delta <= 0.0)
                    continue;
                e.elastic_j +=
                    contact_energy(pair_params[el.material[i] * nm + el.material[j]],
                                   el.radius[i] * el.radius[j] / rs, delta, &nbrs.hist[k * hs]);
            }
        for (std::size_t i = 0; i + 1 < wcon.ws_start.size() && i < el.size(); ++i)
            for (std::uint32_t s = wcon.ws_start[i]; s < wcon.ws_start[i + 1]; ++s) {
                if (wcon.ws_key[s] == detail::kEmptyWallKey || !(wcon.ws_delta[s] > 0.0))
                    continue;
                const auto w = static_cast<std::size_t>(wcon.ws_key[s] >> 40);
                e.elastic_j +=
                    contact_energy(pair_params[el.material[i] * nm + walls[w].material],
                                   el.radius[i], wcon.ws_delta[s], &wcon.ws_hist[s * hs]);
            }
    }
    return e;
}

Energies Simulation::energies() const {
    return impl_->energies();
}

ParticleSnapshot Simulation::Impl::snapshot() const {
    ParticleSnapshot s;
    for (std::uint32_t id = 0; id < bodies.size(); ++id) {
        const BodySlot b = bodies[id];
        if (b.kind == BodyKind::none)
            continue;
        s.id.push_back(id);
        if (b.kind == BodyKind::single) {
            const auto i = b.slot;
            s.clump_template.push_back(-1);
            s.material.push_back(el.material[i]);
            s.radius_m.push_back(el.radius[i]);
            s.x.push_back(el.x[i]);
            s.y.push_back(el.y[i]);
            s.z.push_back(el.z[i]);
            s.vx.push_back(el.vx[i]);
            s.vy.push_back(el.vy[i]);
            s.vz.push_back(el.vz[i]);
            s.wx.push_back(el.wx[i]);
            s.wy.push_back(el.wy[i]);
            s.wz.push_back(el.wz[i]);
            s.qw.push_back(1.0);
            s.qx.push_back(0.0);
            s.qy.push_back(0.0);
            s.qz.push_back(0.0);
        } else {
            const auto c = b.slot;
            s.clump_template.push_back(static_cast<std::int32_t>(cl.tmpl[c]));
            s.material.push_back(cl.material[c]);
            s.radius_m.push_back(templates[cl.tmpl[c]].bounding_radius_m());
            s.x.push_back(cl.x[c]);
            s.y.push_back(cl.y[c]);
            s.z.push_back(cl.z[c]);
            s.vx.push_back(cl.vx[c]);
            s.vy.push_back(cl.vy[c]);
            s.vz.push_back(cl.vz[c]);
            s.wx.push_back(cl.wx[c]);
            s.wy.push_back(cl.wy[c]);
            s.wz.push_back(cl.wz[c]);
            s.qw.push_back(cl.qw[c]);
            s.qx.push_back(cl.qx[c]);
            s.qy.push_back(cl.qy[c]);
            s.qz.push_back(cl.qz[c]);
        }
    }
    return s;
}

ParticleSnapshot Simulation::snapshot() const {
    return impl_->snapshot();
}

std::size_t Simulation::contact_count() const {
    return static_cast<std::size_t>(impl_->loads.touching);
}

namespace {

bool element_alive(const Simulation::Impl& im, std::size_t i) {
    return im.bodies[im.el.body_id[i]].kind != BodyKind::none;
}

// What a pair and a wall contact report alike: body a, where and along which normal, the overlap,
// the forces out of the contact law and the history it started from.
ContactInfo contact_info(std::uint32_t body_a, const Vec3& point_m, const Vec3& normal,
                         const detail::ContactIn& in, const detail::ContactOut& o,
                         const Vec3& s_before) {
    ContactInfo c;
    c.a = BodyId{body_a};
    c.point_m = point_m;
    c.normal = normal;
    c.overlap_m = in.delta;
    c.normal_force_n = o.fn;
    c.force_on_a_n = Vec3(o.force_i.x, o.force_i.y, o.force_i.z);
    c.tangential_displacement_m = s_before;
    return c;
}

// The touching pair (i, neighbour entry k): forces from the stored history, which stays as it is.
void add_pair_contact(const Simulation::Impl& im, std::size_t i, std::uint32_t k,
                      std::vector<ContactInfo>& out) {
    const auto& el = im.el;
    const std::size_t hs = static_cast<std::size_t>(im.history_stride);
    const std::size_t nm = im.materials.size();
    const std::uint32_t j = im.nbrs.nbr[k];
    const Vec3 d(el.x[i] - el.x[j], el.y[i] - el.y[j], el.z[i] - el.z[j]);
    const double rs = el.radius[i] + el.radius[j];
    const double r = d.norm();
    if (r >= rs)
        return;
    detail::ContactIn in;
    const Vec3 nn = d / r;
    in.n = detail::d3(nn);
    in.delta = rs - r;
    in.reff = el.radius[i] * el.radius[j] / rs;
    in.meff = el.mass[i] * el.mass[j] / (el.mass[i] + el.mass[j]);
    in.ci = el.radius[i] - im.rt.lever_overlap_share * in.delta;
    in.cj = el.radius[j] - im.rt.lever_overlap_share * in.delta;
    in.vrel = {el.vx[i] - el.vx[j], el.vy[i] - el.vy[j], el.vz[i] - el.vz[j]};
    in.wi = {el.wx[i], el.wy[i], el.wz[i]};
    in.wj = {el.wx[j], el.wy[j], el.wz[j]};
    in.li = in.lj = in.ir = 0.0;
    double hcopy[8];
    for (std::size_t q = 0; q < hs; ++q)
        hcopy[q] = im.nbrs.hist[k * hs + q];
    const Vec3 s_before(hcopy[0], hcopy[1], hcopy[2]);
    detail::ContactOut o;
    detail::hertz_mindlin<detail::Rolling_none, false>(
        im.pair_params[el.material[i] * nm + el.material[j]], im.rt, 0.0, in, hcopy, o);
    ContactInfo c = contact_info(el.body_id[i], Vec3(el.x[i], el.y[i], el.z[i]) - in.ci * nn, nn,
                                 in, o, s_before);
    c.b = BodyId{el.body_id[j]};
    out.push_back(c);
}

// Element i's contacts with wall candidate k (the wall's frame), into sc.
void surface_contacts(const Simulation::Impl& im, std::size_t i, std::uint32_t k, const Vec3& xb,
                      std::vector<geometry::SurfaceContact>& sc) {
    const auto& wall = im.walls[im.wcon.wc_wall[k]];
    const double r = im.el.radius[i];
    sc.clear();
    switch (wall.kind) {
    case detail::WallKind::plane:
        wall.plane.contacts(xb, r, sc);
        break;
    case detail::WallKind::cylinder:
        wall.cylinder.contacts(xb, r, sc);
        break;
    case detail::WallKind::mesh:
        geometry::sphere_mesh_contacts(
            wall.mesh,
            std::span<const std::uint32_t>(im.wcon.wc_tris.data() + im.wcon.wc_tri_start[k],
                                           im.wcon.wc_tri_start[k + 1] - im.wcon.wc_tri_start[k]),
            xb, r, sc);
        break;
    }
}

// One contact s of element i with wall w (posed by pose): forces from the slot holding its key's
// history (none: zero history).
void add_wall_contact(const Simulation::Impl& im, std::size_t i, std::uint32_t w,
                      const geometry::Pose& pose, const geometry::SurfaceContact& s,
                      std::vector<ContactInfo>& out) {
    const auto& el = im.el;
    const auto& wall = im.walls[w];
    const std::size_t hs = static_cast<std::size_t>(im.history_stride);
    const std::size_t nm = im.materials.size();
    const Vec3 p = pose.apply(s.point);
    const Vec3 n = pose.rotate(s.normal);
    const std::uint64_t key = (static_cast<std::uint64_t>(w) << 40) | s.feature;
    double hcopy[8];
    for (std::size_t q = 0; q < hs; ++q)
        hcopy[q] = 0.0;
    for (std::uint32_t sl = im.wcon.ws_start[i]; sl < im.wcon.ws_start[i + 1]; ++sl)
        if (im.wcon.ws_key[sl] == key)
            for (std::size_t q = 0; q < hs; ++q)
                hcopy[q] = im.wcon.ws_hist[sl * hs + q];
    detail::ContactIn in;
    in.n = detail::d3(n);
    in.delta = s.overlap_m;
    in.reff = el.radius[i];
    in.meff = el.mass[i];
    in.ci = el.radius[i] - im.rt.lever_overlap_share * in.delta;
    in.cj = 0.0;
    const Vec3 vw = wall.moving ? wall.velocity_at(im.time_s(), p) : Vec3::Zero();
    in.vrel = detail::d3(Vec3(el.vx[i], el.vy[i], el.vz[i]) - vw);
    in.wi = {el.wx[i], el.wy[i], el.wz[i]};
    in.wj = {0.0, 0.0, 0.0};
    in.li = in.lj = in.ir = 0.0;
    const Vec3 s_before(hcopy[0], hcopy[1], hcopy[2]);
    detail::ContactOut o;
    detail::hertz_mindlin<detail::Rolling_none, true>(
        im.pair_params[el.material[i] * nm + wall.material], im.rt, 0.0, in, hcopy, o);
    ContactInfo c = contact_info(el.body_id[i], p, n, in, o, s_before);
    c.wall = WallIdx{w};
    out.push_back(c);
}

void add_wall_contacts(const Simulation::Impl& im, std::vector<ContactInfo>& out) {
    const auto& el = im.el;
    std::vector<geometry::SurfaceContact> sc;
    for (std::size_t i = 0; i < el.size() && i + 1 < im.wcon.wc_start.size(); ++i) {
        if (!element_alive(im, i))
            continue;
        const Vec3 xw(el.x[i], el.y[i], el.z[i]);
        for (std::uint32_t k = im.wcon.wc_start[i]; k < im.wcon.wc_start[i + 1]; ++k) {
            const std::uint32_t w = im.wcon.wc_wall[k];
            const auto& wall = im.walls[w];
            const geometry::Pose pose = wall.moving ? wall.pose_at(im.time_s()) : geometry::Pose{};
            surface_contacts(im, i, k, pose.apply_inverse(xw), sc);
            for (const auto& s : sc)
                add_wall_contact(im, i, w, pose, s, out);
        }
    }
}

} // namespace

std::vector<ContactInfo> Simulation::contacts() const {
    const auto& im = *impl_;
    std::vector<ContactInfo> out;
    if (im.nbrs.row_start.size() != im.el.size() + 1 || im.pair_params.empty())
        return out;
    for (std::size_t i = 0; i < im.el.size(); ++i) {
        if (!element_alive(im, i))
            continue;
        for (std::uint32_t k = im.nbrs.row_start[i]; k < im.nbrs.row_start[i + 1]; ++k)
            if (element_alive(im, im.nbrs.nbr[k]))
                add_pair_contact(im, i, k, out);
    }
    add_wall_contacts(im, out);
    return out;
}

Result<void> Simulation::Impl::energy_guard() {
    const Energies e = energies();
    const double total = e.total_j();
    if (!guards.primed) {
        guards.energy = total;
        guards.work = 0.0;
        guards.inserted = 0.0;
        guards.primed = true;
        return {};
    }
    const double rise = total - guards.energy - guards.work - guards.inserted;
    double mass = 0.0;
    for (std::size_t i = 0; i < el.size(); ++i)
        if (el.owner[i] < 0)
            mass += el.mass[i];
    for (std::size_t c = 0; c < cl.size(); ++c)
        mass += cl.mass[c];
    const double floor =
        1e-6 * mass * std::max(config.gravity_m_s2.norm(), 1.0) * grid.cell_size + 1e-15;
    const double scale = e.kinetic_j() + e.elastic_j + std::abs(guards.work) +
                         std::abs(guards.inserted) + guards.scale_prev;
    guards.scale_prev = e.kinetic_j() + e.elastic_j;
    const bool tripped = rise > config.guards.energy_rise_fraction * scale + floor;
    guards.energy = total;
    guards.work = 0.0;
    guards.inserted = 0.0;
    if (!tripped)
        return {};
    // name the most energetic body
    double best = -1.0;
    std::uint32_t who = 0;
    for (std::size_t i = 0; i < el.size(); ++i) {
        if (el.owner[i] >= 0)
            continue;
        const double k =
            0.5 * el.mass[i] * (el.vx[i] * el.vx[i] + el.vy[i] * el.vy[i] + el.vz[i] * el.vz[i]);
        if (k > best) {
            best = k;
            who = el.body_id[i];
        }
    }
    for (std::size_t c = 0; c < cl.size(); ++c) {
        const double k =
            0.5 * cl.mass[c] * (cl.vx[c] * cl.vx[c] + cl.vy[c] * cl.vy[c] + cl.vz[c] * cl.vz[c]);
        if (k > best) {
            best = k;
            who = cl.body_id[c];
        }
    }
    guards.last_trip = {GuardKind::energy, step, BodyId{who}, BodyId{}, WallIdx{}, rise, 0.0};
    return Error{ErrorCode::simulation_diverged,
                 "step " + std::to_string(step) + " (t = " + fmt(time_s()) +
                     " s): total energy rose by " + fmt(rise) + " J over the last " +
                     std::to_string(config.guards.energy_check_every) +
                     " steps with no source (wall work and insertion accounted); kinetic energy " +
                     fmt(e.kinetic_j()) + " J, most energetic body " + std::to_string(who) +
                     " with " + fmt(best) + " J",
                 {}};
}

} // namespace sowsim::dem
