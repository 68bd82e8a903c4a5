// The HDF5 encoder that needs no HDF5 library calls, private to the trace module.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/trace/image.hpp"

namespace sowsim::trace::detail {

// True when every dataset is uncompressed and at most max_dataset_bytes, so contiguous storage
// is what the library writer would choose too, and the strings fit one global heap collection.
bool direct_writer_fits(const TraceContent& content, std::uint64_t max_dataset_bytes);

// The content as HDF5 file bytes (superblock version 0); errors name the offending path.
Result<std::string> write_image_direct(const TraceContent& content);

} // namespace sowsim::trace::detail
