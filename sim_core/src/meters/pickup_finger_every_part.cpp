// The pickup finger's parts that no tuber reaches, for the maximal scene (every_part.hpp):
// behind the disc (the side away from the splints) the drive shaft and the frame plate it turns
// in. Their sizes are not published (every_part_* dimensions).
#include "every_part.hpp"

#include <algorithm>

namespace sowsim::meters::detail {
namespace {

constexpr double kShaftRadiusM = 15e-3;
// The shaft ends this far behind the face: the hub joining them would be a second surface at the
// face itself.
constexpr double kShaftGapM = 1e-3;
constexpr double kShaftLengthM = 80e-3; // behind the disc, through the frame
constexpr double kFrameGapM = 20e-3;    // disc back to the frame plate
constexpr int kSegments = 90;

} // namespace

Result<void> add_pickup_finger_every_part(MeterGeometry& out) {
    const RotorAxis& axis = out.rotor;
    const MeterPart& disc = out.parts[static_cast<std::size_t>(out.rotor_part)];
    const MeterPart* housing = find_part(out, "housing");
    const double back = back_of_rotor(out);
    if (!housing || back == 0.0)
        return Error{ErrorCode::internal,
                     "pickup finger every_part: no housing part, or the disc does not bound the "
                     "meter on one side",
                     {}};
    const auto [lo, hi] = axial_extent(axis, disc);
    const double face = back > 0.0 ? hi : lo;
    const auto at = [&](double depth) { return face + back * depth; };
    // As large as the disc: a wider plate would reach below the housing's drop opening, towards
    // the belt of the maximal scene.
    const double r_frame = radial_extent(axis, disc);

    auto shaft = closed_cylinder(axis.point_m, axis.dir, kShaftRadiusM,
                                 std::min(at(kShaftGapM), at(kShaftLengthM)),
                                 std::max(at(kShaftGapM), at(kShaftLengthM)), 48, "drive shaft");
    auto frame = axial_annulus(axis, kShaftRadiusM + 1e-3, r_frame, at(kFrameGapM), kSegments,
                               "frame plate");
    for (auto* m : {&shaft, &frame})
        if (!*m)
            return m->take_error();
    const std::string material = housing->material;
    out.parts.push_back({"drive_shaft", PartRole::driven, std::move(shaft.value()), disc.motion,
                         material, std::nullopt});
    out.parts.push_back({"frame_plate", PartRole::stationary, std::move(frame.value()),
                         geometry::RigidMotion::stationary(), material, std::nullopt});

    if (auto ok = replace_left_out(out, "frame, drive, shaft",
                                   "drive: carries no tuber (the shaft and the frame plate "
                                   "behind the disc are built)");
        !ok)
        return ok;
    out.dimensions.push_back({"every_part_shaft_radius_mm", kShaftRadiusM * 1e3});
    out.dimensions.push_back({"every_part_shaft_length_mm", kShaftLengthM * 1e3});
    out.dimensions.push_back({"every_part_frame_gap_mm", kFrameGapM * 1e3});
    return {};
}

} // namespace sowsim::meters::detail
