// sowsim::trace — the XDMF 3 sidecar of a DEM trace, so ParaView opens the particle frames.
//
// The XML describes /dem/frames/<n>/ of one replicate as a temporal collection of Polyvertex
// grids (one vertex per seed) whose geometry and attributes are HDF5 datasets of the trace,
// referenced as "<h5_file>:/dem/frames/<n>/positions_m". It is generated from the trace itself
// (dataset dimensions and frame times read from the file), so it cannot disagree with it. The
// meter's parts are not in it: they are STL files (GET /v1/jobs/{id}/geometry) that ParaView
// opens beside it, placed at t = 0 (each frame's part poses are in the HDF5 file).
#pragma once

#include "sowsim/common/result.hpp"

#include <string>
#include <string_view>

namespace sowsim::trace {

struct XdmfOptions {
    std::string h5_file = "trace.h5"; // the HDF5 file's name as it lies beside the XDMF
    int replicate = 0;                // frames of this replicate
};

// Errors: not an HDF5 file (invalid_value); no /dem/frames, or none of that replicate
// (not_found, path "/replicate" for the latter).
Result<std::string> write_xdmf(std::string_view image, const XdmfOptions& options = {});

} // namespace sowsim::trace
