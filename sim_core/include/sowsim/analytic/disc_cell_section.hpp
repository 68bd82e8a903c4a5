// sowsim::analytic — the horizontal disc's cell section (not printed in the study: ours, reported
// in the DEM geometry's dimensions), one source for the DEM builder
// (meters/horizontal_disc_geometry.cpp) and the analytic fill model (device_horizontal_disc.cpp).
#pragma once

namespace sowsim::analytic {

// Width: 1.05 x the largest seed size across the cell (mean + 3 sd), so every seed drops in (a
// cell 1.1 x kept the large seeds out: they rode on the cells).
inline constexpr double k_disc_cell_width_per_largest_size = 1.05;
// Depth of the one-sphere cell: 0.75 x the mean volume-equivalent diameter, so a second seed
// wedged beside the first meets the cutoff below its centre and is lifted out (the clump level's
// on-edge cell is as deep as the mean kernel width instead).
inline constexpr double k_disc_sphere_cell_depth_per_mean_diameter = 0.75;

} // namespace sowsim::analytic
