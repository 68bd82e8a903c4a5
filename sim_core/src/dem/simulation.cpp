// Simulation: creation, set-up and state accessors. The step loop lives in step.cpp.
#include "simulation_impl.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include "sowsim/common/number_text.hpp"

namespace sowsim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

} // namespace

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

Result<Simulation> Simulation::create(const SimulationConfig& config,
                                      const MaterialTable& materials) {
    if (!(config.dt_s > 0.0) || !std::isfinite(config.dt_s))
        return Error::at(ErrorCode::invalid_value, "/dt_s", "time step must be positive");
    if (!config.domain.valid() || !config.domain.min.allFinite() || !config.domain.max.allFinite())
        return Error::at(ErrorCode::invalid_value, "/domain",
                         "domain box needs max > min on every axis");
    if (!(config.skin_m > 0.0) || !std::isfinite(config.skin_m))
        return Error::at(ErrorCode::invalid_value, "/skin_m", "neighbour skin must be positive");
    if (!(config.fast_skin.speed_quantile > 0.0 && config.fast_skin.speed_quantile <= 1.0))
        return Error::at(ErrorCode::invalid_value, "/fast_skin/speed_quantile",
                         "fast_skin.speed_quantile must lie in (0, 1]");
    if (!(config.fast_skin.max_ratio >= 1.0 && config.fast_skin.max_ratio <= 8.0))
        return Error::at(ErrorCode::invalid_value, "/fast_skin/max_ratio",
                         "fast_skin.max_ratio must lie in [1, 8]");
    if (!config.gravity_m_s2.allFinite())
        return Error::at(ErrorCode::invalid_value, "/gravity_m_s2", "gravity must be finite");
    if (config.threads < 0)
        return Error::at(ErrorCode::invalid_value, "/threads", "thread count must be >= 0");
    if (config.sample_every < 0 || config.snapshot_every < 0)
        return Error::at(ErrorCode::invalid_value, "/sample_every",
                         "sample intervals must be >= 0");
    if (!(config.guards.max_overlap_fraction > 0.0))
        return Error::at(ErrorCode::invalid_value, "/guards/max_overlap_fraction",
                         "overlap guard fraction must be positive");
    if (auto v = materials.validate(); !v)
        return v.take_error();
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    impl->materials = materials;
    return Simulation(std::move(impl));
}

// ---- set-up ------------------------------------------------------------------------------------

Result<void> Simulation::Impl::validate_material(MaterialIdx m, const char* what) const {
    if (!m.valid() || m.value >= materials.size())
        return Error::at(ErrorCode::invalid_value, std::string("/") + what + "/material",
                         std::string(what) + ": unknown material index");
    return {};
}

std::uint32_t Simulation::Impl::add_element(double radius, double mass, double inv_mass,
                                            double inv_inertia, std::uint32_t material,
                                            std::int32_t owner, std::uint32_t component,
                                            std::uint32_t body_id, const Vec3& x, const Vec3& v,
                                            const Vec3& w) {
    const std::size_t i = el.size();
    el.resize(i + 1);
    el.x[i] = x.x();
    el.y[i] = x.y();
    el.z[i] = x.z();
    el.vx[i] = v.x();
    el.vy[i] = v.y();
    el.vz[i] = v.z();
    el.wx[i] = w.x();
    el.wy[i] = w.y();
    el.wz[i] = w.z();
    el.radius[i] = radius;
    el.mass[i] = mass;
    el.inv_mass[i] = inv_mass;
    el.inv_inertia[i] = inv_inertia;
    el.rx[i] = el.ry[i] = el.rz[i] = 0.0;
    el.x0[i] = x.x();
    el.y0[i] = x.y();
    el.z0[i] = x.z();
    el.half_skin[i] = 0.5 * config.skin_m;
    el.skin_w2[i] = 1.0;
    el.fx[i] = el.fy[i] = el.fz[i] = el.tx[i] = el.ty[i] = el.tz[i] = 0.0;
    el.peak_f2[i] = 0.0;
    el.material[i] = material;
    el.owner[i] = owner;
    el.component[i] = component;
    el.body_id[i] = body_id;
    el.uid[i] = next_uid++;
    return static_cast<std::uint32_t>(i);
}

BodyId Simulation::Impl::insert_sphere_body(const SphereSpec& s) {
    const double rho = materials.material(s.material).density_kg_m3;
    const double m = rho * 4.0 / 3.0 * kPi * s.radius_m * s.radius_m * s.radius_m;
    const auto id = static_cast<std::uint32_t>(bodies.size());
    const std::uint32_t slot = add_element(
        s.radius_m, m, 1.0 / m, 1.0 / (0.4 * m * s.radius_m * s.radius_m), s.material.value, -1, 0,
        id, s.position_m, s.velocity_m_s, s.angular_velocity_rad_s);
    bodies.push_back({BodyKind::single, slot});
    ++live_bodies;
    mark_dirty();
    return BodyId{id};
}

void Simulation::Impl::update_clump_components(std::uint32_t c) {
    const Quat q(cl.qw[c], cl.qx[c], cl.qy[c], cl.qz[c]);
    update_clump_components(c, q.toRotationMatrix());
}

void Simulation::Impl::update_clump_components(std::uint32_t c, const Eigen::Matrix3d& r) {
    const ClumpSphere* spheres = templates[cl.tmpl[c]].spheres().data();
    const Vec3 x(cl.x[c], cl.y[c], cl.z[c]);
    for (std::uint32_t k = cl.elem_start[c]; k < cl.elem_start[c + 1]; ++k) {
        const std::uint32_t e = cl.elems[k];
        const Vec3 off = r * spheres[el.component[e]].offset_m;
        const Vec3 p = x + off;
        el.x[e] = p.x();
        el.y[e] = p.y();
        el.z[e] = p.z();
        el.rx[e] = off.x();
        el.ry[e] = off.y();
        el.rz[e] = off.z();
    }
    update_clump_velocities(c);
}

// After a kick the orientation is unchanged, so the world offsets the last drift stored in
// el.r* are still exact: only the velocities need the new v and w.
void Simulation::Impl::update_clump_velocities(std::uint32_t c) {
    const Vec3 v(cl.vx[c], cl.vy[c], cl.vz[c]);
    const Vec3 w(cl.wx[c], cl.wy[c], cl.wz[c]);
    for (std::uint32_t k = cl.elem_start[c]; k < cl.elem_start[c + 1]; ++k) {
        const std::uint32_t e = cl.elems[k];
        const Vec3 off(el.rx[e], el.ry[e], el.rz[e]);
        const Vec3 ve = v + w.cross(off);
        el.vx[e] = ve.x();
        el.vy[e] = ve.y();
        el.vz[e] = ve.z();
        el.wx[e] = w.x();
        el.wy[e] = w.y();
        el.wz[e] = w.z();
    }
}

BodyId Simulation::Impl::insert_clump_body(const ClumpSpec& s) {
    const ClumpTemplate& t = templates[s.clump.value];
    const double rho = materials.material(s.material).density_kg_m3;
    // Templates carry their own density-derived mass; scale by the material density ratio so a
    // template can be shared by materials of different density.
    const double m = rho * t.volume_m3();
    const Vec3 inertia = t.principal_inertia_kg_m2() * (m / t.mass_kg());
    const auto id = static_cast<std::uint32_t>(bodies.size());
    const auto c = static_cast<std::uint32_t>(cl.size());
    const Quat q = (s.orientation * t.principal_rotation()).normalized();
    cl.x.push_back(s.position_m.x());
    cl.y.push_back(s.position_m.y());
    cl.z.push_back(s.position_m.z());
    cl.vx.push_back(s.velocity_m_s.x());
    cl.vy.push_back(s.velocity_m_s.y());
    cl.vz.push_back(s.velocity_m_s.z());
    // L = R I R^T w
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Vec3 l = r * inertia.cwiseProduct(r.transpose() * s.angular_velocity_rad_s);
    cl.lx.push_back(l.x());
    cl.ly.push_back(l.y());
    cl.lz.push_back(l.z());
    cl.qw.push_back(q.w());
    cl.qx.push_back(q.x());
    cl.qy.push_back(q.y());
    cl.qz.push_back(q.z());
    cl.wx.push_back(s.angular_velocity_rad_s.x());
    cl.wy.push_back(s.angular_velocity_rad_s.y());
    cl.wz.push_back(s.angular_velocity_rad_s.z());
    for (auto* v : {&cl.fx, &cl.fy, &cl.fz, &cl.tx, &cl.ty, &cl.tz})
        v->push_back(0.0);
    cl.mass.push_back(m);
    cl.inertia_x.push_back(inertia.x());
    cl.inertia_y.push_back(inertia.y());
    cl.inertia_z.push_back(inertia.z());
    cl.tmpl.push_back(s.clump.value);
    cl.material.push_back(s.material.value);
    cl.body_id.push_back(id);
    if (cl.elem_start.empty())
        cl.elem_start.push_back(0);
    for (std::size_t k = 0; k < t.spheres().size(); ++k) {
        const std::uint32_t e =
            add_element(t.spheres()[k].radius_m, m, 0.0, 0.0, s.material.value,
                        static_cast<std::int32_t>(c), static_cast<std::uint32_t>(k), id,
                        s.position_m, s.velocity_m_s, s.angular_velocity_rad_s);
        cl.elems.push_back(e);
    }
    cl.elem_start.push_back(static_cast<std::uint32_t>(cl.elems.size()));
    update_clump_components(c);
    for (std::uint32_t k = cl.elem_start[c]; k < cl.elem_start[c + 1]; ++k) {
        const std::uint32_t e = cl.elems[k];
        el.x0[e] = el.x[e];
        el.y0[e] = el.y[e];
        el.z0[e] = el.z[e];
    }
    bodies.push_back({BodyKind::clump, c});
    ++live_bodies;
    mark_dirty();
    return BodyId{id};
}

Result<BodyId> Simulation::add_sphere(const SphereSpec& spec) {
    auto& im = *impl_;
    if (auto v = im.validate_material(spec.material, "sphere"); !v)
        return v.take_error();
    if (!(spec.radius_m > 0.0) || !std::isfinite(spec.radius_m))
        return Error::at(ErrorCode::invalid_value, "/sphere/radius_m",
                         "sphere radius must be positive");
    if (!spec.position_m.allFinite() || !spec.velocity_m_s.allFinite() ||
        !spec.angular_velocity_rad_s.allFinite())
        return Error::at(ErrorCode::invalid_value, "/sphere", "sphere state must be finite");
    if (!im.config.domain.contains(spec.position_m))
        return Error::at(ErrorCode::invalid_value, "/sphere/position_m",
                         "sphere centre (" + num4(spec.position_m.x()) + ", " +
                             num4(spec.position_m.y()) + ", " + num4(spec.position_m.z()) +
                             ") lies outside the domain box");
    const BodyId id = im.insert_sphere_body(spec);
    im.account_added_body(id);
    return id;
}

Result<TemplateIdx> Simulation::add_template(ClumpTemplate clump) {
    auto& im = *impl_;
    if (clump.spheres().empty())
        return Error::at(ErrorCode::invalid_value, "/template", "empty clump template");
    im.templates.push_back(std::move(clump));
    return TemplateIdx{static_cast<std::uint32_t>(im.templates.size() - 1)};
}

Result<BodyId> Simulation::add_clump(const ClumpSpec& spec) {
    auto& im = *impl_;
    if (auto v = im.validate_material(spec.material, "clump"); !v)
        return v.take_error();
    if (!spec.clump.valid() || spec.clump.value >= im.templates.size())
        return Error::at(ErrorCode::invalid_value, "/clump/template", "unknown clump template");
    if (!spec.position_m.allFinite() || !spec.velocity_m_s.allFinite() ||
        !spec.angular_velocity_rad_s.allFinite() || !spec.orientation.coeffs().allFinite() ||
        spec.orientation.norm() < 1e-12)
        return Error::at(ErrorCode::invalid_value, "/clump", "clump state must be finite");
    if (!im.config.domain.contains(spec.position_m))
        return Error::at(ErrorCode::invalid_value, "/clump/position_m",
                         "clump centre lies outside the domain box");
    ClumpSpec s = spec;
    s.orientation.normalize();
    const BodyId id = im.insert_clump_body(s);
    im.account_added_body(id);
    return id;
}

// A body added or removed by the caller brings or takes its kinetic and potential energy: the
// energy guard must not read it as energy created by the integration.
void Simulation::Impl::account_added_body(BodyId id, double sign) {
    const BodySlot b = bodies[id.value];
    Vec3 p, v;
    double m, rot;
    if (b.kind == BodyKind::single) {
        p = {el.x[b.slot], el.y[b.slot], el.z[b.slot]};
        v = {el.vx[b.slot], el.vy[b.slot], el.vz[b.slot]};
        m = el.mass[b.slot];
        const Vec3 w(el.wx[b.slot], el.wy[b.slot], el.wz[b.slot]);
        rot = 0.5 * w.squaredNorm() / el.inv_inertia[b.slot];
    } else if (b.kind == BodyKind::clump) {
        p = {cl.x[b.slot], cl.y[b.slot], cl.z[b.slot]};
        v = {cl.vx[b.slot], cl.vy[b.slot], cl.vz[b.slot]};
        m = cl.mass[b.slot];
        rot = 0.5 * Vec3(cl.wx[b.slot], cl.wy[b.slot], cl.wz[b.slot])
                        .dot(Vec3(cl.lx[b.slot], cl.ly[b.slot], cl.lz[b.slot]));
    } else {
        return;
    }
    guards.inserted += sign * (0.5 * m * v.squaredNorm() + rot - m * config.gravity_m_s2.dot(p));
}

bool Simulation::remove_body(BodyId id) {
    auto& im = *impl_;
    if (!alive(id))
        return false;
    // rebuild() drops the elements of bodies flagged none; until then loops skip them.
    im.account_added_body(id, -1.0);
    im.bodies[id.value].kind = BodyKind::none;
    --im.live_bodies;
    im.mark_dirty();
    return true;
}

// ---- state -------------------------------------------------------------------------------------

double Simulation::time_s() const {
    return impl_->time_s();
}
std::int64_t Simulation::step() const {
    return impl_->step;
}
const SimulationConfig& Simulation::config() const {
    return impl_->config;
}
std::size_t Simulation::body_count() const {
    return impl_->live_bodies;
}
std::size_t Simulation::sphere_count() const {
    const auto& im = *impl_;
    std::size_t n = 0;
    for (std::size_t i = 0; i < im.el.size(); ++i)
        if (im.bodies[im.el.body_id[i]].kind != BodyKind::none)
            ++n;
    return n;
}
bool Simulation::alive(BodyId id) const {
    return id.valid() && id.value < impl_->bodies.size() &&
           impl_->bodies[id.value].kind != BodyKind::none;
}
std::vector<BodyId> Simulation::body_ids() const {
    std::vector<BodyId> out;
    for (std::uint32_t i = 0; i < impl_->bodies.size(); ++i)
        if (impl_->bodies[i].kind != BodyKind::none)
            out.push_back(BodyId{i});
    return out;
}

namespace {

// One per-axis vector of a live body's state (centre, velocity, angular velocity): the single
// sphere's arrays or the clump's, at the body's slot.
using ElementAxes = std::array<detail::DVec detail::Elements::*, 3>;
using ClumpAxes = std::array<detail::DVec detail::Clumps::*, 3>;
Vec3 body_axes(const Simulation::Impl& im, BodyId id, const ElementAxes& e, const ClumpAxes& c) {
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single)
        return {(im.el.*e[0])[b.slot], (im.el.*e[1])[b.slot], (im.el.*e[2])[b.slot]};
    return {(im.cl.*c[0])[b.slot], (im.cl.*c[1])[b.slot], (im.cl.*c[2])[b.slot]};
}
using E = detail::Elements;
using C = detail::Clumps;

} // namespace

Vec3 Simulation::position(BodyId id) const {
    if (!alive(id))
        return Vec3::Constant(std::nan(""));
    return body_axes(*impl_, id, {&E::x, &E::y, &E::z}, {&C::x, &C::y, &C::z});
}
Vec3 Simulation::velocity(BodyId id) const {
    if (!alive(id))
        return Vec3::Constant(std::nan(""));
    return body_axes(*impl_, id, {&E::vx, &E::vy, &E::vz}, {&C::vx, &C::vy, &C::vz});
}
Vec3 Simulation::angular_velocity(BodyId id) const {
    if (!alive(id))
        return Vec3::Constant(std::nan(""));
    return body_axes(*impl_, id, {&E::wx, &E::wy, &E::wz}, {&C::wx, &C::wy, &C::wz});
}
Quat Simulation::orientation(BodyId id) const {
    const auto& im = *impl_;
    if (!alive(id))
        return Quat::Identity();
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single)
        return Quat::Identity();
    return Quat(im.cl.qw[b.slot], im.cl.qx[b.slot], im.cl.qy[b.slot], im.cl.qz[b.slot]);
}
Vec3 Simulation::angular_momentum(BodyId id) const {
    const auto& im = *impl_;
    if (!alive(id))
        return Vec3::Constant(std::nan(""));
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single)
        return angular_velocity(id) / im.el.inv_inertia[b.slot];
    return {im.cl.lx[b.slot], im.cl.ly[b.slot], im.cl.lz[b.slot]};
}
double Simulation::mass(BodyId id) const {
    const auto& im = *impl_;
    if (!alive(id))
        return std::nan("");
    const BodySlot b = im.bodies[id.value];
    return b.kind == BodyKind::single ? im.el.mass[b.slot] : im.cl.mass[b.slot];
}
double Simulation::radius(BodyId id) const {
    const auto& im = *impl_;
    if (!alive(id))
        return std::nan("");
    const BodySlot b = im.bodies[id.value];
    return b.kind == BodyKind::single ? im.el.radius[b.slot]
                                      : im.templates[im.cl.tmpl[b.slot]].bounding_radius_m();
}

void Simulation::set_velocity(BodyId id, const Vec3& v) {
    auto& im = *impl_;
    if (!alive(id))
        return;
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single) {
        im.el.vx[b.slot] = v.x();
        im.el.vy[b.slot] = v.y();
        im.el.vz[b.slot] = v.z();
    } else {
        im.cl.vx[b.slot] = v.x();
        im.cl.vy[b.slot] = v.y();
        im.cl.vz[b.slot] = v.z();
        im.update_clump_components(b.slot);
    }
    im.forces_valid = false;
}
void Simulation::set_angular_velocity(BodyId id, const Vec3& w) {
    auto& im = *impl_;
    if (!alive(id))
        return;
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single) {
        im.el.wx[b.slot] = w.x();
        im.el.wy[b.slot] = w.y();
        im.el.wz[b.slot] = w.z();
    } else {
        const std::uint32_t c = b.slot;
        const Quat q(im.cl.qw[c], im.cl.qx[c], im.cl.qy[c], im.cl.qz[c]);
        const Eigen::Matrix3d r = q.toRotationMatrix();
        const Vec3 inertia(im.cl.inertia_x[c], im.cl.inertia_y[c], im.cl.inertia_z[c]);
        const Vec3 l = r * inertia.cwiseProduct(r.transpose() * w);
        im.cl.lx[c] = l.x();
        im.cl.ly[c] = l.y();
        im.cl.lz[c] = l.z();
        im.cl.wx[c] = w.x();
        im.cl.wy[c] = w.y();
        im.cl.wz[c] = w.z();
        im.update_clump_components(c);
    }
    im.forces_valid = false;
}
void Simulation::set_position(BodyId id, const Vec3& p) {
    auto& im = *impl_;
    if (!alive(id))
        return;
    const BodySlot b = im.bodies[id.value];
    if (b.kind == BodyKind::single) {
        im.el.x[b.slot] = p.x();
        im.el.y[b.slot] = p.y();
        im.el.z[b.slot] = p.z();
    } else {
        im.cl.x[b.slot] = p.x();
        im.cl.y[b.slot] = p.y();
        im.cl.z[b.slot] = p.z();
        im.update_clump_components(b.slot);
    }
    im.mark_dirty();
}

double Simulation::peak_contact_force_n(BodyId id) const {
    const auto& im = *impl_;
    if (!alive(id))
        return std::nan("");
    const BodySlot b = im.bodies[id.value];
    double pk = 0.0;
    if (b.kind == BodyKind::single)
        pk = im.el.peak_f2[b.slot];
    else
        for (std::uint32_t k = im.cl.elem_start[b.slot]; k < im.cl.elem_start[b.slot + 1]; ++k)
            pk = std::max(pk, im.el.peak_f2[im.cl.elems[k]]);
    return std::sqrt(pk);
}

const Timings& Simulation::timings() const {
    return impl_->timings;
}
void Simulation::reset_timings() {
    impl_->timings = Timings{};
}
GuardTrip Simulation::last_guard_trip() const {
    return impl_->guards.last_trip;
}

const char* to_string(GuardKind kind) {
    switch (kind) {
    case GuardKind::none:
        return "none";
    case GuardKind::overlap:
        return "overlap";
    case GuardKind::non_finite:
        return "non_finite";
    case GuardKind::energy:
        return "energy";
    case GuardKind::escape:
        return "escape";
    case GuardKind::wall_slots:
        return "wall_slots";
    }
    return "unknown";
}

InserterStatus Simulation::inserter_status(InserterIdx i) const {
    if (!i.valid() || i.value >= impl_->flow.inserters.size())
        return {};
    return impl_->flow.inserters[i.value].status;
}
RemovalStatus Simulation::removal_status(RegionIdx r) const {
    if (!r.valid() || r.value >= impl_->flow.removals.size())
        return {};
    return impl_->flow.removals[r.value].status;
}

} // namespace sowsim::dem
