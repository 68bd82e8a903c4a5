// Encodes a TraceContent as HDF5 file bytes without the HDF5 library: the earliest format
// (superblock version 0, version-1 object headers, symbol-table groups, one global heap
// collection for the strings, contiguous raw data), which every HDF5 reader opens.
//
// Why: an analytic trace is ~25 small datasets and ~70 attributes, and the library spends
// ~0.4-1 ms of CPU on them (property lookups, metadata cache, free-space tracking), the largest
// cost of an analytic job in the worker. The layout here is the "HDF5 File Format
// Specification Version 3.0" (The HDF Group), sections II.A (superblock), III.A.1 (version 1
// B-trees), III.B (group symbol table nodes), III.D (local heaps), III.E (global heap),
// IV.A.1.a (version 1 object headers) and IV.A.2 (header messages). Content with chunked or
// compressed datasets (DEM frames) stays with the library writer (image_writer.cpp).
#include "image_direct.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <map>
#include <memory>

namespace sowsim::trace::detail {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the direct HDF5 writer copies little-endian numbers as they are in memory");

constexpr std::uint64_t kUndefinedAddress = ~std::uint64_t{0};
// The local heap's "no free block" marker (H5HL_FREE_NULL in the library).
constexpr std::uint64_t kNoFreeBlock = 1;
constexpr std::uint16_t kGroupInternalK = 16; // B-tree node width: 2K children, one used
constexpr std::size_t kSymbolEntryBytes = 40;
constexpr std::size_t kGlobalHeapMinBytes = 4096;
constexpr std::size_t kMaxHeapObjects = 65535; // object indices are 16 bits

std::size_t pad8(std::size_t n) {
    return (n + 7) & ~std::size_t{7};
}

// The file under construction; blocks are appended at 8-byte aligned addresses and patched
// once the addresses they point at are known.
class Bytes {
public:
    std::size_t allocate(std::size_t n) {
        const std::size_t at = pad8(data_.size());
        data_.resize(at + pad8(n), '\0');
        return at;
    }
    void put(std::size_t at, const void* src, std::size_t n) { std::memcpy(&data_[at], src, n); }
    template <class T> void put_le(std::size_t at, T value) { put(at, &value, sizeof value); }
    std::size_t size() const { return data_.size(); }
    std::string take() { return std::move(data_); }

private:
    std::string data_;
};

// A message body assembled before its object header is placed.
class Message {
public:
    explicit Message(std::uint16_t type) : type_(type) {}
    template <class T> Message& le(T value) {
        const auto at = body_.size();
        body_.resize(at + sizeof value);
        std::memcpy(&body_[at], &value, sizeof value);
        return *this;
    }
    Message& raw(std::string_view bytes) {
        body_.append(bytes);
        return *this;
    }
    Message& align() {
        body_.resize(pad8(body_.size()), '\0');
        return *this;
    }
    std::uint16_t type() const { return type_; }
    const std::string& body() const { return body_; }

private:
    std::uint16_t type_;
    std::string body_;
};

enum class Scalar { f64, i64, u64, i32, str };

// Datatype message bodies (IV.A.2.d, version 1).
std::string datatype_bytes(Scalar scalar) {
    Message m(0x0003);
    switch (scalar) {
    case Scalar::f64:
        // Class 1 floating point; bit field: little-endian, implied-msb mantissa
        // normalisation (bits 4-5 = 2), sign at bit 63.
        m.le<std::uint8_t>(0x11).le<std::uint8_t>(0x20).le<std::uint8_t>(63).le<std::uint8_t>(0);
        m.le<std::uint32_t>(8).le<std::uint16_t>(0).le<std::uint16_t>(64);
        m.le<std::uint8_t>(52).le<std::uint8_t>(11).le<std::uint8_t>(0).le<std::uint8_t>(52);
        m.le<std::uint32_t>(1023);
        break;
    case Scalar::i64:
    case Scalar::u64:
    case Scalar::i32: {
        const bool is_signed = scalar != Scalar::u64;
        const std::uint32_t bytes = scalar == Scalar::i32 ? 4 : 8;
        m.le<std::uint8_t>(0x10).le<std::uint8_t>(is_signed ? 0x08 : 0x00).le<std::uint16_t>(0);
        m.le<std::uint32_t>(bytes).le<std::uint16_t>(0).le<std::uint16_t>(
            static_cast<std::uint16_t>(8 * bytes));
        break;
    }
    case Scalar::str:
        // Class 9 variable length, type string, null-terminated padding, UTF-8; on disk a
        // 4-byte length and a global heap id (collection address, 4-byte index); the base
        // type is an unsigned byte.
        m.le<std::uint8_t>(0x19).le<std::uint8_t>(0x01).le<std::uint8_t>(0x01).le<std::uint8_t>(0);
        m.le<std::uint32_t>(16);
        m.le<std::uint8_t>(0x10).le<std::uint8_t>(0).le<std::uint16_t>(0);
        m.le<std::uint32_t>(1).le<std::uint16_t>(0).le<std::uint16_t>(8);
        break;
    }
    return m.body();
}

// Dataspace message body (IV.A.2.b, version 1): rank 0 is a scalar.
std::string dataspace_bytes(const std::vector<std::uint64_t>& shape) {
    Message m(0x0001);
    m.le<std::uint8_t>(1).le<std::uint8_t>(static_cast<std::uint8_t>(shape.size()));
    m.le<std::uint8_t>(0).le<std::uint8_t>(0).le<std::uint32_t>(0);
    for (auto d : shape)
        m.le<std::uint64_t>(d);
    return m.body();
}

// Every string of the file in one global heap collection (III.E), indices from 1.
class StringHeap {
public:
    std::uint32_t add(std::string_view s) {
        strings_.emplace_back(s);
        return static_cast<std::uint32_t>(strings_.size());
    }
    std::size_t count() const { return strings_.size(); }
    // Places the collection; string k's heap id is (address(), k).
    void write(Bytes& file) {
        std::size_t used = 16;
        for (const auto& s : strings_)
            used += 16 + pad8(s.size());
        const std::size_t size = std::max(kGlobalHeapMinBytes, used);
        address_ = file.allocate(size);
        file.put(address_, "GCOL", 4);
        file.put_le<std::uint8_t>(address_ + 4, 1);
        file.put_le<std::uint64_t>(address_ + 8, size);
        std::size_t at = address_ + 16;
        for (std::size_t k = 0; k < strings_.size(); ++k) {
            file.put_le<std::uint16_t>(at, static_cast<std::uint16_t>(k + 1));
            file.put_le<std::uint16_t>(at + 2, 1); // reference count
            file.put_le<std::uint64_t>(at + 8, strings_[k].size());
            if (!strings_[k].empty())
                file.put(at + 16, strings_[k].data(), strings_[k].size());
            at += 16 + pad8(strings_[k].size());
        }
        // The rest is the free-space object (index 0), its size counting its own header.
        if (size - used >= 16)
            file.put_le<std::uint64_t>(at + 8, size - used);
    }
    std::uint64_t address() const { return address_; }
    std::size_t length(std::uint32_t index) const { return strings_[index - 1].size(); }

private:
    std::vector<std::string> strings_;
    std::uint64_t address_ = kUndefinedAddress;
};

// A variable-length string's 16 bytes in a dataset or attribute.
void put_string_ref(std::string& out, const StringHeap& heap, std::uint32_t index) {
    const std::uint32_t length = static_cast<std::uint32_t>(heap.length(index));
    const std::uint64_t address = heap.address();
    out.append(reinterpret_cast<const char*>(&length), 4);
    out.append(reinterpret_cast<const char*>(&address), 8);
    out.append(reinterpret_cast<const char*>(&index), 4);
}

struct PendingAttribute {
    const Attribute* attribute;
    std::uint32_t string_index = 0; // for string values
};

struct Node {
    // Groups: children by name (std::map keeps them in the byte order HDF5 searches in).
    std::map<std::string, std::unique_ptr<Node>, std::less<>> children;
    const DatasetSpec* dataset = nullptr;
    std::vector<PendingAttribute> attributes;
    std::vector<std::uint32_t> string_data; // heap indices of a string dataset's elements
    // Placed addresses.
    std::uint64_t header = kUndefinedAddress;
    std::uint64_t btree = kUndefinedAddress;
    std::uint64_t local_heap = kUndefinedAddress;
    bool is_group() const { return dataset == nullptr; }
};

Error bad_content(const std::string& path, const std::string& why) {
    return Error::at(ErrorCode::internal, path, "direct HDF5 writer: '" + path + "' " + why);
}

// "" (the parent of "/x") and "/" are the root.
Result<Node*> find_or_make_group(Node& root, std::string_view path) {
    if (!path.empty() && path.front() != '/')
        return bad_content(std::string(path), "group path must be absolute");
    Node* at = &root;
    std::size_t pos = 1;
    while (pos < path.size()) {
        const auto end = std::min(path.find('/', pos), path.size());
        const auto name = path.substr(pos, end - pos);
        if (name.empty())
            return bad_content(std::string(path), "empty path component");
        auto it = at->children.find(name);
        if (it == at->children.end())
            it = at->children.emplace(std::string(name), std::make_unique<Node>()).first;
        if (!it->second->is_group())
            return bad_content(std::string(path), "a dataset has this name");
        at = it->second.get();
        pos = end + 1;
    }
    return at;
}

class Encoder {
public:
    explicit Encoder(std::uint16_t leaf_k) : leaf_k_(leaf_k) {}

    std::uint32_t add_string(std::string_view s) { return heap_.add(s); }
    std::size_t strings() const { return heap_.count(); }

    std::string encode(Node& root) {
        file_.allocate(96); // superblock, written last
        heap_.write(file_);
        place(root);
        const std::uint64_t eof = file_.size();
        file_.put(0, "\x89HDF\r\n\x1a\n", 8);
        // Versions (superblock, free space, root entry, reserved, shared header) all 0; 8-byte
        // offsets and lengths.
        file_.put_le<std::uint8_t>(13, 8);
        file_.put_le<std::uint8_t>(14, 8);
        file_.put_le<std::uint16_t>(16, leaf_k_);
        file_.put_le<std::uint16_t>(18, kGroupInternalK);
        file_.put_le<std::uint64_t>(24, 0);                 // base address
        file_.put_le<std::uint64_t>(32, kUndefinedAddress); // free-space info
        file_.put_le<std::uint64_t>(40, eof);
        file_.put_le<std::uint64_t>(48, kUndefinedAddress); // driver info
        // Root group symbol table entry, with the cached B-tree and heap addresses.
        file_.put_le<std::uint64_t>(56, 0);
        file_.put_le<std::uint64_t>(64, root.header);
        file_.put_le<std::uint32_t>(72, 1);
        file_.put_le<std::uint64_t>(80, root.btree);
        file_.put_le<std::uint64_t>(88, root.local_heap);
        return file_.take();
    }

private:
    Message attribute_message(const PendingAttribute& p) {
        const Attribute& a = *p.attribute;
        Scalar scalar = Scalar::str;
        std::string data;
        if (std::holds_alternative<std::string>(a.value)) {
            put_string_ref(data, heap_, p.string_index);
        } else if (const auto* d = std::get_if<double>(&a.value)) {
            scalar = Scalar::f64;
            data.assign(reinterpret_cast<const char*>(d), 8);
        } else if (const auto* i = std::get_if<std::int64_t>(&a.value)) {
            scalar = Scalar::i64;
            data.assign(reinterpret_cast<const char*>(i), 8);
        } else {
            scalar = Scalar::u64;
            data.assign(reinterpret_cast<const char*>(&std::get<std::uint64_t>(a.value)), 8);
        }
        const std::string type = datatype_bytes(scalar);
        const std::string space = dataspace_bytes({});
        Message m(0x000C); // attribute, version 1 (IV.A.2.m)
        m.le<std::uint8_t>(1).le<std::uint8_t>(0);
        m.le<std::uint16_t>(static_cast<std::uint16_t>(a.name.size() + 1));
        m.le<std::uint16_t>(static_cast<std::uint16_t>(type.size()));
        m.le<std::uint16_t>(static_cast<std::uint16_t>(space.size()));
        m.raw(a.name).le<std::uint8_t>(0).align();
        m.raw(type).align();
        m.raw(space).align();
        m.raw(data).align();
        return m;
    }

    // A version-1 object header holding exactly its messages.
    std::uint64_t write_header(const std::vector<Message>& messages) {
        std::size_t body = 0;
        for (const auto& m : messages)
            body += 8 + pad8(m.body().size());
        const std::size_t at = file_.allocate(16 + body);
        file_.put_le<std::uint8_t>(at, 1);
        file_.put_le<std::uint16_t>(at + 2, static_cast<std::uint16_t>(messages.size()));
        file_.put_le<std::uint32_t>(at + 4, 1); // reference count
        file_.put_le<std::uint32_t>(at + 8, static_cast<std::uint32_t>(body));
        std::size_t p = at + 16;
        for (const auto& m : messages) {
            file_.put_le<std::uint16_t>(p, m.type());
            file_.put_le<std::uint16_t>(p + 2, static_cast<std::uint16_t>(pad8(m.body().size())));
            file_.put(p + 8, m.body().data(), m.body().size());
            p += 8 + pad8(m.body().size());
        }
        return at;
    }

    void place_dataset(Node& node) {
        const DatasetSpec& spec = *node.dataset;
        Scalar scalar = Scalar::str;
        std::string_view raw;
        std::string strings;
        std::visit(
            [&](const auto& values) {
                using V = std::decay_t<decltype(values)>;
                if constexpr (std::is_same_v<V, std::vector<std::string>>) {
                    for (auto index : node.string_data)
                        put_string_ref(strings, heap_, index);
                    raw = strings;
                } else {
                    using T = std::remove_cv_t<typename V::element_type>;
                    scalar = std::is_same_v<T, double>         ? Scalar::f64
                             : std::is_same_v<T, std::int64_t> ? Scalar::i64
                                                               : Scalar::i32;
                    raw = {reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)};
                }
            },
            spec.data);
        std::uint64_t data_at = kUndefinedAddress;
        if (!raw.empty()) {
            data_at = file_.allocate(raw.size());
            file_.put(data_at, raw.data(), raw.size());
        }
        std::vector<Message> messages;
        messages.emplace_back(0x0001).raw(dataspace_bytes(spec.shape));
        messages.emplace_back(0x0003).raw(datatype_bytes(scalar));
        // Layout, version 3 (IV.A.2.i): contiguous at data_at, raw.size() bytes.
        messages.emplace_back(0x0008)
            .le<std::uint8_t>(3)
            .le<std::uint8_t>(1)
            .le<std::uint64_t>(data_at)
            .le<std::uint64_t>(raw.size());
        for (const auto& a : node.attributes)
            messages.push_back(attribute_message(a));
        node.header = write_header(messages);
    }

    void place(Node& node) {
        if (!node.is_group()) {
            place_dataset(node);
            return;
        }
        for (auto& [name, child] : node.children)
            place(*child);
        // Local heap (III.D): the empty name at offset 0, then each child's name.
        std::size_t heap_bytes = 8;
        for (const auto& [name, child] : node.children)
            heap_bytes += pad8(name.size() + 1);
        const std::size_t heap_at = file_.allocate(32 + heap_bytes);
        file_.put(heap_at, "HEAP", 4);
        file_.put_le<std::uint64_t>(heap_at + 8, heap_bytes);
        file_.put_le<std::uint64_t>(heap_at + 16, kNoFreeBlock);
        file_.put_le<std::uint64_t>(heap_at + 24, heap_at + 32);
        std::vector<std::uint64_t> name_offsets;
        std::size_t offset = 8;
        for (const auto& [name, child] : node.children) {
            file_.put(heap_at + 32 + offset, name.data(), name.size());
            name_offsets.push_back(offset);
            offset += pad8(name.size() + 1);
        }
        // One symbol table node (III.B) holding every child, sorted by name.
        const std::size_t snod_at =
            file_.allocate(8 + 2 * std::size_t{leaf_k_} * kSymbolEntryBytes);
        file_.put(snod_at, "SNOD", 4);
        file_.put_le<std::uint8_t>(snod_at + 4, 1);
        file_.put_le<std::uint16_t>(snod_at + 6, static_cast<std::uint16_t>(node.children.size()));
        std::size_t k = 0;
        for (const auto& [name, child] : node.children) {
            const std::size_t e = snod_at + 8 + k * kSymbolEntryBytes;
            file_.put_le<std::uint64_t>(e, name_offsets[k]);
            file_.put_le<std::uint64_t>(e + 8, child->header);
            ++k; // cache type 0: nothing cached in the scratch pad
        }
        // A version-1 B-tree (III.A.1) of one leaf: keys "" and the last name around the node.
        const std::size_t tree_at = file_.allocate(24 + (2 * std::size_t{kGroupInternalK} + 1) * 8 +
                                                   2 * std::size_t{kGroupInternalK} * 8);
        file_.put(tree_at, "TREE", 4);
        file_.put_le<std::uint16_t>(tree_at + 6, node.children.empty() ? 0 : 1);
        file_.put_le<std::uint64_t>(tree_at + 8, kUndefinedAddress);
        file_.put_le<std::uint64_t>(tree_at + 16, kUndefinedAddress);
        if (!node.children.empty()) {
            file_.put_le<std::uint64_t>(tree_at + 24, 0);
            file_.put_le<std::uint64_t>(tree_at + 32, snod_at);
            file_.put_le<std::uint64_t>(tree_at + 40, name_offsets.back());
        }
        node.btree = tree_at;
        node.local_heap = heap_at;
        std::vector<Message> messages;
        messages.emplace_back(0x0011).le<std::uint64_t>(tree_at).le<std::uint64_t>(heap_at);
        for (const auto& a : node.attributes)
            messages.push_back(attribute_message(a));
        node.header = write_header(messages);
    }

    std::uint16_t leaf_k_;
    Bytes file_;
    StringHeap heap_;
};

std::uint64_t element_bytes(const DatasetSpec& spec) {
    return std::visit(
        [](const auto& values) -> std::uint64_t {
            using V = std::decay_t<decltype(values)>;
            if constexpr (std::is_same_v<V, std::vector<std::string>>)
                return 16;
            else
                return sizeof(typename V::element_type);
        },
        spec.data);
}

std::uint64_t element_count(const DatasetSpec& spec) {
    return std::visit([](const auto& values) -> std::uint64_t { return values.size(); }, spec.data);
}

} // namespace

bool direct_writer_fits(const TraceContent& content, std::uint64_t max_dataset_bytes) {
    std::size_t strings = content.root_attributes.size() + content.group_descriptions.size() +
                          content.group_attributes.size();
    for (const auto& spec : content.datasets) {
        if (spec.compress || element_count(spec) * element_bytes(spec) > max_dataset_bytes)
            return false;
        strings += 3 + spec.attributes.size();
        if (const auto* s = std::get_if<std::vector<std::string>>(&spec.data))
            strings += s->size();
    }
    return strings < kMaxHeapObjects;
}

Result<std::string> write_image_direct(const TraceContent& content) {
    Node root;
    for (const auto& a : content.root_attributes)
        root.attributes.push_back({&a});
    // Dataset attributes in the library writer's order: units, description, the rest. Their
    // Attribute values live here until the image is encoded.
    std::vector<std::unique_ptr<Attribute>> owned;
    for (const auto& spec : content.datasets) {
        if (spec.path.size() < 2 || spec.path.front() != '/' || spec.shape.empty() ||
            spec.shape.size() > 2)
            return bad_content(spec.path, "bad dataset path or shape");
        std::uint64_t elements = 1;
        for (auto d : spec.shape)
            elements *= d;
        if (elements != element_count(spec))
            return bad_content(spec.path, "data size does not match shape");
        const auto slash = spec.path.rfind('/');
        auto parent = find_or_make_group(root, std::string_view(spec.path).substr(0, slash));
        if (!parent)
            return parent.take_error();
        auto [it, made] =
            (*parent)->children.emplace(spec.path.substr(slash + 1), std::make_unique<Node>());
        if (!made)
            return bad_content(spec.path, "written twice, or a group has this name");
        Node& node = *it->second;
        node.dataset = &spec;
        const bool numeric = !std::holds_alternative<std::vector<std::string>>(spec.data);
        if (numeric || !spec.units.empty()) {
            owned.push_back(std::make_unique<Attribute>(Attribute{"units", spec.units}));
            node.attributes.push_back({owned.back().get()});
        }
        if (!spec.description.empty()) {
            owned.push_back(
                std::make_unique<Attribute>(Attribute{"description", spec.description}));
            node.attributes.push_back({owned.back().get()});
        }
        for (const auto& a : spec.attributes)
            node.attributes.push_back({&a});
    }
    for (const auto& g : content.group_descriptions) {
        auto group = find_or_make_group(root, g.name);
        if (!group)
            return group.take_error();
        Node* at = *group;
        owned.push_back(std::make_unique<Attribute>(Attribute{"description", g.value}));
        at->attributes.push_back({owned.back().get()});
    }
    for (const auto& ga : content.group_attributes) {
        auto group = find_or_make_group(root, ga.group);
        if (!group)
            return group.take_error();
        (*group)->attributes.push_back({&ga.attribute});
    }

    // The widest group sets the symbol table node size (2K entries) for the whole file.
    std::size_t widest = 0;
    std::vector<Node*> stack{&root};
    while (!stack.empty()) {
        Node* n = stack.back();
        stack.pop_back();
        widest = std::max(widest, n->children.size());
        for (auto& [name, child] : n->children)
            stack.push_back(child.get());
    }
    if (widest > 2 * std::size_t{0xFFFF})
        return bad_content("/", "a group with more children than one symbol table node holds");
    Encoder encoder(static_cast<std::uint16_t>(std::max<std::size_t>(4, (widest + 1) / 2)));

    // Strings to the global heap, every attribute name unique per object as HDF5 requires.
    stack.assign(1, &root);
    while (!stack.empty()) {
        Node* n = stack.back();
        stack.pop_back();
        for (std::size_t i = 0; i < n->attributes.size(); ++i) {
            for (std::size_t j = 0; j < i; ++j)
                if (n->attributes[j].attribute->name == n->attributes[i].attribute->name)
                    return bad_content(n->attributes[i].attribute->name,
                                       "attribute written twice on one object");
            if (const auto* s = std::get_if<std::string>(&n->attributes[i].attribute->value))
                n->attributes[i].string_index = encoder.add_string(*s);
        }
        if (n->dataset != nullptr)
            if (const auto* s = std::get_if<std::vector<std::string>>(&n->dataset->data))
                for (const auto& value : *s)
                    n->string_data.push_back(encoder.add_string(value));
        for (auto& [name, child] : n->children)
            stack.push_back(child.get());
    }
    if (encoder.strings() >= kMaxHeapObjects)
        return bad_content("/", "more strings than one global heap collection indexes");
    return encoder.encode(root);
}

} // namespace sowsim::trace::detail
