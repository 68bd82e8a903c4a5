// The finger spoon's parts that no seed reaches, for the maximal scene (every_part.hpp): behind
// the plate (the side away from the spoons) the drive shaft, and the housing wall that carries
// the cam groove with the groove's two walls round the rollers' path. The rollers themselves
// stay in each finger's SpringFollower. Sizes the study does not print: every_part_* dimensions.
#include "every_part.hpp"

#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::meters::detail {
namespace {

constexpr double kShaftRadiusM = 10e-3;
// The shaft ends this far behind the face: the hub joining them would be a second surface at the
// face itself.
constexpr double kShaftGapM = 1e-3;
constexpr double kShaftLengthM = 60e-3; // behind the plate, to the bearing
constexpr double kBackGapM = 3e-3;      // plate back to the groove's open side
constexpr double kGrooveDepthM = 8e-3;  // into the housing wall
constexpr double kRollerRadiusM = 5e-3; // the groove is a roller diameter wider than the travel
constexpr int kSegments = 90;           // 4 deg facets, as the builder's arcs

} // namespace

Result<void> add_finger_spoon_every_part(const scene::Scene& scene, MeterGeometry& out) {
    const RotorAxis& axis = out.rotor;
    const MeterPart& plate = out.parts[static_cast<std::size_t>(out.rotor_part)];
    const MeterPart* housing = find_part(out, "housing");
    const double back = back_of_rotor(out);
    if (!housing || back == 0.0)
        return Error{ErrorCode::internal,
                     "finger spoon every_part: no housing part, or the plate does not bound the "
                     "meter on one side",
                     {}};
    double groove_outer_m = 0.0;
    for (const auto& [name, value] : out.dimensions)
        if (name == "groove_outer_radius_mm")
            groove_outer_m = 1e-3 * value;
    const double groove_inner_m =
        1e-3 * scene.analytic.finger_spoon.geometry.cam_base_radius_mm - kRollerRadiusM;
    const double r_plate = radial_extent(axis, plate);
    if (!(groove_inner_m > kShaftRadiusM + 1e-3 &&
          groove_outer_m + kRollerRadiusM < r_plate - 1e-3))
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/cam_base_radius_mm",
                         "the cam groove's walls (" + std::to_string(groove_inner_m * 1e3) +
                             " to " + std::to_string((groove_outer_m + kRollerRadiusM) * 1e3) +
                             " mm) do not fit between the drive shaft and the plate's edge");
    const auto [lo, hi] = axial_extent(axis, plate);
    const double face = back > 0.0 ? hi : lo; // the plate's back face
    const auto at = [&](double depth) { return face + back * depth; };

    auto shaft = closed_cylinder(axis.point_m, axis.dir, kShaftRadiusM,
                                 std::min(at(kShaftGapM), at(kShaftLengthM)),
                                 std::max(at(kShaftGapM), at(kShaftLengthM)), 48, "drive shaft");
    if (!shaft)
        return shaft.take_error();
    out.parts.push_back({"drive_shaft", PartRole::driven, std::move(shaft.value()), plate.motion,
                         housing->material, std::nullopt});

    const double s0 = at(kBackGapM), s1 = at(kBackGapM + kGrooveDepthM);
    auto wall = axial_annulus(axis, kShaftRadiusM + 1e-3, r_plate, s1, kSegments, "groove housing");
    auto inner = axial_band(axis, groove_inner_m, std::min(s0, s1), std::max(s0, s1), kSegments,
                            "groove inner wall");
    auto outer = axial_band(axis, groove_outer_m + kRollerRadiusM, std::min(s0, s1),
                            std::max(s0, s1), kSegments, "groove outer wall");
    for (auto* m : {&wall, &inner, &outer})
        if (!*m)
            return m->take_error();
    const std::string material = housing->material;
    out.parts.push_back({"cam_housing", PartRole::stationary, std::move(wall.value()),
                         geometry::RigidMotion::stationary(), material, std::nullopt});
    out.parts.push_back({"cam_groove_inner", PartRole::stationary, std::move(inner.value()),
                         geometry::RigidMotion::stationary(), material, std::nullopt});
    out.parts.push_back({"cam_groove_outer", PartRole::stationary, std::move(outer.value()),
                         geometry::RigidMotion::stationary(), material, std::nullopt});

    if (auto ok = replace_left_out(
            out, "cam groove and rollers",
            "cam rollers: the groove acts through each finger's SpringFollower (travel from "
            "cam_segments, arc arm); the groove's walls and the housing wall behind the plate "
            "are built, where no seed reaches");
        !ok)
        return ok;
    if (auto ok = replace_left_out(out, "drive shaft, bearings, frame",
                                   "bearings, frame: carry no seed (the drive shaft is built)");
        !ok)
        return ok;
    out.dimensions.push_back({"every_part_shaft_radius_mm", kShaftRadiusM * 1e3});
    out.dimensions.push_back({"every_part_shaft_length_mm", kShaftLengthM * 1e3});
    out.dimensions.push_back({"every_part_groove_gap_mm", kBackGapM * 1e3});
    out.dimensions.push_back({"every_part_groove_depth_mm", kGrooveDepthM * 1e3});
    out.dimensions.push_back({"every_part_roller_radius_mm", kRollerRadiusM * 1e3});
    return {};
}

} // namespace sowsim::meters::detail
