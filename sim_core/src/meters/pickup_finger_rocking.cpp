// The pickup-finger splint's rocking on its leaf spring: pivot, stiffness, inertia, damping.
#include "pickup_finger_rocking.hpp"

#include <cmath>
#include <numbers>

namespace sowsim::meters::detail {

SplintRocking pickup_splint_rocking(const SplintRockingInputs& in) {
    SplintRocking out;
    const double ks = in.spring_length_m / in.clamp_length_m;
    out.stiffness_nm_rad = in.clamp_length_m * (1.0 - 0.5 * ks) / in.tip_rotation_rad_per_n;
    const double back = in.cover_m + in.plate_m; // the attachment behind the clamping face
    const double area = in.width_m * in.length_m;
    const double w2 = in.width_m * in.width_m;
    const auto layer = [&](double thickness, double density, double centre_behind_face) {
        const double m = density * area * thickness;
        const double d = back - centre_behind_face; // distance of the layer's centre to the pivot
        return m * ((w2 + thickness * thickness) / 12.0 + d * d);
    };
    out.inertia_kg_m2 = layer(in.cover_m, in.cover_density, 0.5 * in.cover_m) +
                        layer(in.plate_m, in.steel_density, in.cover_m + 0.5 * in.plate_m);
    out.period_s = 2.0 * std::numbers::pi * std::sqrt(out.inertia_kg_m2 / out.stiffness_nm_rad);

    dem::WallRocking& r = out.wall;
    r.pivot_m = in.face_centre_m + back * in.away_from_disc.normalized();
    r.axis = in.radial.normalized();
    r.inertia_kg_m2 = out.inertia_kg_m2;
    r.stiffness_nm_rad = out.stiffness_nm_rad;
    r.damping_nm_s_rad =
        2.0 * in.damping_ratio * std::sqrt(out.stiffness_nm_rad * out.inertia_kg_m2);
    r.max_angle_rad = in.max_angle_rad;
    return out;
}

} // namespace sowsim::meters::detail
