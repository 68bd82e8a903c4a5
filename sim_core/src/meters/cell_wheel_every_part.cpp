// The cell wheel's parts that no seed reaches, for the maximal scene (every_part.hpp): the wheel
// shaft and the brush axle through both side faces, and the plate that cleans the brush on the
// brush's far side from the wheel. Their sizes are not published (every_part_* dimensions).
#include "cell_wheel_layout.hpp"
#include "every_part.hpp"
#include "mesh_building.hpp"

#include <algorithm>

namespace sowsim::meters::detail {
namespace {

constexpr double kWheelShaftRadiusM = 10e-3;
constexpr double kBrushAxleRadiusM = 5e-3;
constexpr double kShaftStubM = 15e-3; // past each side face, to the housing's bearings
constexpr double kCleanerGapM = 1e-3; // cleaning plate off the bristle tips' circle
constexpr int kShaftSegments = 48;

} // namespace

Result<void> add_cell_wheel_every_part(const CellWheelLayout& L, MeterGeometry& out) {
    const MeterPart* wheel = find_part(out, "wheel");
    const MeterPart* hopper = find_part(out, "hopper");
    if (!wheel || !hopper)
        return Error{ErrorCode::internal, "cell wheel every_part: no wheel or hopper part", {}};
    const std::string wheel_material = wheel->material, housing_material = hopper->material;
    const geometry::RigidMotion wheel_motion = wheel->motion;
    const double half = 0.5 * L.wheel_width_m + kShaftStubM;

    // The wheel's own rotation: a shaft turning with the wheel costs what a moving mesh costs.
    auto shaft = closed_cylinder(Vec3::Zero(), Vec3::UnitY(), kWheelShaftRadiusM, -half, half,
                                 kShaftSegments, "wheel shaft");
    if (!shaft)
        return shaft.take_error();
    out.parts.push_back({"wheel_shaft", PartRole::driven, std::move(shaft.value()), wheel_motion,
                         wheel_material, std::nullopt});

    const double axle_r = std::min(kBrushAxleRadiusM, 0.3 * L.brush_contact_radius_m);
    auto axle = closed_cylinder(L.brush_axis_point, Vec3::UnitY(), axle_r, -half, half,
                                kShaftSegments, "brush axle");
    if (!axle)
        return axle.take_error();
    auto brush_turn =
        geometry::RigidMotion::rotating(L.brush_axis_point, Vec3::UnitY(), L.brush_omega_rad_s);
    if (!brush_turn)
        return brush_turn.take_error();
    out.parts.push_back({"brush_axle", PartRole::driven, std::move(axle.value()),
                         std::move(brush_turn.value()), wheel_material, std::nullopt});

    // The cleaning plate faces the brush where the bristles have left the wheel: on the line from
    // the wheel axis through the brush axle, past the tips' circle, across the brush's width.
    Vec3 n = L.brush_axis_point;
    n.y() = 0.0;
    n.normalize();
    const Vec3 t = Vec3::UnitY().cross(n);
    const double reach = L.brush_radius_m + kCleanerGapM, half_len = 0.5 * L.brush_radius_m;
    MeshBuilder plate;
    plate.rectangle(L.brush_axis_point + reach * n - half_len * t -
                        0.5 * L.wheel_width_m * Vec3::UnitY(),
                    2.0 * half_len * t, L.wheel_width_m * Vec3::UnitY(), 2, 1);
    auto plate_mesh = plate.build("brush cleaning plate");
    if (!plate_mesh)
        return plate_mesh.take_error();
    out.parts.push_back({"brush_cleaning_plate", PartRole::stationary,
                         std::move(plate_mesh.value()), geometry::RigidMotion::stationary(),
                         housing_material, std::nullopt});

    if (auto ok = replace_left_out(out, "wheel hub and shaft",
                                   "wheel hub: inside the wheel, no seed reaches it (the shaft "
                                   "through it is built, every_part_wheel_shaft_radius_mm)");
        !ok)
        return ok;
    if (auto ok = replace_left_out(out, "toothed plate that cleans the brush",
                                   "teeth of the plate that cleans the brush: the plate is built "
                                   "flat beside the bristle tips' circle, where no seed reaches");
        !ok)
        return ok;
    out.dimensions.push_back({"every_part_wheel_shaft_radius_mm", kWheelShaftRadiusM * 1e3});
    out.dimensions.push_back({"every_part_brush_axle_radius_mm", axle_r * 1e3});
    out.dimensions.push_back({"every_part_shaft_stub_mm", kShaftStubM * 1e3});
    out.dimensions.push_back({"every_part_cleaning_plate_gap_mm", kCleanerGapM * 1e3});
    return {};
}

} // namespace sowsim::meters::detail
