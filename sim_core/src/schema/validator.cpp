// The validator walks the schema's JSON tree directly; everything that would be slow per call
// ($ref resolution, regex compilation) is done once in compile(), keyed by the address of the
// schema node (nodes are immutable after compile, so their addresses are stable).
#include "sowsim/schema/validator.hpp"

#include "sowsim/common/json_depth.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <regex>
#include <unordered_map>

namespace sowsim::schema {

using json = nlohmann::json;

// What validation reads of one schema object, found once at compile: the keyword bits (one hash
// lookup per node instead of a string-keyed map lookup per keyword, most of which would miss),
// the accepted types as bits, the object keywords' values, and the properties that have a default
// (through $ref chains), so filling defaults does not look up every property of a large schema
// (the scene's) in the instance and then walk its $ref chain on every validation.
struct CompiledNode {
    std::uint32_t keywords = 0;
    bool checks_type = false; // "type" is a string or an array
    std::uint8_t types = 0;   // bits of TypeBit accepted by "type"
    std::string type_text;    // the accepted types as the error names them ("number or null")
    const json* properties = nullptr;
    const json* required = nullptr;
    const json* additional = nullptr;
    std::vector<std::pair<std::string, const json*>> defaults; // property name, default
};

struct Validator::Impl {
    std::map<std::string, json> documents;                // "" is the root schema
    std::unordered_map<const json*, const json*> refs;    // schema object with $ref -> target
    std::unordered_map<const json*, std::regex> patterns; // schema object with pattern -> regex
    std::unordered_map<const json*, CompiledNode> nodes;  // every schema object
    const json* root = nullptr;
};

namespace {
enum Keyword : std::uint32_t {
    kw_type = 1u << 0,
    kw_const = 1u << 1,
    kw_enum = 1u << 2,
    kw_minimum = 1u << 3,
    kw_maximum = 1u << 4,
    kw_exclusive_minimum = 1u << 5,
    kw_exclusive_maximum = 1u << 6,
    kw_min_length = 1u << 7,
    kw_max_length = 1u << 8,
    kw_pattern = 1u << 9,
    kw_properties = 1u << 10,
    kw_required = 1u << 11,
    kw_additional = 1u << 12,
    kw_items = 1u << 13,
    kw_min_items = 1u << 14,
    kw_max_items = 1u << 15,
    kw_unique = 1u << 16,
    kw_all_of = 1u << 17,
    kw_any_of = 1u << 18,
    kw_one_of = 1u << 19,
    kw_discriminator = 1u << 20,
    kw_default = 1u << 21,
    kw_ref = 1u << 22,
};
constexpr std::pair<std::string_view, Keyword> k_keywords[] = {
    {"type", kw_type},
    {"const", kw_const},
    {"enum", kw_enum},
    {"minimum", kw_minimum},
    {"maximum", kw_maximum},
    {"exclusiveMinimum", kw_exclusive_minimum},
    {"exclusiveMaximum", kw_exclusive_maximum},
    {"minLength", kw_min_length},
    {"maxLength", kw_max_length},
    {"pattern", kw_pattern},
    {"properties", kw_properties},
    {"required", kw_required},
    {"additionalProperties", kw_additional},
    {"items", kw_items},
    {"minItems", kw_min_items},
    {"maxItems", kw_max_items},
    {"uniqueItems", kw_unique},
    {"allOf", kw_all_of},
    {"anyOf", kw_any_of},
    {"oneOf", kw_one_of},
    {"discriminator", kw_discriminator},
    {"default", kw_default},
    {"$ref", kw_ref},
};
} // namespace

namespace {

std::string strip_exception_prefix(std::string what) {
    // nlohmann prefixes "[json.exception.parse_error.101] "; users need only the rest.
    if (!what.empty() && what.front() == '[') {
        const auto close = what.find("] ");
        if (close != std::string::npos)
            what.erase(0, close + 2);
    }
    return what;
}

const char* kind_name(const json& v) {
    switch (v.type()) {
    case json::value_t::null:
        return "null";
    case json::value_t::boolean:
        return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
        return "integer";
    case json::value_t::number_float:
        return "number";
    case json::value_t::string:
        return "string";
    case json::value_t::array:
        return "array";
    case json::value_t::object:
        return "object";
    default:
        return "value";
    }
}

bool is_integral(const json& v) {
    if (v.is_number_integer())
        return true; // covers unsigned too
    if (!v.is_number_float())
        return false;
    const double d = v.get<double>();
    return std::isfinite(d) && std::floor(d) == d;
}

enum TypeBit : std::uint8_t {
    tb_null = 1u << 0,
    tb_boolean = 1u << 1,
    tb_integer = 1u << 2,
    tb_number = 1u << 3,
    tb_string = 1u << 4,
    tb_array = 1u << 5,
    tb_object = 1u << 6,
};

// The bit of a JSON Schema type name; 0 for a name that is no type (it matches nothing).
std::uint8_t type_bit(std::string_view type) {
    constexpr std::pair<std::string_view, TypeBit> names[] = {
        {"null", tb_null},     {"boolean", tb_boolean}, {"integer", tb_integer},
        {"number", tb_number}, {"string", tb_string},   {"array", tb_array},
        {"object", tb_object}};
    for (const auto& [name, bit] : names)
        if (type == name)
            return bit;
    return 0;
}

bool has_type(const json& v, std::uint8_t types) {
    switch (v.type()) {
    case json::value_t::null:
        return types & tb_null;
    case json::value_t::boolean:
        return types & tb_boolean;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
        return types & (tb_integer | tb_number);
    case json::value_t::number_float:
        return (types & tb_number) || ((types & tb_integer) && is_integral(v));
    case json::value_t::string:
        return types & tb_string;
    case json::value_t::array:
        return types & tb_array;
    case json::value_t::object:
        return types & tb_object;
    default:
        return false;
    }
}

std::size_t utf8_length(const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s)
        if ((c & 0xC0u) != 0x80u)
            ++n;
    return n;
}

std::string short_dump(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60)
        s = s.substr(0, 57) + "...";
    return s;
}

CompiledNode compile_node(const json& node) {
    CompiledNode c;
    for (const auto& [key, value] : node.items())
        for (const auto& [name, bit] : k_keywords)
            if (key == name)
                c.keywords |= bit;
    auto member = [&](const char* key) {
        auto it = node.find(key);
        return it == node.end() ? nullptr : &*it;
    };
    c.properties = member("properties");
    c.required = member("required");
    c.additional = member("additionalProperties");
    const json* type = member("type");
    if (type && (type->is_string() || type->is_array())) {
        c.checks_type = true;
        for (const json& t : type->is_array() ? *type : json::array({*type})) {
            if (!t.is_string())
                continue;
            c.types |= type_bit(t.get_ref<const std::string&>());
            c.type_text += (c.type_text.empty() ? "" : " or ") + t.get<std::string>();
        }
    }
    return c;
}

// The default of a property schema, looking through $ref chains (a sibling default wins).
const json* find_default(const Validator::Impl& impl, const json& schema) {
    const json* s = &schema;
    for (int depth = 0; s && s->is_object() && depth < 16; ++depth) {
        if (auto it = s->find("default"); it != s->end())
            return &*it;
        auto ref = impl.refs.find(s);
        s = ref == impl.refs.end() ? nullptr : ref->second;
    }
    return nullptr;
}

void list_defaults(const Validator::Impl& impl, CompiledNode& c) {
    if (c.properties && c.properties->is_object())
        for (const auto& [key, sub] : c.properties->items())
            if (const json* def = find_default(impl, sub))
                c.defaults.emplace_back(key, def);
}

class Resolver {
public:
    explicit Resolver(Validator::Impl& impl) : impl_(impl) {}

    Result<void> walk(const json& node, const json& doc) {
        if (node.is_array()) {
            for (const auto& item : node)
                if (auto r = walk(item, doc); !r)
                    return r;
            return {};
        }
        if (!node.is_object())
            return {};
        impl_.nodes[&node] = compile_node(node);
        if (auto it = node.find("$ref"); it != node.end() && it->is_string()) {
            auto target = resolve(it->get<std::string>(), doc);
            if (!target)
                return target.take_error();
            impl_.refs[&node] = *target;
        }
        if (auto it = node.find("pattern"); it != node.end() && it->is_string()) {
            try {
                impl_.patterns.emplace(&node,
                                       std::regex(it->get<std::string>(), std::regex::ECMAScript));
            } catch (const std::regex_error&) {
                return Error{ErrorCode::schema_violation,
                             "schema pattern is not a valid regex: " + it->get<std::string>(),
                             {}};
            }
        }
        if (auto it = node.find("discriminator"); it != node.end() && it->is_object()) {
            if (auto m = it->find("mapping"); m != it->end() && m->is_object()) {
                for (const auto& [key, value] : m->items()) {
                    if (!value.is_string())
                        continue;
                    auto target = resolve(value.get<std::string>(), doc);
                    if (!target)
                        return target.take_error();
                    impl_.refs[&value] = *target;
                }
            }
        }
        for (const auto& [key, value] : node.items()) {
            // Values of these keywords are data, not schemas.
            if (key == "default" || key == "enum" || key == "const" || key == "examples" ||
                key == "discriminator")
                continue;
            if (auto r = walk(value, doc); !r)
                return r;
        }
        return {};
    }

    // The properties of every schema object that have a default: after every node is walked,
    // since a property's $ref may point at a node walked later.
    void collect_defaults() {
        for (auto& [schema, compiled] : impl_.nodes)
            list_defaults(impl_, compiled);
    }

private:
    Result<const json*> resolve(const std::string& ref, const json& doc) {
        const auto hash = ref.find('#');
        const std::string file = ref.substr(0, hash);
        const std::string fragment = hash == std::string::npos ? "" : ref.substr(hash + 1);
        const json* base = &doc;
        if (!file.empty()) {
            auto it = impl_.documents.find(file);
            if (it == impl_.documents.end())
                return Error{ErrorCode::schema_violation, "unresolved $ref " + ref, {}};
            base = &it->second;
        }
        if (fragment.empty())
            return base;
        try {
            const json::json_pointer ptr(fragment);
            if (!base->contains(ptr))
                return Error{ErrorCode::schema_violation, "unresolved $ref " + ref, {}};
            return &base->at(ptr);
        } catch (const json::exception&) {
            return Error{ErrorCode::schema_violation, "malformed $ref " + ref, {}};
        }
    }

    Validator::Impl& impl_;
};

struct Context {
    const Validator::Impl& impl;
    std::vector<FieldError>* errors;
    std::size_t max_errors;
    bool fill_defaults;

    bool full() const { return errors->size() >= max_errors; }
    void add(const std::string& path, std::string message) const {
        if (!full())
            errors->push_back({path, std::move(message)});
    }
};

class PathGuard {
public:
    PathGuard(std::string& path, std::string_view token) : path_(path), size_(path.size()) {
        path_ += '/';
        for (char c : token) { // RFC 6901 escaping, in place
            if (c == '~')
                path_ += "~0";
            else if (c == '/')
                path_ += "~1";
            else
                path_ += c;
        }
    }
    ~PathGuard() { path_.resize(size_); }
    PathGuard(const PathGuard&) = delete;
    PathGuard& operator=(const PathGuard&) = delete;

private:
    std::string& path_;
    std::size_t size_;
};

const json* follow_ref(const Validator::Impl& impl, const json& schema) {
    auto it = impl.refs.find(&schema);
    return it == impl.refs.end() ? nullptr : it->second;
}

// The compiled form of a schema object; one not seen at compile (none should be) is compiled here.
const CompiledNode& compiled_of(const Validator::Impl& impl, const json& schema,
                                CompiledNode& scratch) {
    if (auto it = impl.nodes.find(&schema); it != impl.nodes.end())
        return it->second;
    scratch = compile_node(schema);
    list_defaults(impl, scratch);
    return scratch;
}

void validate_node(const json& schema, json& inst, std::string& path, const Context& ctx);

void check_type(const CompiledNode& node, const json& inst, const std::string& path,
                const Context& ctx, bool& type_ok) {
    if (!node.checks_type || has_type(inst, node.types))
        return;
    ctx.add(path, "expected " + node.type_text + ", got " + kind_name(inst));
    type_ok = false;
}

void check_number(const json& schema, std::uint32_t kw, const json& inst, const std::string& path,
                  const Context& ctx) {
    if (!(kw & (kw_minimum | kw_maximum | kw_exclusive_minimum | kw_exclusive_maximum)))
        return;
    const double v = inst.get<double>();
    auto bound = [&](const char* key, auto violates, const char* op) {
        auto it = schema.find(key);
        if (it == schema.end() || !it->is_number())
            return;
        if (violates(v, it->get<double>()))
            ctx.add(path,
                    std::string("must be ") + op + " " + it->dump() + " (got " + inst.dump() + ")");
    };
    bound(
        "minimum", [](double x, double b) { return x < b; }, ">=");
    bound(
        "maximum", [](double x, double b) { return x > b; }, "<=");
    bound(
        "exclusiveMinimum", [](double x, double b) { return x <= b; }, ">");
    bound(
        "exclusiveMaximum", [](double x, double b) { return x >= b; }, "<");
}

void check_string(const json& schema, std::uint32_t kw, const json& inst, const std::string& path,
                  const Context& ctx) {
    if (!(kw & (kw_min_length | kw_max_length | kw_pattern)))
        return;
    const auto& s = inst.get_ref<const std::string&>();
    const std::size_t n = utf8_length(s);
    if (auto it = schema.find("minLength"); it != schema.end() && it->is_number()) {
        if (n < it->get<std::size_t>())
            ctx.add(path, "must be at least " + it->dump() + " characters long (got " +
                              std::to_string(n) + ")");
    }
    if (auto it = schema.find("maxLength"); it != schema.end() && it->is_number()) {
        if (n > it->get<std::size_t>()) {
            ctx.add(path, "must be at most " + it->dump() + " characters long (got " +
                              std::to_string(n) + ")");
            return; // already refused; the pattern below must not see an unbounded string
        }
    }
    if (auto it = ctx.impl.patterns.find(&schema); it != ctx.impl.patterns.end()) {
        // libstdc++'s std::regex matches by recursion, about one stack frame per character: a
        // 100,000-character string against "^[a-z][a-z0-9_]*$" overflowed an 8 MiB stack (a
        // sweep's "responses" in one 1 MiB request body took the server down).
        if (s.size() > kMaxPatternInputBytes) {
            ctx.add(path, "must be at most " + std::to_string(kMaxPatternInputBytes) +
                              " bytes long to be matched against the pattern " +
                              schema.at("pattern").get<std::string>() + " (got " +
                              std::to_string(s.size()) + ")");
            return;
        }
        if (!std::regex_search(s, it->second))
            ctx.add(path, "must match the pattern " + schema.at("pattern").get<std::string>() +
                              " (got " + short_dump(inst) + ")");
    }
}

void check_object(const CompiledNode& node, json& inst, std::string& path, const Context& ctx) {
    if (!(node.keywords & (kw_properties | kw_required | kw_additional)))
        return;
    const json* props = node.properties && node.properties->is_object() ? node.properties : nullptr;

    if (node.required && node.required->is_array()) {
        for (const auto& name : *node.required) {
            if (!name.is_string())
                continue;
            const auto& key = name.get_ref<const std::string&>();
            if (!inst.contains(key)) {
                PathGuard g(path, key);
                ctx.add(path, "required field '" + key + "' is missing");
            }
        }
    }

    if (ctx.fill_defaults) {
        for (const auto& [key, def] : node.defaults)
            if (!inst.contains(key))
                inst[key] = *def;
    }
    const json* extra = node.additional;
    for (auto& [key, value] : inst.items()) {
        if (ctx.full())
            return;
        PathGuard g(path, key);
        if (props) {
            if (auto p = props->find(key); p != props->end()) {
                validate_node(*p, value, path, ctx);
                continue;
            }
        }
        if (!extra)
            continue;
        if (extra->is_boolean()) {
            if (!extra->get<bool>())
                ctx.add(path, "unknown field '" + key + "'");
        } else if (extra->is_object()) {
            validate_node(*extra, value, path, ctx);
        }
    }
}

void check_array(const json& schema, std::uint32_t kw, json& inst, std::string& path,
                 const Context& ctx) {
    if (!(kw & (kw_items | kw_min_items | kw_max_items | kw_unique)))
        return;
    const std::string n = std::to_string(inst.size());
    if (auto it = schema.find("minItems"); it != schema.end() && it->is_number()) {
        if (inst.size() < it->get<std::size_t>())
            ctx.add(path, "must have at least " + it->dump() + " items (got " + n + ")");
    }
    if (auto it = schema.find("maxItems"); it != schema.end() && it->is_number()) {
        if (inst.size() > it->get<std::size_t>())
            ctx.add(path, "must have at most " + it->dump() + " items (got " + n + ")");
    }
    if (auto it = schema.find("uniqueItems");
        it != schema.end() && it->is_boolean() && it->get<bool>()) {
        for (std::size_t i = 0; i < inst.size(); ++i)
            for (std::size_t j = i + 1; j < inst.size(); ++j)
                if (inst[i] == inst[j]) {
                    PathGuard g(path, std::to_string(j));
                    ctx.add(path, "duplicate item " + short_dump(inst[j]));
                }
    }
    if (auto it = schema.find("items"); it != schema.end() && it->is_object()) {
        for (std::size_t i = 0; i < inst.size() && !ctx.full(); ++i) {
            PathGuard g(path, std::to_string(i));
            validate_node(*it, inst[i], path, ctx);
        }
    }
}

std::string list_values(const json& values) {
    std::string out;
    std::size_t shown = 0;
    for (const auto& v : values) {
        if (shown == 12) {
            out += ", ...";
            break;
        }
        if (shown++)
            out += ", ";
        out += v.dump();
    }
    return out;
}

// Tries one branch on a copy so that defaults filled by a failing branch do not leak.
bool try_branch(const json& branch, const json& inst, std::string& path, const Context& ctx,
                json& filled, std::vector<FieldError>& errors) {
    filled = inst;
    Context local{ctx.impl, &errors, ctx.max_errors, ctx.fill_defaults};
    validate_node(branch, filled, path, local);
    return errors.empty();
}

void check_combinators(const json& schema, std::uint32_t kw, json& inst, std::string& path,
                       const Context& ctx) {
    if (!(kw & (kw_all_of | kw_any_of | kw_one_of | kw_discriminator)))
        return;
    if (auto it = schema.find("allOf"); it != schema.end() && it->is_array())
        for (const auto& branch : *it)
            validate_node(branch, inst, path, ctx);

    const auto disc = schema.find("discriminator");
    if (disc != schema.end() && disc->is_object() && inst.is_object()) {
        const std::string prop = disc->value("propertyName", "");
        const auto mapping = disc->find("mapping");
        PathGuard g(path, prop);
        auto value = inst.find(prop);
        if (value == inst.end()) {
            ctx.add(path, "required field '" + prop + "' is missing");
        } else if (!value->is_string()) {
            ctx.add(path, std::string("expected string, got ") + kind_name(*value));
        } else if (mapping == disc->end() || !mapping->contains(value->get<std::string>())) {
            // An enum on the property may already have said so; one message per problem.
            for (const auto& e : *ctx.errors)
                if (e.path == path)
                    return;
            json names = json::array();
            if (mapping != disc->end())
                for (const auto& [k, v] : mapping->items())
                    names.push_back(k);
            ctx.add(path, "unknown " + prop + " " + value->dump() + " (expected one of " +
                              list_values(names) + ")");
        } else {
            const json& target_ref = mapping->at(value->get<std::string>());
            auto target = ctx.impl.refs.find(&target_ref);
            std::string outer = path.substr(0, path.rfind('/'));
            if (target != ctx.impl.refs.end())
                validate_node(*target->second, inst, outer, ctx);
        }
        return; // the discriminator replaces the oneOf trial
    }

    for (const char* key : {"oneOf", "anyOf"}) {
        auto it = schema.find(key);
        if (it == schema.end() || !it->is_array() || it->empty())
            continue;
        const bool one = std::string_view(key) == "oneOf";
        std::size_t matches = 0;
        json chosen;
        std::vector<FieldError> best;
        bool have_best = false;
        for (const auto& branch : *it) {
            json filled;
            std::vector<FieldError> errors;
            if (try_branch(branch, inst, path, ctx, filled, errors)) {
                if (matches++ == 0)
                    chosen = std::move(filled);
                if (!one)
                    break;
            } else if (!have_best || errors.size() < best.size()) {
                best = std::move(errors);
                have_best = true;
            }
        }
        if (matches == 0) {
            for (auto& e : best)
                ctx.add(e.path, std::move(e.message));
        } else if (one && matches > 1) {
            ctx.add(path, "matches more than one of the allowed forms");
        } else {
            inst = std::move(chosen);
        }
    }
}

void validate_node(const json& schema, json& inst, std::string& path, const Context& ctx) {
    if (ctx.full())
        return;
    if (schema.is_boolean()) {
        if (!schema.get<bool>())
            ctx.add(path, "no value is allowed here");
        return;
    }
    if (!schema.is_object())
        return;
    CompiledNode scratch;
    const CompiledNode& node = compiled_of(ctx.impl, schema, scratch);
    const std::uint32_t kw = node.keywords;
    if (kw & kw_ref)
        if (const json* target = follow_ref(ctx.impl, schema))
            validate_node(*target, inst, path, ctx);

    bool type_ok = true;
    check_type(node, inst, path, ctx, type_ok);
    if (!type_ok)
        return; // further checks would only repeat the type error

    if (kw & kw_const)
        if (auto it = schema.find("const"); it != schema.end() && inst != *it)
            ctx.add(path, "must be " + it->dump() + " (got " + short_dump(inst) + ")");
    if (!(kw & kw_enum)) {
    } else if (auto it = schema.find("enum"); it != schema.end() && it->is_array()) {
        bool found = false;
        for (const auto& v : *it)
            if (v == inst)
                found = true;
        if (!found)
            ctx.add(path, "must be one of " + list_values(*it) + " (got " + short_dump(inst) + ")");
    }
    if (inst.is_number())
        check_number(schema, kw, inst, path, ctx);
    if (inst.is_string())
        check_string(schema, kw, inst, path, ctx);
    if (inst.is_object())
        check_object(node, inst, path, ctx);
    if (inst.is_array())
        check_array(schema, kw, inst, path, ctx);
    check_combinators(schema, kw, inst, path, ctx);
}

} // namespace

std::string escape_pointer_token(std::string_view token) {
    std::string out;
    out.reserve(token.size());
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

Result<Validator>
Validator::compile(std::string_view schema_text,
                   const std::vector<std::pair<std::string, std::string_view>>& others) {
    auto impl = std::make_shared<Impl>();
    try {
        impl->documents.emplace("", json::parse(schema_text));
        for (const auto& [name, text] : others)
            impl->documents.emplace(name, json::parse(text));
    } catch (const json::exception& e) {
        return Error{ErrorCode::schema_violation,
                     "schema is not valid JSON: " + strip_exception_prefix(e.what()),
                     {}};
    }
    Resolver resolver(*impl);
    for (const auto& [name, doc] : impl->documents)
        if (auto r = resolver.walk(doc, doc); !r)
            return r.take_error();
    resolver.collect_defaults();
    impl->root = &impl->documents.at("");
    return Validator(std::move(impl));
}

Validation Validator::validate(std::string_view document, const ValidateOptions& options) const {
    return validate_into(document, options, nullptr);
}

Validation Validator::validate_into(std::string_view document, const ValidateOptions& options,
                                    json* parsed) const {
    Validation out;
    if (json_nesting_depth(document) > kMaxJsonDepth) {
        out.json_ok = false;
        out.json_error = "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
        return out;
    }
    json inst;
    try {
        inst = json::parse(document);
    } catch (const json::exception& e) {
        out.json_ok = false;
        out.json_error = strip_exception_prefix(e.what());
        return out;
    }
    std::string path;
    path.reserve(128);
    Context ctx{*impl_, &out.errors, options.max_errors == 0 ? 1 : options.max_errors,
                options.fill_defaults};
    validate_node(*impl_->root, inst, path, ctx);
    if (out.errors.empty()) {
        if (options.canonical)
            out.canonical_json = inst.dump();
        if (parsed)
            *parsed = std::move(inst);
    }
    return out;
}

Result<std::string> check_document(SchemaId id, std::string_view document, bool fill_defaults) {
    return check_document(id, document, fill_defaults, nullptr);
}

namespace {

Result<std::string> check(SchemaId id, std::string_view document, const ValidateOptions& options,
                          json* parsed) {
    Validation v = embedded_validator(id).validate_into(document, options, parsed);
    if (!v.json_ok)
        return Error::at(ErrorCode::invalid_json, "",
                         "document is not valid JSON: " + v.json_error);
    if (!v.errors.empty()) {
        Error e{ErrorCode::schema_violation, "", std::move(v.errors)};
        e.message =
            e.fields.size() == 1
                ? (e.fields[0].path.empty() ? "" : e.fields[0].path + ": ") + e.fields[0].message
                : std::to_string(e.fields.size()) + " problems in the document; see errors";
        return e;
    }
    return std::move(v.canonical_json);
}

} // namespace

Result<std::string> check_document(SchemaId id, std::string_view document, bool fill_defaults,
                                   json* parsed) {
    ValidateOptions options;
    options.fill_defaults = fill_defaults;
    return check(id, document, options, parsed);
}

Result<void> check_as_sent(SchemaId id, std::string_view document, json* parsed) {
    ValidateOptions options;
    options.canonical = false;
    auto checked = check(id, document, options, parsed);
    if (!checked)
        return checked.take_error();
    return {};
}

} // namespace sowsim::schema
