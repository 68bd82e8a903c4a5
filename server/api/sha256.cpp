// SHA-256 (FIPS 180-4) through OpenSSL's EVP interface, which picks the CPU's SHA extensions
// where present: the server hashes every uploaded trace, and the portable C++ rounds it replaced
// were 8 % of the server's CPU in the service bench (about 4x slower than libcrypto here).
#include "api/context.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace sowsim::api {

std::string sha256_hex(std::string_view data) {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    // EVP_Digest fails only when libcrypto cannot allocate its context; no caller can continue
    // without the digest (a token check or a trace's integrity record), so that is fatal here.
    if (EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr) != 1 ||
        length != 32)
        throw std::runtime_error("libcrypto could not compute a SHA-256 digest");
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out(64, '0');
    for (unsigned int i = 0; i < length; ++i) {
        out[2 * i] = kHex[digest[i] >> 4];
        out[2 * i + 1] = kHex[digest[i] & 0xf];
    }
    return out;
}

} // namespace sowsim::api
