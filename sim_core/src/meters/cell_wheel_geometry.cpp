// Convex-hull special-hole cell wheel for ginseng (devices.md §1) as DEM walls: the wheel with its
// cells (elliptical pockets, guide slots) and convex hulls, the brush wheel, the hopper holding
// the declared seed layer over the fill zone, the guard shell from the brush to the drop point,
// the pockets, zones, insertion and outlet regions. Dimensions, frame and readings:
// cell_wheel_layout.hpp; the wheel mesh: cell_wheel_rim.hpp.
#include "sowsim/meters/meter_geometry.hpp"

#include "cell_wheel_layout.hpp"
#include "cell_wheel_rim.hpp"
#include "mesh_building.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace sowsim::meters {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_facet_rad = 4.0 * pi / 180.0;
constexpr const char* wheel_material = "ABS (cell wheel, brush bristles)";
constexpr const char* housing_material = "stainless steel (meter housing)";

double wrap_2pi(double a) {
    a = std::fmod(a, 2.0 * pi);
    return a < 0.0 ? a + 2.0 * pi : a;
}

Result<geometry::TriangleMesh> brush_mesh(const detail::CellWheelLayout& L) {
    geometry::CylinderMeshSpec spec;
    spec.base_center = L.brush_axis_point - Vec3(0.0, 0.5 * L.wheel_width_m, 0.0);
    spec.axis_dir = Vec3::UnitY();
    spec.radius_m = L.brush_contact_radius_m;
    spec.length_m = L.wheel_width_m;
    spec.segments = static_cast<int>(std::ceil(2.0 * pi / max_facet_rad));
    spec.axial_divisions = 1;
    spec.cap_rings = 1;
    auto mesh = geometry::make_cylinder_mesh(spec);
    if (!mesh)
        return Error{ErrorCode::internal, "brush mesh: " + mesh.error().message, {}};
    return mesh;
}

// Upstream and downstream walls and the two side plates of the seed box.
Result<geometry::TriangleMesh> hopper_mesh(const detail::CellWheelLayout& L) {
    detail::MeshBuilder m;
    const double ys = 0.5 * L.wheel_width_m + L.side_gap_m;
    const double top = L.hopper_top_z_m;
    m.rectangle(Vec3(L.upstream_x_m, -ys, L.upstream_bottom_z_m), Vec3(0.0, 2.0 * ys, 0.0),
                Vec3(0.0, 0.0, top - L.upstream_bottom_z_m), 1, 1);
    const double zb = L.brush_axis_point.z();
    if (top > zb + 1e-3) // below the brush axle the brush itself closes the box
        m.rectangle(Vec3(L.downstream_x_m, -ys, zb), Vec3(0.0, 2.0 * ys, 0.0),
                    Vec3(0.0, 0.0, top - zb), 1, 1);
    const double x_end = std::max(L.nip_x_m, L.downstream_x_m) + 5e-3;
    const double z_low = L.hopper_low_z_m - 5e-3;
    for (const double s : {-1.0, 1.0})
        m.rectangle(Vec3(L.upstream_x_m, s * ys, z_low), Vec3(x_end - L.upstream_x_m, 0.0, 0.0),
                    Vec3(0.0, 0.0, top - z_low), 1, 1);
    return m.build("hopper");
}

// Cylindrical shell guard_gap above the rim from the brush contact to the guard end.
Result<geometry::TriangleMesh> guard_mesh(const detail::CellWheelLayout& L) {
    detail::MeshBuilder m;
    const double r = L.wheel_radius_m + L.guard_gap_m;
    const double a0 = L.phi_brush_rad, a1 = L.phi_guard_end_rad;
    const int n = std::max(1, static_cast<int>(std::ceil((a1 - a0) / max_facet_rad)));
    const double y0 = -0.5 * L.wheel_width_m, y1 = 0.5 * L.wheel_width_m;
    std::vector<std::uint32_t> lo, hi;
    for (int i = 0; i <= n; ++i) {
        const double a = a0 + (a1 - a0) * i / n;
        lo.push_back(m.vertex(Vec3(r * std::sin(a), y0, r * std::cos(a))));
        hi.push_back(m.vertex(Vec3(r * std::sin(a), y1, r * std::cos(a))));
    }
    for (int i = 0; i < n; ++i)
        m.quad(lo[i], lo[i + 1], hi[i + 1], hi[i]);
    return m.build("guard shell");
}

void add_bounds(geometry::Aabb& box, const geometry::TriangleMesh& mesh) {
    const geometry::Aabb b = mesh.bounds();
    box.add(b.lo);
    box.add(b.hi);
}

} // namespace

Result<MeterGeometry> build_cell_wheel_geometry(const scene::Scene& scene) {
    auto layout = detail::cell_wheel_layout(scene);
    if (!layout)
        return layout.error();
    const detail::CellWheelLayout& L = *layout;
    const analytic::CellWheelGeometry& g = scene.analytic.cell_wheel.geometry;
    const double R = L.wheel_radius_m;
    const double mm = 1e-3;

    detail::WheelMeshStats stats;
    auto wheel = detail::build_wheel_mesh(L, &stats);
    if (!wheel)
        return wheel.error();
    auto brush = brush_mesh(L);
    if (!brush)
        return brush.error();
    auto hopper = hopper_mesh(L);
    if (!hopper)
        return hopper.error();
    auto guard = guard_mesh(L);
    if (!guard)
        return guard.error();

    MeterGeometry out;
    auto wheel_motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitY(), L.omega_rad_s);
    auto brush_motion =
        geometry::RigidMotion::rotating(L.brush_axis_point, Vec3::UnitY(), L.brush_omega_rad_s);
    if (!wheel_motion || !brush_motion)
        return Error{ErrorCode::internal, "cell wheel: rotation could not be set up", {}};

    geometry::Aabb box;
    add_bounds(box, *wheel);
    add_bounds(box, *brush);
    add_bounds(box, *hopper);
    add_bounds(box, *guard);
    const std::size_t tri_wheel = wheel->triangle_count(), tri_brush = brush->triangle_count(),
                      tri_hopper = hopper->triangle_count(), tri_guard = guard->triangle_count();
    out.parts.push_back(
        {"wheel", PartRole::rotor, std::move(*wheel), *wheel_motion, wheel_material, std::nullopt});
    out.parts.push_back({"brush", PartRole::driven, std::move(*brush), *brush_motion,
                         wheel_material, std::nullopt});
    out.parts.push_back({"hopper", PartRole::stationary, std::move(*hopper),
                         geometry::RigidMotion::stationary(), housing_material, std::nullopt});
    out.parts.push_back({"guard", PartRole::stationary, std::move(*guard),
                         geometry::RigidMotion::stationary(), housing_material, std::nullopt});
    out.rotor_part = 0;

    // Angles are measured from the upstream hopper wall, so the zones increase in the order a
    // pocket meets them: fill start 0 < fill end < readout < release < 2 pi.
    out.rotor.point_m = Vec3::Zero();
    out.rotor.dir = Vec3::UnitY();
    out.rotor.angle_reference_dir = Vec3(std::sin(L.phi_ref_rad), 0.0, std::cos(L.phi_ref_rad));
    out.rotor.omega_rad_s = L.omega_rad_s;
    out.fill_start_rad = 0.0;
    out.fill_end_rad = L.phi_brush_rad - L.phi_ref_rad;
    out.readout_rad = L.phi_readout_rad - L.phi_ref_rad;
    out.release_rad = L.phi_release_rad - L.phi_ref_rad;

    // Pockets: a seed of the mean thickness lying on the floor of the cell.
    const double centre_depth =
        L.cell_depth_m - 0.5 * std::min(L.seed_mean_thickness_m, L.cell_depth_m);
    for (int r = 0; r < L.rows; ++r) {
        for (int k = 0; k < L.cells; ++k) {
            const double phi = L.cell_phi_rad(k);
            Pocket p;
            p.index = r * L.cells + k;
            p.row = r;
            p.part = 0;
            p.centre_m = Vec3((R - centre_depth) * std::sin(phi), L.row_centre_y_m(r),
                              (R - centre_depth) * std::cos(phi));
            p.capture_radius_m = 0.5 * L.opening_m;
            p.phase0_rad = wrap_2pi(phi - L.phi_ref_rad);
            out.pockets.push_back(p);
        }
    }

    // Seed layer: inserted just above the layer top inside the hopper, counted over the layer.
    const double margin = 0.5 * L.seed_length_m + 1.0 * mm;
    const double src_lo = L.layer_top_z_m + 1.0 * mm;
    const double src_hi = L.hopper_top_z_m - 5.0 * mm;
    const Vec3 ba = L.brush_axis_point;
    double x_right = L.downstream_x_m;
    if (src_hi < ba.z()) { // the brush arc bounds the box on the right, nearest its axle at top
        const double dz = ba.z() - src_hi;
        x_right =
            ba.x() -
            std::sqrt(std::max(0.0, L.brush_contact_radius_m * L.brush_contact_radius_m - dz * dz));
    }
    out.seed_source.min = Vec3(L.upstream_x_m + margin, -0.5 * L.wheel_width_m + margin, src_lo);
    out.seed_source.max = Vec3(x_right - margin, 0.5 * L.wheel_width_m - margin, src_hi);
    out.seed_region.min =
        Vec3(L.upstream_x_m, -0.5 * L.wheel_width_m - L.side_gap_m, L.hopper_low_z_m);
    out.seed_region.max = Vec3(L.nip_x_m, 0.5 * L.wheel_width_m + L.side_gap_m, L.layer_top_z_m);
    out.seeds_to_keep = L.seeds_to_keep;
    if (!out.seed_source.valid())
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/brush_diameter_mm",
                         "no room to insert seeds between the upstream wall and the brush");

    // Release: the wheel bottom; the outlet box just below it.
    out.drop_point_m = Vec3(0.0, 0.0, -R);
    out.travel_dir = Vec3::UnitX(); // the cell moves along -x at the bottom: backward
    const double ox = std::max(0.5 * R, 20.0 * mm);
    out.outlet.min = Vec3(-ox, -0.5 * L.wheel_width_m - 5.0 * mm, -R - 12.0 * mm);
    out.outlet.max = Vec3(ox, 0.5 * L.wheel_width_m + 5.0 * mm, -R - 2.0 * mm);
    box.add(out.outlet.min);
    box.add(out.outlet.max);
    box.add(out.seed_source.max);
    box.inflate(20.0 * mm);
    out.domain = {box.lo, box.hi};

    char clearance[32];
    std::snprintf(clearance, sizeof clearance, "%.2f", L.rim_clearance_m / mm);
    out.left_out = {
        "frame and drive chain: carry no seed; the wheel and the brush turn at prescribed speeds",
        "torsion-spring ejector: the seed falls from the open cell at the drop point and the "
        "release is taken where it enters the outlet region below it",
        "toothed plate that cleans the brush: the brush is a rigid envelope that holds no seeds",
        std::string("sprung guard plate: modelled as a rigid shell ") + clearance +
            " mm above the rim",
        std::string("brush bristle flex: the bristles are their bent-tip envelope, a rigid "
                    "cylinder ") +
            clearance + " mm above the rim",
        "seed tube, belt and the fall to the bed: the flight is the free-flight stage",
        "wheel hub and shaft: inside the wheel, no seed reaches them",
    };
    if (L.rows == 1)
        out.left_out.push_back("the machine's other two rows: one row answers the fill and "
                               "spacing question (rows = 1)");

    auto& d = out.dimensions;
    d.push_back({"wheel_radius_mm", R / mm});
    d.push_back({"row_width_mm", L.row_width_m / mm});
    d.push_back({"wheel_width_mm", L.wheel_width_m / mm});
    d.push_back({"cells", double(L.cells * L.rows)});
    d.push_back({"cell_pitch_mm", L.pitch_m / mm});
    d.push_back({"cell_web_mm", L.web_m / mm});
    d.push_back({"cell_gap_between_openings_mm", (L.pitch_m - L.opening_m) / mm});
    d.push_back({"guide_slot_length_mm", L.slot_length_m / mm});
    d.push_back({"storage_depth_mm", L.storage_depth_m / mm});
    d.push_back({"cell_opening_mm", L.opening_m / mm});
    d.push_back(
        {"guide_slot_length_closed_form_mm",
         analytic::guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, L.slot_angle_rad)});
    d.push_back({"hull_height_mm", L.hull_height_m / mm});
    d.push_back({"hull_sphere_radius_mm", L.hull_sphere_radius_m / mm});
    d.push_back({"hulls", L.has_hulls ? double(L.cells * L.rows) : 0.0});
    d.push_back({"pocket_centre_depth_mm", centre_depth / mm});
    d.push_back({"pocket_capture_radius_mm", 0.5 * L.opening_m / mm});
    d.push_back({"meter_speed_rpm", L.meter_speed_rpm});
    d.push_back({"wheel_omega_rad_s", L.omega_rad_s});
    d.push_back({"rim_speed_m_s", L.rim_speed_m_s});
    d.push_back({"brush_cut_mm", L.brush_cut_m / mm});
    d.push_back({"brush_contact_radius_mm", L.brush_contact_radius_m / mm});
    d.push_back({"brush_axis_distance_mm", L.brush_axis_distance_m / mm});
    d.push_back({"brush_omega_rad_s", L.brush_omega_rad_s});
    d.push_back({"brush_envelope_speed_ratio",
                 L.brush_omega_rad_s * L.brush_contact_radius_m / L.rim_speed_m_s});
    d.push_back({"fill_angle_deg", L.fill_angle_rad * 180.0 / pi});
    d.push_back({"readout_angle_deg", out.readout_rad * 180.0 / pi});
    d.push_back({"release_angle_deg", out.release_rad * 180.0 / pi});
    d.push_back({"guard_end_angle_deg", (L.phi_guard_end_rad - L.phi_ref_rad) * 180.0 / pi});
    d.push_back({"guard_gap_mm", L.guard_gap_m / mm});
    d.push_back({"rim_clearance_mm", L.rim_clearance_m / mm});
    d.push_back({"largest_seed_sphere_mm", L.seed_sphere_max_m / mm});
    d.push_back({"hopper_wall_gap_mm", L.hopper_gap_m / mm});
    d.push_back({"hopper_side_gap_mm", L.side_gap_m / mm});
    d.push_back({"hopper_top_mm", L.hopper_top_z_m / mm});
    d.push_back({"seed_layer_top_mm", L.layer_top_z_m / mm});
    d.push_back({"layer_volume_mm3", L.layer_volume_m3 / (mm * mm * mm)});
    d.push_back({"seed_volume_mm3", L.seed_volume_m3 / (mm * mm * mm)});
    d.push_back({"packing_fraction", L.packing_fraction});
    d.push_back({"seeds_to_keep", double(L.seeds_to_keep)});
    d.push_back({"rim_segments", double(stats.rim_segments)});
    d.push_back({"pocket_triangles", double(stats.pocket_triangles)});
    d.push_back({"hull_triangles", double(stats.hull_triangles)});
    d.push_back({"rim_triangles", double(stats.rim_triangles)});
    d.push_back({"triangles_wheel", double(tri_wheel)});
    d.push_back({"triangles_brush", double(tri_brush)});
    d.push_back({"triangles_hopper", double(tri_hopper)});
    d.push_back({"triangles_guard", double(tri_guard)});
    d.push_back({"triangles_total", double(tri_wheel + tri_brush + tri_hopper + tri_guard)});
    return out;
}

} // namespace sowsim::meters
