// Saving and loading trained models: a set of named MLPs, named float vectors (normaliser
// means and scales) and named texts (the config that made them), in one versioned binary file;
// and an export of the same content as a NumPy .npz for Python users.
//
//     ModelFile f;  f.nets["encoder"] = ae.encoder;  f.vectors["input_mean"] = mean;
//     f.texts["config"] = json;
//     saveModelFile("models/cccae.hmm", f);          // atomic (temporary name + rename)
//     ModelFile g = loadModelFile("models/cccae.hmm");
//     exportNpz("models/cccae.npz", f);               // numpy.load(...)["encoder.0.weight"]
//
// File format (little-endian), version 1 (kModelFileVersion; written on save, checked on load:
// a newer version than this build reads is an InputError naming the file):
//     "HMMODEL\0" | u32 version | u64 payload length | payload | u32 CRC-32 of the payload
//     payload = u32 entry count, then per entry: u8 kind (1 net, 2 vector, 3 text),
//               u32 name length, name bytes, content
//     net:    u32 layer count; per layer u32 in, u32 out, u8 activation (0 linear, 1 tanh,
//             2 relu, 3 sigmoid), out·in float32 weights (column-major), out float32 biases
//     vector: u64 length, float32 values
//     text:   u64 length, bytes
// A foreign, truncated, corrupted or hostile file throws InputError with one line naming the
// file and the byte offset ("m.hmm:byte 24: truncated: ..."); sizes are checked against the
// bytes actually present before anything is allocated.
//
// The .npz holds, per net N and layer i, "N.i.weight" (out × in, float32, C order: the layout
// of torch.nn.Linear.weight), "N.i.bias" (out) and "N.activations" (strings), plus every vector
// under its name and every text as a 0-d string array. Stored (uncompressed) zip with CRC-32s.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>

#include "headmotion/nn.h"

namespace headmotion {

struct ModelFile {
    std::map<std::string, nn::Mlp> nets;
    std::map<std::string, Eigen::VectorXf> vectors;
    std::map<std::string, std::string> texts;
};

constexpr std::uint32_t kModelFileVersion = 1;

void saveModelFile(const std::string& path, const ModelFile& model);
ModelFile loadModelFile(const std::string& path);
// The same on bytes in memory; `name` stands for the file in error messages (and fuzzing).
std::string serializeModelFile(const ModelFile& model);
ModelFile parseModelFile(const std::string& bytes, const std::string& name);

// NumPy .npz export (atomic).
void exportNpz(const std::string& path, const ModelFile& model);

// CRC-32 (the zlib/zip polynomial 0xEDB88320) of `size` bytes, continuing from `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace headmotion
