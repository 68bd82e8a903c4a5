// sowsim::common — error and result types shared by every layer.
//
// No exception crosses a library boundary: a function that can fail on user input returns
// Result<T>, which holds either a value or an Error with a code, a message and the JSON-pointer
// path of the offending field. The server maps ErrorCode to an HTTP status in one table.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace sowsim {

// X(enumerator): the one list of error codes. The server's problem table (server/api/problem.hpp)
// must carry a row of the same name for each, or it does not compile.
#define SOWSIM_ERROR_CODES(X)                                                                      \
    X(invalid_json)        /* the document is not JSON at all */                                   \
    X(schema_violation)    /* structure: unknown field, wrong type, missing, out of range */       \
    X(invalid_value)       /* semantics: physically impossible or inconsistent values */           \
    X(unstable_time_step)  /* time step above the stability limit and not forced */                \
    X(unsupported)         /* valid but not supported (a fidelity level a device lacks) */         \
    X(simulation_diverged) /* a runtime guard tripped */                                           \
    X(cancelled)                                                                                   \
    X(not_found)                                                                                   \
    X(conflict)                                                                                    \
    X(io_error)                                                                                    \
    X(storage_full) /* the disk holding the data is full: retry once space is freed */             \
    X(internal)

enum class ErrorCode {
#define SOWSIM_ERROR_CODE_ENUM(id) id,
    SOWSIM_ERROR_CODES(SOWSIM_ERROR_CODE_ENUM)
#undef SOWSIM_ERROR_CODE_ENUM
};

#define SOWSIM_ERROR_CODE_ONE(id) +1
inline constexpr int error_code_count = 0 SOWSIM_ERROR_CODES(SOWSIM_ERROR_CODE_ONE);
#undef SOWSIM_ERROR_CODE_ONE

inline const char* to_string(ErrorCode code) {
    switch (code) {
#define SOWSIM_ERROR_CODE_NAME(id)                                                                 \
    case ErrorCode::id:                                                                            \
        return #id;
        SOWSIM_ERROR_CODES(SOWSIM_ERROR_CODE_NAME)
#undef SOWSIM_ERROR_CODE_NAME
    }
    return "internal";
}

// One problem with one field. `path` is a JSON pointer ("/scene/operating/planter_speed_kmh"),
// empty when the problem concerns the whole document.
struct FieldError {
    std::string path;
    std::string message;
};

struct Error {
    ErrorCode code = ErrorCode::internal;
    std::string message;            // one sentence a user can act on
    std::vector<FieldError> fields; // per-field detail; may be empty

    static Error at(ErrorCode code, std::string path, std::string message) {
        Error e{code, message, {}};
        e.fields.push_back({std::move(path), std::move(message)});
        return e;
    }
};

template <class T> class [[nodiscard]] Result {
public:
    Result(T value) : data_(std::move(value)) {}
    Result(Error error) : data_(std::move(error)) {}

    bool ok() const { return data_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & {
        assert(ok());
        return std::get<0>(data_);
    }
    const T& value() const& {
        assert(ok());
        return std::get<0>(data_);
    }
    T&& value() && {
        assert(ok());
        return std::get<0>(std::move(data_));
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const {
        assert(!ok());
        return std::get<1>(data_);
    }
    Error&& take_error() {
        assert(!ok());
        return std::get<1>(std::move(data_));
    }

private:
    std::variant<T, Error> data_;
};

// Result for functions that produce nothing but can fail.
template <> class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : error_(std::move(error)) {}
    bool ok() const { return !error_.has_value(); }
    explicit operator bool() const { return ok(); }
    const Error& error() const {
        assert(!ok());
        return *error_;
    }
    Error&& take_error() {
        assert(!ok());
        return std::move(*error_);
    }

private:
    std::optional<Error> error_;
};

} // namespace sowsim
