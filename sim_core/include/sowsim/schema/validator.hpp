// sowsim::schema — the JSON Schema subset validator and the embedded wire schemas.
//
// The files in schemas/*.schema.json are the contract between client, server and worker. They are
// embedded into this library at build time (the files stay the single source of truth) and
// compiled once into a Validator. The server validates submissions with the same code the worker
// uses to build the scene, so anything accepted can run.
//
// Supported keywords (draft 2020-12 subset): type, properties, required, additionalProperties
// (false or a schema), enum, const, minimum, maximum, exclusiveMinimum, exclusiveMaximum,
// minLength, maxLength, pattern (ECMAScript std::regex, searched; a string over its maxLength
// or over kMaxPatternInputBytes is refused without being matched), items, minItems, maxItems,
// uniqueItems, $ref (local "#/$defs/..." and "<file>.schema.json[#/...]" to another registered
// schema), allOf, anyOf, oneOf, and the OpenAPI `discriminator` {propertyName, mapping} next to
// oneOf, which picks the branch by a property value so errors name the chosen branch's fields.
// `default` is honoured when filling defaults: a missing property whose schema has a default gets
// it (then validated, so nested defaults inside a default object are filled as well).
#pragma once

#include "sowsim/common/result.hpp"

#include <nlohmann/json_fwd.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sowsim::schema {

// X(enumerator, file name): the schemas embedded from schemas/.
#define SOWSIM_SCHEMA_FILES(X)                                                                     \
    X(scene, "scene.schema.json")                                                                  \
    X(job, "job.schema.json")                                                                      \
    X(result, "result.schema.json")                                                                \
    X(error, "error.schema.json")                                                                  \
    X(sweep, "sweep.schema.json")                                                                  \
    X(trade_study, "trade_study.schema.json")                                                      \
    X(service, "service.schema.json")                                                              \
    X(calibration, "calibration.schema.json")

enum class SchemaId {
#define SOWSIM_SCHEMA_ENUM(id, file) id,
    SOWSIM_SCHEMA_FILES(SOWSIM_SCHEMA_ENUM)
#undef SOWSIM_SCHEMA_ENUM
};

std::string_view schema_file_name(SchemaId id);

// The longest string a pattern is matched against (std::regex recurses per character; see
// check_string in validator.cpp). Longer strings fail validation with an error naming the field.
inline constexpr std::size_t kMaxPatternInputBytes = 4096;
// The schema document as it was in schemas/ at build time.
std::string_view embedded_schema_text(SchemaId id);

struct ValidateOptions {
    bool fill_defaults = false;  // write schema defaults into the canonical document
    std::size_t max_errors = 50; // stop collecting after this many
    bool canonical = true;       // write canonical_json (false: the caller keeps its own text)
};

struct Validation {
    bool json_ok = true; // false: the document is not JSON (json_error says why)
    std::string json_error;
    std::vector<FieldError> errors;
    std::string canonical_json; // compact dump of the (default-filled) document when valid
    bool ok() const { return json_ok && errors.empty(); }
};

class Validator {
public:
    // Compiles a schema. `others` are (file name, schema text) pairs that "$ref": "<file name>"
    // may point to. Fails with schema_violation when the schema is not JSON, a $ref does not
    // resolve or a pattern is not a valid regex.
    static Result<Validator>
    compile(std::string_view schema_text,
            const std::vector<std::pair<std::string, std::string_view>>& others = {});

    Validation validate(std::string_view document, const ValidateOptions& options = {}) const;
    // validate() that moves the valid document as parsed into *parsed (untouched when invalid).
    Validation validate_into(std::string_view document, const ValidateOptions& options,
                             nlohmann::json* parsed) const;

    struct Impl; // opaque: defined in validator.cpp

private:
    explicit Validator(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
    std::shared_ptr<const Impl> impl_;
};

// The validator of one embedded schema, compiled on first use and kept (thread-safe).
const Validator& embedded_validator(SchemaId id);

// Validates `document` against an embedded schema: on success the canonical compact JSON (with
// defaults filled when asked); on failure an Error with code invalid_json or schema_violation and
// one FieldError per problem.
Result<std::string> check_document(SchemaId id, std::string_view document,
                                   bool fill_defaults = true);

// check_document that also hands back the validated document as parsed (with defaults filled
// when asked) in *parsed, so that a caller who reads fields of it (the server reads a result's
// metrics) does not parse the canonical text a second time. *parsed is left as it was on failure.
Result<std::string> check_document(SchemaId id, std::string_view document, bool fill_defaults,
                                   nlohmann::json* parsed);

// check_document for a document the caller keeps as it was sent: validated (no defaults filled,
// so the text and the tree say the same) and handed back as parsed in *parsed, without the
// canonical text, whose dump was a sixth of the server's cost of a worker's result.
Result<void> check_as_sent(SchemaId id, std::string_view document, nlohmann::json* parsed);

// JSON pointer token escaping (RFC 6901): "~" -> "~0", "/" -> "~1".
std::string escape_pointer_token(std::string_view token);

} // namespace sowsim::schema
