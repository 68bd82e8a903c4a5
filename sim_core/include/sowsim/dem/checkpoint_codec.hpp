// sowsim::dem — the byte codec of checkpoints (engine state, meter run state, job progress).
//
// A checkpoint is a frame: 8-byte magic naming what it holds, a format version, the payload size
// and a 64-bit FNV-1a digest of the payload, then the payload (native little-endian values; a
// checkpoint is read back by the same build family that wrote it, the version says when the
// layout changed). unframe() refuses a short, truncated, foreign or corrupted frame with an Error
// naming what is wrong, and ByteReader refuses reads past the end and element counts that
// cannot fit the bytes left, so a bad checkpoint is an Error, never a crash or a huge allocation.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/types.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace sowsim::dem {

using Bytes = std::vector<std::uint8_t>;

inline std::uint64_t fnv1a64(std::span<const std::uint8_t> data) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::uint8_t b : data) {
        h ^= b;
        h *= 0x100000001b3ull;
    }
    return h;
}

class ByteWriter {
public:
    template <class T> void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        bytes_.insert(bytes_.end(), p, p + sizeof(T));
    }
    template <class T> void put_vec(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put<std::uint64_t>(v.size());
        if (v.empty())
            return;
        const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
        bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
    }
    void put_string(std::string_view s) {
        put<std::uint64_t>(s.size());
        bytes_.insert(bytes_.end(), s.begin(), s.end());
    }
    void put_bytes(std::span<const std::uint8_t> b) {
        put<std::uint64_t>(b.size());
        bytes_.insert(bytes_.end(), b.begin(), b.end());
    }
    Bytes take() { return std::move(bytes_); }
    std::size_t size() const { return bytes_.size(); }

private:
    Bytes bytes_;
};

// Reads in the order written. The first failure sticks: later reads do nothing and error()
// names the first field that did not fit.
class ByteReader {
public:
    explicit ByteReader(std::span<const std::uint8_t> data) : data_(data) {}

    template <class T> bool get(T& v, const char* field) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (!need(sizeof(T), field))
            return false;
        std::memcpy(&v, data_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return true;
    }
    template <class T> bool get_vec(std::vector<T>& v, const char* field) {
        static_assert(std::is_trivially_copyable_v<T>);
        std::uint64_t n = 0;
        if (!get(n, field))
            return false;
        if (n > (data_.size() - pos_) / sizeof(T))
            return fail(field, "claims " + std::to_string(n) + " elements, more than the " +
                                   std::to_string(data_.size() - pos_) + " bytes left");
        v.resize(static_cast<std::size_t>(n));
        if (n > 0)
            std::memcpy(v.data(), data_.data() + pos_, static_cast<std::size_t>(n) * sizeof(T));
        pos_ += static_cast<std::size_t>(n) * sizeof(T);
        return true;
    }
    bool get_string(std::string& s, const char* field) {
        std::vector<char> c;
        if (!get_vec(c, field))
            return false;
        s.assign(c.begin(), c.end());
        return true;
    }
    bool get_bytes(Bytes& b, const char* field) { return get_vec(b, field); }
    // An element count whose elements take at least `min_bytes` each: one that cannot fit the
    // bytes left is refused before anything is allocated for it.
    bool get_count(std::uint64_t& n, std::size_t min_bytes, const char* field) {
        if (!get(n, field))
            return false;
        if (n > remaining() / (min_bytes > 0 ? min_bytes : 1))
            return fail(field, "count " + std::to_string(n) + " does not fit the " +
                                   std::to_string(remaining()) + " bytes left");
        return true;
    }

    bool ok() const { return error_.empty(); }
    bool at_end() const { return pos_ == data_.size(); }
    std::size_t remaining() const { return data_.size() - pos_; }
    const std::string& error() const { return error_; }
    bool fail(const char* field, const std::string& why) {
        if (error_.empty())
            error_ = std::string(field) + ": " + why;
        pos_ = data_.size();
        return false;
    }

private:
    bool need(std::size_t n, const char* field) {
        if (!error_.empty())
            return false;
        if (data_.size() - pos_ < n)
            return fail(field, "truncated (" + std::to_string(n) + " bytes needed, " +
                                   std::to_string(data_.size() - pos_) + " left)");
        return true;
    }
    std::span<const std::uint8_t> data_;
    std::size_t pos_ = 0;
    std::string error_;
};

// The field codecs the engine's state and the meter run's state share.
inline void put_vec3(ByteWriter& w, const Vec3& v) {
    w.put(v.x());
    w.put(v.y());
    w.put(v.z());
}
inline bool get_vec3(ByteReader& r, Vec3& v, const char* field) {
    double a = 0, b = 0, c = 0;
    r.get(a, field);
    r.get(b, field);
    r.get(c, field);
    v = Vec3(a, b, c);
    return r.ok();
}
inline void put_bool(ByteWriter& w, bool b) {
    w.put<std::uint8_t>(b ? 1 : 0);
}
inline bool get_bool(ByteReader& r, bool& b, const char* field) {
    std::uint8_t v = 0;
    r.get(v, field);
    b = v != 0;
    return r.ok();
}
// A map of trivially copyable keys and values: the count, then (key, value) pairs in key order.
template <class K, class V> void put_map(ByteWriter& w, const std::map<K, V>& m) {
    w.put<std::uint64_t>(m.size());
    for (const auto& [k, v] : m) {
        w.put(k);
        w.put(v);
    }
}
template <class K, class V> bool get_map(ByteReader& r, std::map<K, V>& m, const char* field) {
    std::uint64_t n = 0;
    if (!r.get_count(n, sizeof(K) + sizeof(V), field))
        return false;
    for (std::uint64_t i = 0; i < n && r.ok(); ++i) {
        K k{};
        V v{};
        r.get(k, field);
        r.get(v, field);
        m[k] = v;
    }
    return r.ok();
}

inline constexpr std::size_t kFrameHeaderBytes = 8 + 4 + 8 + 8;

// magic: exactly 8 characters.
inline Bytes frame(std::string_view magic, std::uint32_t version,
                   std::span<const std::uint8_t> payload) {
    ByteWriter w;
    for (std::size_t i = 0; i < 8; ++i)
        w.put<char>(i < magic.size() ? magic[i] : ' ');
    w.put(version);
    w.put<std::uint64_t>(payload.size());
    w.put(fnv1a64(payload));
    Bytes out = w.take();
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

// The payload of a frame of this magic and version; Error{invalid_value, "/checkpoint"} naming
// `what` and the defect otherwise.
inline Result<std::span<const std::uint8_t>> unframe(std::span<const std::uint8_t> bytes,
                                                     std::string_view magic, std::uint32_t version,
                                                     const std::string& what) {
    auto bad = [&](const std::string& why) {
        return Error::at(ErrorCode::invalid_value, "/checkpoint", what + " refused: " + why);
    };
    if (bytes.size() < kFrameHeaderBytes)
        return bad("only " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                   std::to_string(kFrameHeaderBytes) + "-byte header");
    for (std::size_t i = 0; i < 8; ++i)
        if (static_cast<char>(bytes[i]) != (i < magic.size() ? magic[i] : ' '))
            return bad("not a " + std::string(magic) + " checkpoint (wrong magic)");
    ByteReader r(bytes.subspan(8, kFrameHeaderBytes - 8));
    std::uint32_t v = 0;
    std::uint64_t size = 0, digest = 0;
    r.get(v, "version");
    r.get(size, "size");
    r.get(digest, "digest");
    if (v != version)
        return bad("format version " + std::to_string(v) + ", this build reads version " +
                   std::to_string(version));
    if (size != bytes.size() - kFrameHeaderBytes)
        return bad("payload of " + std::to_string(bytes.size() - kFrameHeaderBytes) +
                   " bytes where the header says " + std::to_string(size) + " (truncated?)");
    const auto payload = bytes.subspan(kFrameHeaderBytes);
    if (fnv1a64(payload) != digest)
        return bad("payload digest mismatch (corrupted)");
    return payload;
}

} // namespace sowsim::dem
