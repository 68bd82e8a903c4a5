// RAII ownership of HDF5 identifiers, private to the trace module.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/trace/image.hpp"

#include <hdf5.h>

#include <atomic>
#include <string>
#include <string_view>
#include <vector>
#include <utility>

namespace sowsim::trace::detail {

// Owns one hid_t and closes it with the matching H5?close function.
class Handle {
public:
    using Closer = herr_t (*)(hid_t);
    Handle() = default;
    Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept
        : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, H5I_INVALID_HID);
            closer_ = other.closer_;
        }
        return *this;
    }
    ~Handle() { reset(); }

    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
    void reset() {
        if (id_ >= 0 && closer_ != nullptr)
            closer_(id_);
        id_ = H5I_INVALID_HID;
    }

private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

// The core driver treats two open files with the same name as one file, so every image gets a
// name of its own even though nothing is ever written under it.
inline std::string unique_image_name() {
    static std::atomic<unsigned long long> counter{0};
    return "sowsim-trace-image-" + std::to_string(counter.fetch_add(1)) + ".h5";
}

// HDF5 prints its error stack to stderr by default; failures are reported through Result.
inline void silence_hdf5_errors() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// Opens an HDF5 file image read-only (core driver; HDF5 copies the bytes once).
Result<Handle> open_image(std::string_view image);
// Scalar attributes of the object at `path` in an open file, in name order.
Result<std::vector<Attribute>> object_attributes(hid_t file, std::string_view path);

} // namespace sowsim::trace::detail
