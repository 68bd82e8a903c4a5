#include "finger_spoon_cam.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::meters::detail {
namespace {

constexpr double kEpsDeg = 1e-9;
constexpr double kEpsMm = 1e-9;

double wrap360(double deg) {
    double a = std::fmod(deg, 360.0);
    if (a < 0.0)
        a += 360.0;
    return a;
}

std::string path(std::size_t i, const char* field) {
    return "/scene/geometry/cam_segments/" + std::to_string(i) + "/" + field;
}

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

geometry::CamSegmentKind kind_of(analytic::CamLaw law) {
    switch (law) {
    case analytic::CamLaw::dwell:
        return geometry::CamSegmentKind::dwell;
    case analytic::CamLaw::linear:
        return geometry::CamSegmentKind::linear;
    case analytic::CamLaw::harmonic:
        return geometry::CamSegmentKind::harmonic;
    case analytic::CamLaw::cycloidal:
        return geometry::CamSegmentKind::cycloidal;
    }
    return geometry::CamSegmentKind::dwell;
}

// One contiguous piece of the groove, angles unwrapped from the first segment's start.
struct Piece {
    double start_deg;
    double span_deg;
    geometry::CamSegmentKind kind;
    double from_mm;
    double to_mm;
};

} // namespace

Result<FingerGroove> finger_groove(const std::vector<analytic::CamSegment>& segments,
                                   double filling_zone_deg, double arc_arm_shift_mm) {
    if (segments.empty())
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/cam_segments",
                         "the cam groove needs at least one segment");
    const double first = wrap360(segments.front().start_deg);
    std::vector<Piece> pieces;
    double prev_end = first;
    for (std::size_t i = 0; i < segments.size(); ++i) {
        const analytic::CamSegment& s = segments[i];
        double start = first + wrap360(s.start_deg - first);
        if (i > 0 && start < prev_end - kEpsDeg) {
            if (prev_end - (start + 360.0) < kEpsDeg && start + 360.0 - prev_end < kEpsDeg)
                start += 360.0;
            else
                return Error::at(ErrorCode::invalid_value, path(i, "start_deg"),
                                 "cam segment " + std::to_string(i) + " starts at " +
                                     num(s.start_deg) +
                                     " deg, inside the previous segment "
                                     "(ends at " +
                                     num(wrap360(prev_end)) +
                                     " deg): list the groove in travel order without overlaps");
        }
        if (start + s.span_deg > first + 360.0 + kEpsDeg)
            return Error::at(ErrorCode::invalid_value, path(i, "span_deg"),
                             "the cam segments cover more than one revolution (segment " +
                                 std::to_string(i) + " ends " + num(start + s.span_deg - first) +
                                 " deg after the first start)");
        if (s.law == analytic::CamLaw::dwell && std::abs(s.to_mm - s.from_mm) > kEpsMm)
            return Error::at(ErrorCode::invalid_value, path(i, "to_mm"),
                             "a dwell segment keeps its travel: to_mm " + num(s.to_mm) +
                                 " differs from from_mm " + num(s.from_mm));
        if (!pieces.empty()) {
            const double level = pieces.back().to_mm;
            if (std::abs(s.from_mm - level) > kEpsMm)
                return Error::at(ErrorCode::invalid_value, path(i, "from_mm"),
                                 "the cam groove jumps: segment " + std::to_string(i) +
                                     " starts at " + num(s.from_mm) +
                                     " mm where the groove is at " + num(level) +
                                     " mm (a follower cannot jump)");
            if (start > prev_end + kEpsDeg) // a gap is a dwell at the level reached
                pieces.push_back(
                    {prev_end, start - prev_end, geometry::CamSegmentKind::dwell, level, level});
        }
        pieces.push_back({start, s.span_deg, kind_of(s.law), s.from_mm, s.to_mm});
        prev_end = start + s.span_deg;
    }
    if (std::abs(pieces.back().to_mm - pieces.front().from_mm) > kEpsMm)
        return Error::at(ErrorCode::invalid_value, path(segments.size() - 1, "to_mm"),
                         "the cam groove does not close: it ends at " + num(pieces.back().to_mm) +
                             " mm and starts at " + num(pieces.front().from_mm) + " mm");
    if (prev_end < first + 360.0 - kEpsDeg)
        pieces.push_back({prev_end, first + 360.0 - prev_end, geometry::CamSegmentKind::dwell,
                          pieces.back().to_mm, pieces.back().to_mm});

    // The arc arm: segment ends inside the filling zone [0, filling] move with it. Contiguous
    // pieces share their end angles, so the groove stays continuous and closed.
    const auto in_filling = [&](double deg) {
        const double a = wrap360(deg);
        return a <= filling_zone_deg + kEpsDeg || a >= 360.0 - kEpsDeg;
    };
    for (Piece& p : pieces) {
        if (in_filling(p.start_deg))
            p.from_mm -= arc_arm_shift_mm;
        if (in_filling(p.start_deg + p.span_deg))
            p.to_mm -= arc_arm_shift_mm;
        if (p.kind == geometry::CamSegmentKind::dwell && std::abs(p.to_mm - p.from_mm) > kEpsMm)
            p.kind = geometry::CamSegmentKind::linear; // a dwell half on the arm becomes its ramp
    }

    FingerGroove g;
    g.shift_mm = arc_arm_shift_mm;
    double lowest = pieces.front().from_mm;
    g.closed_travel_mm = lowest;
    for (const Piece& p : pieces) {
        g.closed_travel_mm = std::max({g.closed_travel_mm, p.from_mm, p.to_mm});
        lowest = std::min({lowest, p.from_mm, p.to_mm});
    }
    g.max_opening_mm = g.closed_travel_mm - lowest;
    std::vector<geometry::CamSegment> opening;
    opening.reserve(pieces.size());
    for (const Piece& p : pieces)
        opening.push_back({p.kind, p.start_deg, p.span_deg, -1e-3 * (p.to_mm - p.from_mm)});
    auto law = geometry::CamLaw::create(std::move(opening),
                                        1e-3 * (g.closed_travel_mm - pieces.front().from_mm));
    if (!law.ok())
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/cam_segments",
                         "the cam groove cannot be built: " + law.error().message);
    g.opening = std::move(law.value());
    g.filling_opening_mm =
        1e3 * g.opening.displacement_m(0.5 * filling_zone_deg * 3.14159265358979323846 / 180.0);
    return g;
}

} // namespace sowsim::meters::detail
