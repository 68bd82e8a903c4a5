// The clearing switch riding over the clearing rollers, and a let-go tuber's way out of reach.
#include "pickup_finger_clearing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <string>
#include "sowsim/common/number_text.hpp"

namespace sowsim::meters::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

Error bad(const std::string& message) {
    return Error{ErrorCode::invalid_value, "clearing strokes: " + message, {}};
}

// The study's clearing trajectory x = R cos(theta) - v0 t sin(theta), y = R sin(theta) + v0 t
// cos(theta) - g t^2 / 2 with v0 = omega R: a tuber let go moving with the disc.
struct Flight {
    double x0, y0, vx, vy, g;
    Flight(double radius_m, double theta_rad, double omega_rad_s, double gravity_m_s2)
        : x0(radius_m * std::cos(theta_rad)), y0(radius_m * std::sin(theta_rad)),
          vx(-omega_rad_s * y0), vy(omega_rad_s * x0), g(gravity_m_s2) {}
    std::pair<double, double> at(double t) const {
        return {x0 + vx * t, y0 + vy * t - 0.5 * g * t * t};
    }
};

} // namespace

Result<ClearingStrokes> pickup_clearing_strokes(const ClearingStrokeParams& p) {
    if (p.roller_angles_deg.empty())
        return bad("no clearing roller");
    for (std::size_t i = 1; i < p.roller_angles_deg.size(); ++i)
        if (!(p.roller_angles_deg[i] > p.roller_angles_deg[i - 1]))
            return bad("roller angles must increase (roller " + std::to_string(i) + ")");
    if (!(p.push_m > 0.0) || !std::isfinite(p.push_m))
        return bad("the roller's push " + num4(p.push_m) + " m must be positive");
    if (!(p.roller_radius_m > p.push_m))
        return bad("a roller of radius " + num4(1e3 * p.roller_radius_m) +
                   " mm cannot push the switch by " + num4(1e3 * p.push_m) + " mm");
    if (!(p.switch_radius_m > 0.0) || !(p.omega_rad_s > 0.0) || !(p.return_accel_m_s2 > 0.0) ||
        !std::isfinite(p.switch_radius_m + p.omega_rad_s + p.return_accel_m_s2))
        return bad("switch radius, disc speed and return acceleration must be positive");

    ClearingStrokes out;
    // The tip meets the roller where the roller circle, lowered by the push, crosses the tip's
    // path: half-chord sqrt(2 rho h - h^2), travelled at the tip's speed omega r_s.
    const double h = p.push_m, rho = p.roller_radius_m;
    out.contact_half_chord_m = std::sqrt(2.0 * rho * h - h * h);
    const double to_deg = 180.0 / kPi;
    out.rise_deg = out.contact_half_chord_m / p.switch_radius_m * to_deg;
    // Past the top the roller lets the switch go as fast as it climbed, but the splint comes back
    // only as fast as the leaf spring drives it: a harmonic return whose peak acceleration is the
    // spring's, pi^2 h / (2 T^2) = a. Whichever is slower sets the return.
    out.spring_return_s = kPi * std::sqrt(h / (2.0 * p.return_accel_m_s2));
    out.return_deg = std::max(out.rise_deg, p.omega_rad_s * out.spring_return_s * to_deg);

    const std::vector<double>& at = p.roller_angles_deg;
    for (std::size_t i = 1; i < at.size(); ++i)
        if (at[i - 1] + out.return_deg > at[i] - out.rise_deg)
            out.held_between_rollers = true;
    out.first_touch_deg = at.front() - out.rise_deg;
    out.last_top_deg = at.back();
    out.end_deg = at.back() + out.return_deg;
    if (out.end_deg - out.first_touch_deg >= 360.0)
        return bad("the strokes span a whole turn");

    std::vector<geometry::CamSegment> seg;
    if (out.held_between_rollers) {
        // The next roller takes the switch before it is back: it stays up from the first top to
        // the last (the partial fall between two rollers is left out).
        seg.push_back({geometry::CamSegmentKind::harmonic, out.first_touch_deg, out.rise_deg, h});
        if (at.back() > at.front())
            seg.push_back(
                {geometry::CamSegmentKind::dwell, at.front(), at.back() - at.front(), 0.0});
        seg.push_back({geometry::CamSegmentKind::harmonic, at.back(), out.return_deg, -h});
    } else {
        for (double a : at) {
            seg.push_back({geometry::CamSegmentKind::harmonic, a - out.rise_deg, out.rise_deg, h});
            seg.push_back({geometry::CamSegmentKind::harmonic, a, out.return_deg, -h});
        }
    }
    auto law = geometry::CamLaw::create(std::move(seg), 0.0);
    if (!law.ok())
        return bad(law.error().message);
    out.law = std::move(law.value());
    return out;
}

double freed_tuber_clear_s(double radius_m, double theta_rad, double omega_rad_s, double reach_m,
                           double gravity_m_s2, double max_s) {
    const Flight flight(radius_m, theta_rad, omega_rad_s, gravity_m_s2);
    const double dt = 1e-4;
    for (double t = dt; t <= max_s; t += dt) {
        const auto [x, y] = flight.at(t);
        const double th = theta_rad + omega_rad_s * t;
        const double dx = x - radius_m * std::cos(th), dy = y - radius_m * std::sin(th);
        if (dx * dx + dy * dy > reach_m * reach_m)
            return t;
    }
    return -1.0;
}

double freed_tuber_gap_to_wall_m(double radius_m, double theta_rad, double omega_rad_s,
                                 const WallSegment& wall, double gravity_m_s2, double max_s) {
    const Flight flight(radius_m, theta_rad, omega_rad_s, gravity_m_s2);
    const double ax = wall.inner_m * std::cos(wall.inner_rad);
    const double ay = wall.inner_m * std::sin(wall.inner_rad);
    const double dx = wall.outer_m * std::cos(wall.outer_rad) - ax;
    const double dy = wall.outer_m * std::sin(wall.outer_rad) - ay;
    const double len2 = dx * dx + dy * dy;
    const double dt = 5e-4; // 0.7 mm of flight at 1.4 m/s
    double least2 = std::numeric_limits<double>::infinity();
    for (double t = 0.0; t <= max_s; t += dt) {
        const auto [x, y] = flight.at(t);
        const double s =
            len2 > 0.0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
        const double ex = x - ax - s * dx, ey = y - ay - s * dy;
        least2 = std::min(least2, ex * ex + ey * ey);
    }
    return std::sqrt(least2);
}

double freed_tuber_wall_clear_angle_rad(double radius_m, double theta_rad, double omega_rad_s,
                                        const WallSegment& wall, double clear_m,
                                        double gravity_m_s2, double max_s) {
    const auto clear = [&](double wall_rad) {
        const WallSegment radial{wall.inner_m, wall_rad, wall.outer_m, wall_rad};
        return freed_tuber_gap_to_wall_m(radius_m, theta_rad, omega_rad_s, radial, gravity_m_s2,
                                         max_s) > clear_m;
    };
    // The flight leaves the disc's turn outwards, so the gap grows with the wall's angle past
    // the point of release: bisect between a wall at the release (touching) and a quarter turn.
    double lo = theta_rad, hi = theta_rad + 0.5 * kPi;
    if (!clear(hi))
        return -1.0;
    for (int i = 0; i < 20; ++i) { // to 1e-4 deg
        const double mid = 0.5 * (lo + hi);
        (clear(mid) ? hi : lo) = mid;
    }
    return hi;
}

double freed_tuber_wall_inner_clear_angle_rad(double radius_m, double theta_rad, double omega_rad_s,
                                              const WallSegment& wall, double clear_m,
                                              double gravity_m_s2, double max_s) {
    const auto clear = [&](double inner_rad) {
        WallSegment w = wall;
        w.inner_rad = inner_rad;
        return freed_tuber_gap_to_wall_m(radius_m, theta_rad, omega_rad_s, w, gravity_m_s2, max_s) >
               clear_m;
    };
    // Leaning the inner end back towards the outer end's angle only moves the wall away from
    // the flight (which lies farther out the later it is): bisect between the release (touching)
    // and the outer end's angle.
    double lo = theta_rad, hi = wall.outer_rad;
    if (!clear(hi))
        return wall.outer_rad;
    for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (clear(mid) ? hi : lo) = mid;
    }
    return hi;
}

} // namespace sowsim::meters::detail
