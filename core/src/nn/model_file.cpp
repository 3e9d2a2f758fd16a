// The versioned model file and the NumPy .npz export.
#include "headmotion/model_file.h"

#include <array>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/table.h"

namespace headmotion {

namespace {

constexpr char kMagic[8] = {'H', 'M', 'M', 'O', 'D', 'E', 'L', '\0'};
constexpr std::size_t kHeaderSize = 8 + 4 + 8;
constexpr std::uint32_t kMaxLayers = 1000;
constexpr std::uint32_t kMaxWidth = 1u << 24;
constexpr std::uint32_t kMaxName = 4096;

enum : std::uint8_t { kNet = 1, kVector = 2, kText = 3 };

const std::array<std::uint32_t, 256>& crcTable() {
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    return table;
}

// ---- little-endian writing --------------------------------------------------------------------

void putU8(std::string& out, std::uint8_t v) { out.push_back(char(v)); }
void putU16(std::string& out, std::uint16_t v) {
    for (int i = 0; i < 2; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}
void putU32(std::string& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}
void putU64(std::string& out, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}
void putFloats(std::string& out, const float* data, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, &data[i], 4);
        putU32(out, bits);
    }
}
void putName(std::string& out, const std::string& name) {
    putU32(out, std::uint32_t(name.size()));
    out += name;
}

std::uint8_t activationCode(nn::Activation a) {
    switch (a) {
    case nn::Activation::Linear: return 0;
    case nn::Activation::Tanh: return 1;
    case nn::Activation::Relu: return 2;
    case nn::Activation::Sigmoid: return 3;
    }
    return 0;
}

// ---- bounds-checked reading -------------------------------------------------------------------

class Reader {
public:
    Reader(const std::string& bytes, const std::string& name, std::size_t begin, std::size_t end)
        : bytes_(bytes), name_(name), pos_(begin), end_(end) {}

    std::size_t pos() const { return pos_; }
    std::size_t left() const { return end_ - pos_; }

    [[noreturn]] void fail(const std::string& what, std::size_t at) const {
        failInput(name_, "byte " + std::to_string(at), what);
    }
    void need(std::uint64_t count, const std::string& what) const {
        if (count > left())
            fail("truncated: " + what + " needs " + std::to_string(count) + " bytes, only " + std::to_string(left()) +
                     " left",
                 pos_);
    }
    std::uint64_t unsignedLE(int width, const std::string& what) {
        need(std::uint64_t(width), what);
        std::uint64_t v = 0;
        for (int i = 0; i < width; ++i) v |= std::uint64_t(std::uint8_t(bytes_[pos_ + std::size_t(i)])) << (8 * i);
        pos_ += std::size_t(width);
        return v;
    }
    std::uint8_t u8(const std::string& what) { return std::uint8_t(unsignedLE(1, what)); }
    std::uint32_t u32(const std::string& what) { return std::uint32_t(unsignedLE(4, what)); }
    std::uint64_t u64(const std::string& what) { return unsignedLE(8, what); }
    std::string bytes(std::uint64_t count, const std::string& what) {
        need(count, what);
        std::string s = bytes_.substr(pos_, std::size_t(count));
        pos_ += std::size_t(count);
        return s;
    }
    // Reads `count` float32 values, rejecting NaN/Inf (a model with them cannot predict).
    void floats(float* dest, std::uint64_t count, const std::string& what) {
        need(count * 4, what);
        for (std::uint64_t i = 0; i < count; ++i) {
            std::uint32_t bits = std::uint32_t(unsignedLE(4, what));
            std::memcpy(&dest[i], &bits, 4);
            if (!std::isfinite(dest[i])) fail(what + " contains a non-finite value", pos_ - 4);
        }
    }

private:
    const std::string& bytes_;
    const std::string& name_;
    std::size_t pos_, end_;
};

nn::Mlp readNet(Reader& r, const std::string& entry) {
    const std::size_t at = r.pos();
    const std::uint32_t layerCount = r.u32("the layer count of net '" + entry + "'");
    if (layerCount == 0 || layerCount > kMaxLayers)
        r.fail("net '" + entry + "' declares " + std::to_string(layerCount) + " layers (allowed 1.." +
                   std::to_string(kMaxLayers) + ")",
               at);
    nn::Mlp net;
    for (std::uint32_t l = 0; l < layerCount; ++l) {
        const std::string what = "net '" + entry + "' layer " + std::to_string(l);
        const std::size_t sizeAt = r.pos();
        const std::uint32_t in = r.u32(what + " input size"), out = r.u32(what + " output size");
        if (in == 0 || out == 0 || in > kMaxWidth || out > kMaxWidth)
            r.fail(what + " has sizes " + std::to_string(in) + "×" + std::to_string(out) + " (each must be 1.." +
                       std::to_string(kMaxWidth) + ")",
                   sizeAt);
        if (l > 0 && int(in) != net.layers.back().outputSize())
            r.fail(what + " takes " + std::to_string(in) + " inputs but the layer before gives " +
                       std::to_string(net.layers.back().outputSize()),
                   sizeAt);
        const std::size_t actAt = r.pos();
        const std::uint8_t act = r.u8(what + " activation");
        if (act > 3) r.fail(what + " has unknown activation code " + std::to_string(act), actAt);
        // Checked against the bytes present before allocating anything.
        r.need((std::uint64_t(in) * out + out) * 4, what + " weights and biases");
        nn::DenseLayer<float> layer;
        layer.activation = act == 0   ? nn::Activation::Linear
                           : act == 1 ? nn::Activation::Tanh
                           : act == 2 ? nn::Activation::Relu
                                      : nn::Activation::Sigmoid;
        layer.weight.resize(out, in);
        layer.bias.resize(out);
        r.floats(layer.weight.data(), std::uint64_t(in) * out, what + " weights");
        r.floats(layer.bias.data(), out, what + " biases");
        net.layers.push_back(std::move(layer));
    }
    return net;
}

// ---- npy / zip --------------------------------------------------------------------------------

std::string npyHeader(const std::string& descr, const std::string& shape) {
    std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
    // Magic (6) + version (2) + length (2) + dict + padding + '\n' is a multiple of 64.
    std::size_t total = 10 + dict.size() + 1;
    dict.append((64 - total % 64) % 64, ' ');
    dict.push_back('\n');
    std::string out("\x93NUMPY\x01\x00", 8);
    putU16(out, std::uint16_t(dict.size()));
    return out + dict;
}

std::string npyFloats(const float* data, std::size_t count, const std::string& shape) {
    std::string out = npyHeader("<f4", shape);
    putFloats(out, data, count);
    return out;
}

// UTF-8 → code points (invalid bytes become U+FFFD), for NumPy's '<U' strings.
std::u32string decodeUtf8(const std::string& s) {
    std::u32string out;
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = (unsigned char)s[i];
        int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        char32_t cp = len == 1 ? c : len == 2 ? (c & 0x1f) : len == 3 ? (c & 0x0f) : (c & 0x07);
        bool ok = len > 0 && i + std::size_t(len) <= s.size();
        for (int k = 1; ok && k < len; ++k) {
            const unsigned char cc = (unsigned char)s[i + std::size_t(k)];
            if ((cc >> 6) != 2) ok = false;
            cp = (cp << 6) | (cc & 0x3f);
        }
        if (!ok) {
            out.push_back(0xFFFD);
            ++i;
        } else {
            out.push_back(cp);
            i += std::size_t(len);
        }
    }
    return out;
}

std::string npyStrings(const std::vector<std::u32string>& items, const std::string& shape) {
    std::size_t width = 1;
    for (const auto& s : items) width = std::max(width, s.size());
    std::string out = npyHeader("<U" + std::to_string(width), shape);
    for (const auto& s : items)
        for (std::size_t k = 0; k < width; ++k) putU32(out, k < s.size() ? std::uint32_t(s[k]) : 0u);
    return out;
}

struct ZipEntry {
    std::string name;
    std::string data;
};

std::string buildZip(const std::vector<ZipEntry>& entries, const std::string& path) {
    if (entries.size() >= 0xffff) failInput(path, "", "too many arrays for a zip file (" + std::to_string(entries.size()) + ")");
    std::string out, central;
    const std::uint16_t dosTime = 0, dosDate = (1 << 5) | 1;  // 1980-01-01: reproducible bytes
    for (const auto& e : entries) {
        if (out.size() + e.data.size() + e.name.size() + 64 > 0xffffffffull)
            failInput(path, "", "the model is too large for a zip file without zip64");
        const std::uint32_t crc = crc32(e.data.data(), e.data.size());
        const std::uint32_t offset = std::uint32_t(out.size());
        putU32(out, 0x04034b50);
        putU16(out, 20);
        putU16(out, 0);  // flags
        putU16(out, 0);  // stored
        putU16(out, dosTime);
        putU16(out, dosDate);
        putU32(out, crc);
        putU32(out, std::uint32_t(e.data.size()));
        putU32(out, std::uint32_t(e.data.size()));
        putU16(out, std::uint16_t(e.name.size()));
        putU16(out, 0);
        out += e.name;
        out += e.data;

        putU32(central, 0x02014b50);
        putU16(central, 20);  // made by
        putU16(central, 20);  // needed
        putU16(central, 0);
        putU16(central, 0);
        putU16(central, dosTime);
        putU16(central, dosDate);
        putU32(central, crc);
        putU32(central, std::uint32_t(e.data.size()));
        putU32(central, std::uint32_t(e.data.size()));
        putU16(central, std::uint16_t(e.name.size()));
        putU16(central, 0);  // extra
        putU16(central, 0);  // comment
        putU16(central, 0);  // disk
        putU16(central, 0);  // internal attributes
        putU32(central, 0);  // external attributes
        putU32(central, offset);
        central += e.name;
    }
    const std::uint32_t centralOffset = std::uint32_t(out.size());
    out += central;
    putU32(out, 0x06054b50);
    putU16(out, 0);
    putU16(out, 0);
    putU16(out, std::uint16_t(entries.size()));
    putU16(out, std::uint16_t(entries.size()));
    putU32(out, std::uint32_t(central.size()));
    putU32(out, centralOffset);
    putU16(out, 0);
    return out;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
    const auto& table = crcTable();
    const auto* p = static_cast<const unsigned char*>(data);
    crc = ~crc;
    for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
    return ~crc;
}

std::string serializeModelFile(const ModelFile& model) {
    std::string payload;
    putU32(payload, std::uint32_t(model.nets.size() + model.vectors.size() + model.texts.size()));
    for (const auto& [name, net] : model.nets) {
        putU8(payload, kNet);
        putName(payload, name);
        putU32(payload, std::uint32_t(net.layers.size()));
        for (const auto& l : net.layers) {
            putU32(payload, std::uint32_t(l.inputSize()));
            putU32(payload, std::uint32_t(l.outputSize()));
            putU8(payload, activationCode(l.activation));
            putFloats(payload, l.weight.data(), std::size_t(l.weight.size()));
            putFloats(payload, l.bias.data(), std::size_t(l.bias.size()));
        }
    }
    for (const auto& [name, v] : model.vectors) {
        putU8(payload, kVector);
        putName(payload, name);
        putU64(payload, std::uint64_t(v.size()));
        putFloats(payload, v.data(), std::size_t(v.size()));
    }
    for (const auto& [name, text] : model.texts) {
        putU8(payload, kText);
        putName(payload, name);
        putU64(payload, text.size());
        payload += text;
    }
    std::string out(kMagic, 8);
    putU32(out, kModelFileVersion);
    putU64(out, payload.size());
    out += payload;
    putU32(out, crc32(payload.data(), payload.size()));
    return out;
}

ModelFile parseModelFile(const std::string& bytes, const std::string& name) {
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
        failInput(name, "byte 0", "not a headmotion model file (the HMMODEL signature is missing)");
    Reader header(bytes, name, 8, bytes.size());
    const std::uint32_t version = header.u32("the format version");
    if (version == 0) failInput(name, "byte 8", "model file version 0 is not a valid version");
    if (version > kModelFileVersion)
        failInput(name, "byte 8",
                  "model file version " + std::to_string(version) + " is newer than this build reads (version " +
                      std::to_string(kModelFileVersion) + "): use a newer headmotion");
    const std::uint64_t payloadSize = header.u64("the payload length");
    const std::uint64_t available = bytes.size() - kHeaderSize;
    if (payloadSize > available || available - payloadSize < 4)
        failInput(name, "byte " + std::to_string(bytes.size()),
                  "truncated: the header declares " + std::to_string(payloadSize) +
                      " payload bytes plus a 4-byte checksum, the file has " + std::to_string(available) +
                      " bytes after the header");
    if (available - payloadSize > 4)
        failInput(name, "byte " + std::to_string(kHeaderSize + payloadSize + 4),
                  std::to_string(available - payloadSize - 4) + " unexpected bytes after the checksum");
    const std::size_t end = kHeaderSize + std::size_t(payloadSize);
    Reader crcReader(bytes, name, end, bytes.size());
    const std::uint32_t stored = crcReader.u32("the checksum");
    const std::uint32_t computed = crc32(bytes.data() + kHeaderSize, std::size_t(payloadSize));
    if (stored != computed) {
        std::ostringstream s;
        s << std::hex << "checksum mismatch (stored 0x" << stored << ", computed 0x" << computed
          << "): the file is corrupted";
        failInput(name, "byte " + std::to_string(end), s.str());
    }

    Reader r(bytes, name, kHeaderSize, end);
    ModelFile model;
    std::set<std::string> seen;
    const std::uint32_t entries = r.u32("the entry count");
    for (std::uint32_t e = 0; e < entries; ++e) {
        const std::size_t entryAt = r.pos();
        const std::string what = "entry " + std::to_string(e);
        const std::uint8_t kind = r.u8(what + " kind");
        if (kind != kNet && kind != kVector && kind != kText)
            r.fail(what + " has unknown kind " + std::to_string(kind), entryAt);
        const std::size_t nameAt = r.pos();
        const std::uint32_t nameSize = r.u32(what + " name length");
        if (nameSize == 0 || nameSize > kMaxName)
            r.fail(what + " name length " + std::to_string(nameSize) + " (allowed 1.." + std::to_string(kMaxName) + ")",
                   nameAt);
        const std::string entryName = r.bytes(nameSize, what + " name");
        if (!seen.insert(entryName).second) r.fail("duplicate entry name '" + entryName + "'", nameAt);
        if (kind == kNet) {
            model.nets[entryName] = readNet(r, entryName);
        } else if (kind == kVector) {
            const std::uint64_t n = r.u64("the length of vector '" + entryName + "'");
            if (n > r.left() / 4)
                r.fail("vector '" + entryName + "' declares " + std::to_string(n) + " values, only " +
                           std::to_string(r.left()) + " bytes left",
                       r.pos() - 8);
            Eigen::VectorXf v(static_cast<Eigen::Index>(n));
            r.floats(v.data(), n, "vector '" + entryName + "'");
            model.vectors[entryName] = std::move(v);
        } else {
            const std::uint64_t n = r.u64("the length of text '" + entryName + "'");
            model.texts[entryName] = r.bytes(n, "text '" + entryName + "'");
        }
    }
    if (r.left() != 0) r.fail(std::to_string(r.left()) + " unexpected bytes after the last entry", r.pos());
    return model;
}

void saveModelFile(const std::string& path, const ModelFile& model) {
    const std::string bytes = serializeModelFile(model);
    writeFileAtomically(path, [&](std::ostream& out) { out.write(bytes.data(), std::streamsize(bytes.size())); });
}

ModelFile loadModelFile(const std::string& path) {
    return parseModelFile(readTextFile(path, std::size_t(1) << 30, "model"), path);
}

void exportNpz(const std::string& path, const ModelFile& model) {
    std::vector<ZipEntry> entries;
    std::set<std::string> names;
    auto add = [&](const std::string& key, std::string data) {
        if (!names.insert(key).second) failInput(path, "", "two arrays would be named '" + key + "'");
        entries.push_back({key + ".npy", std::move(data)});
    };
    for (const auto& [name, net] : model.nets) {
        std::vector<std::u32string> acts;
        for (std::size_t l = 0; l < net.layers.size(); ++l) {
            const auto& layer = net.layers[l];
            const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w = layer.weight;
            const std::string prefix = name + "." + std::to_string(l);
            add(prefix + ".weight",
                npyFloats(w.data(), std::size_t(w.size()),
                          "(" + std::to_string(w.rows()) + ", " + std::to_string(w.cols()) + ")"));
            add(prefix + ".bias",
                npyFloats(layer.bias.data(), std::size_t(layer.bias.size()), "(" + std::to_string(layer.bias.size()) + ",)"));
            acts.push_back(decodeUtf8(nn::activationName(layer.activation)));
        }
        add(name + ".activations", npyStrings(acts, "(" + std::to_string(acts.size()) + ",)"));
    }
    for (const auto& [name, v] : model.vectors)
        add(name, npyFloats(v.data(), std::size_t(v.size()), "(" + std::to_string(v.size()) + ",)"));
    for (const auto& [name, text] : model.texts) add(name, npyStrings({decodeUtf8(text)}, "()"));
    const std::string zip = buildZip(entries, path);
    writeFileAtomically(path, [&](std::ostream& out) { out.write(zip.data(), std::streamsize(zip.size())); });
}

}  // namespace headmotion
