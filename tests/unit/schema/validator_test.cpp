// The validator against small inline schemas: each keyword accepts what it should, rejects what it
// should, and reports the JSON pointer path and the message users see.
#include "sowsim/schema/validator.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

using sowsim::FieldError;
using sowsim::schema::ValidateOptions;
using sowsim::schema::Validation;
using sowsim::schema::Validator;

namespace {

Validator make(std::string_view schema,
               const std::vector<std::pair<std::string, std::string_view>>& others = {}) {
    auto v = Validator::compile(schema, others);
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().message);
    return std::move(v.value());
}

Validation run(const Validator& v, std::string_view doc, bool fill = false) {
    ValidateOptions o;
    o.fill_defaults = fill;
    return v.validate(doc, o);
}

constexpr std::string_view k_point = R"({
  "type": "object", "additionalProperties": false, "required": ["speed_m_s"],
  "properties": {
    "speed_m_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
    "count": {"type": "integer", "minimum": 0, "default": 3},
    "name": {"type": "string", "minLength": 2, "maxLength": 5, "pattern": "^[a-z]+$"},
    "mode": {"enum": ["self", "auxiliary"]},
    "version": {"const": 1},
    "tags": {"type": "array", "items": {"type": "string"}, "minItems": 1, "maxItems": 2,
             "uniqueItems": true},
    "nested": {"type": "object", "additionalProperties": false, "default": {},
               "properties": {"h_m": {"type": "number", "default": 0.12}}}
  }
})";

} // namespace

TEST(SchemaValidator, AcceptsValidDocumentAndFillsDefaults) {
    auto v = make(k_point);
    auto r = run(v, R"({"speed_m_s": 2.5})", true);
    ASSERT_TRUE(r.ok());
    auto doc = nlohmann::json::parse(r.canonical_json);
    EXPECT_EQ(doc.at("count").get<int>(), 3);
    EXPECT_DOUBLE_EQ(doc.at("nested").at("h_m").get<double>(), 0.12);
    // Without filling the document stays as given.
    auto plain = run(v, R"({"speed_m_s": 2.5})", false);
    ASSERT_TRUE(plain.ok());
    EXPECT_EQ(plain.canonical_json, R"({"speed_m_s":2.5})");
}

TEST(SchemaValidator, UnknownFieldIsReportedWithItsPath) {
    auto r = run(make(k_point), R"({"speed_m_s": 1, "foo": 2, "nested": {"bar": 1}})");
    ASSERT_EQ(r.errors.size(), 2u);
    EXPECT_EQ(r.errors[0].path, "/foo");
    EXPECT_EQ(r.errors[0].message, "unknown field 'foo'");
    EXPECT_EQ(r.errors[1].path, "/nested/bar");
    EXPECT_EQ(r.errors[1].message, "unknown field 'bar'");
}

TEST(SchemaValidator, TypeAndRangeMessages) {
    auto v = make(k_point);
    auto r = run(v, R"({"speed_m_s": "fast"})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/speed_m_s");
    EXPECT_EQ(r.errors[0].message, "expected number, got string");

    r = run(v, R"({"speed_m_s": 1, "count": -3})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/count");
    EXPECT_EQ(r.errors[0].message, "must be >= 0 (got -3)");

    r = run(v, R"({"speed_m_s": 0})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "must be > 0 (got 0)");

    r = run(v, R"({"speed_m_s": 10.5})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "must be <= 10 (got 10.5)");

    // 2.0 is an integer in JSON Schema's sense; 2.5 is not.
    EXPECT_TRUE(run(v, R"({"speed_m_s": 1, "count": 2.0})").ok());
    r = run(v, R"({"speed_m_s": 1, "count": 2.5})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "expected integer, got number");
}

TEST(SchemaValidator, RequiredStringsEnumsConstArrays) {
    auto v = make(k_point);
    auto r = run(v, R"({})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/speed_m_s");
    EXPECT_EQ(r.errors[0].message, "required field 'speed_m_s' is missing");

    r = run(v, R"({"speed_m_s": 1, "name": "a", "mode": "x", "version": 2})");
    ASSERT_EQ(r.errors.size(), 3u);
    EXPECT_EQ(r.errors[0].path, "/mode");
    EXPECT_EQ(r.errors[0].message, R"(must be one of "self", "auxiliary" (got "x"))");
    EXPECT_EQ(r.errors[1].path, "/name");
    EXPECT_EQ(r.errors[1].message, "must be at least 2 characters long (got 1)");
    EXPECT_EQ(r.errors[2].path, "/version");
    EXPECT_EQ(r.errors[2].message, "must be 1 (got 2)");

    r = run(v, R"({"speed_m_s": 1, "name": "AB1"})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].message.find("must match the pattern"), std::string::npos);

    // maxLength counts code points, not bytes: "ääää" is 4 characters (8 bytes).
    EXPECT_EQ(
        run(v, "{\"speed_m_s\": 1, \"name\": \"\xc3\xa4\xc3\xa4\xc3\xa4\xc3\xa4\"}").errors.size(),
        1u); // pattern ^[a-z]+$ still rejects it, length does not
    r = run(v, R"({"speed_m_s": 1, "tags": []})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "must have at least 1 items (got 0)");
    r = run(v, R"({"speed_m_s": 1, "tags": ["a", 3]})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/tags/1");
    r = run(v, R"({"speed_m_s": 1, "tags": ["a", "a"]})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "duplicate item \"a\"");
}

TEST(SchemaValidator, InvalidJsonIsNotASchemaError) {
    auto r = run(make(k_point), R"({"speed_m_s": )");
    EXPECT_FALSE(r.json_ok);
    EXPECT_FALSE(r.json_error.empty());
    EXPECT_TRUE(r.errors.empty());
}

TEST(SchemaValidator, PointerTokensAreEscaped) {
    EXPECT_EQ(sowsim::schema::escape_pointer_token("a/b~c"), "a~1b~0c");
    auto r = run(make(k_point), R"({"speed_m_s": 1, "x/y": 1})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/x~1y");
}

constexpr std::string_view k_devices = R"({
  "$defs": {
    "wheel": {"type": "object", "additionalProperties": false, "required": ["device"],
              "properties": {"device": {"const": "wheel"}, "cells": {"type": "integer", "default": 20}}},
    "disc": {"type": "object", "additionalProperties": false, "required": ["device"],
             "properties": {"device": {"const": "disc"}, "radius_m": {"type": "number", "minimum": 0}}}
  },
  "type": "object",
  "oneOf": [{"$ref": "#/$defs/wheel"}, {"$ref": "#/$defs/disc"}],
  "discriminator": {"propertyName": "device",
                    "mapping": {"wheel": "#/$defs/wheel", "disc": "#/$defs/disc"}}
})";

TEST(SchemaValidator, DiscriminatorPicksTheBranch) {
    auto v = make(k_devices);
    auto r = run(v, R"({"device": "wheel"})", true);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.canonical_json, R"({"cells":20,"device":"wheel"})");

    // The error names the chosen branch's field, not a vague "no branch matched".
    r = run(v, R"({"device": "disc", "radius_m": -1, "cells": 3})");
    ASSERT_EQ(r.errors.size(), 2u);
    EXPECT_EQ(r.errors[0].path, "/cells");
    EXPECT_EQ(r.errors[0].message, "unknown field 'cells'");
    EXPECT_EQ(r.errors[1].path, "/radius_m");

    r = run(v, R"({"device": "drum"})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/device");
    EXPECT_EQ(r.errors[0].message, R"(unknown device "drum" (expected one of "disc", "wheel"))");

    r = run(v, R"({"cells": 3})");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].path, "/device");
    EXPECT_EQ(r.errors[0].message, "required field 'device' is missing");
}

TEST(SchemaValidator, OneOfAnyOfWithoutDiscriminator) {
    auto v = make(R"({"oneOf": [{"type": "integer"}, {"type": "number", "minimum": 0.5}],
                      "$comment": "1 matches both"})");
    EXPECT_TRUE(run(v, "-2").ok());
    EXPECT_TRUE(run(v, "0.7").ok());
    auto r = run(v, "1");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, "matches more than one of the allowed forms");
    EXPECT_FALSE(run(v, "\"x\"").ok());

    auto any = make(R"({"anyOf": [{"type": "string"}, {"type": "object",
        "properties": {"a": {"default": 1}}}]})");
    auto filled = run(any, "{}", true);
    ASSERT_TRUE(filled.ok());
    EXPECT_EQ(filled.canonical_json, R"({"a":1})");
}

TEST(SchemaValidator, CrossFileReference) {
    constexpr std::string_view inner = R"({"$defs": {"pos": {"type": "number", "minimum": 0}},
        "type": "object", "properties": {"x": {"$ref": "#/$defs/pos"}}})";
    auto v = make(R"({"type": "object", "properties": {"scene": {"$ref": "inner.schema.json"},
                     "y": {"$ref": "inner.schema.json#/$defs/pos"}}})",
                  {{"inner.schema.json", inner}});
    auto r = run(v, R"({"scene": {"x": -1}, "y": -2})");
    ASSERT_EQ(r.errors.size(), 2u);
    EXPECT_EQ(r.errors[0].path, "/scene/x");
    EXPECT_EQ(r.errors[1].path, "/y");
}

TEST(SchemaValidator, BadSchemasFailToCompile) {
    EXPECT_FALSE(Validator::compile(R"({"$ref": "#/$defs/missing"})").ok());
    EXPECT_FALSE(Validator::compile(R"({"$ref": "other.schema.json"})").ok());
    EXPECT_FALSE(Validator::compile(R"({"pattern": "(unclosed"})").ok());
    EXPECT_FALSE(Validator::compile(R"({"type": )").ok());
}

TEST(SchemaValidator, ErrorCountIsBounded) {
    auto v = make(R"({"type": "array", "items": {"type": "string"}})");
    ValidateOptions o;
    o.max_errors = 5;
    auto r = v.validate("[1,2,3,4,5,6,7,8,9,10]", o);
    EXPECT_EQ(r.errors.size(), 5u);
}

TEST(SchemaValidator, DeepNestingIsRefusedBeforeParsing) {
    auto v = make(k_point);
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    auto r = v.validate(deep);
    EXPECT_FALSE(r.json_ok);
    EXPECT_NE(r.json_error.find("nested deeper"), std::string::npos);
    // Brackets inside strings do not count.
    auto ok = v.validate(
        R"({"speed_m_s": 1, "name": "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["})");
    EXPECT_TRUE(ok.json_ok);
}

// A document kept as it was sent (the server's worker results) is validated the same way, hands
// back its tree, and costs no canonical dump.
TEST(SchemaValidator, WithoutCanonicalTextTheTreeStillComesBack) {
    auto v = make(k_point);
    ValidateOptions o;
    o.canonical = false;
    nlohmann::json parsed;
    auto ok = v.validate_into(R"({ "speed_m_s" : 2.5 })", o, &parsed);
    EXPECT_TRUE(ok.ok());
    EXPECT_TRUE(ok.canonical_json.empty());
    EXPECT_EQ(parsed.at("speed_m_s").get<double>(), 2.5);
    nlohmann::json untouched = "before";
    auto bad = v.validate_into(R"({"speed_m_s": 20})", o, &untouched);
    ASSERT_EQ(bad.errors.size(), 1u);
    EXPECT_EQ(bad.errors[0].path, "/speed_m_s");
    EXPECT_EQ(untouched, "before");
}

TEST(SchemaValidator, CheckAsSentRefusesWhatCheckDocumentRefuses) {
    using sowsim::schema::SchemaId;
    nlohmann::json parsed;
    auto bad =
        sowsim::schema::check_as_sent(SchemaId::result, R"({"metrics": {"x": "high"}})", &parsed);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, sowsim::ErrorCode::schema_violation);
    auto also =
        sowsim::schema::check_document(SchemaId::result, R"({"metrics": {"x": "high"}})", false);
    ASSERT_FALSE(also.ok());
    EXPECT_EQ(bad.error().fields.size(), also.error().fields.size());
    auto not_json = sowsim::schema::check_as_sent(SchemaId::result, "{", &parsed);
    ASSERT_FALSE(not_json.ok());
    EXPECT_EQ(not_json.error().code, sowsim::ErrorCode::invalid_json);
}
