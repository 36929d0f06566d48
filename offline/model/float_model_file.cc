#include "offline/model/float_model_file.h"

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/byte_io.h"
#include "runtime/core/blob/crc32c.h"

namespace acas::offline {
namespace {

constexpr std::size_t kCrcBytes = 4;
constexpr const char* kWhatToDo =
    " The file is damaged or was not written by this toolchain: re-create it (acas import-nnet, "
    "or save the trained model again).";

// Eigen vectors of n finite floats.
Eigen::VectorXf read_vector(ByteReader& r, Eigen::Index n, const std::string& what) {
  Eigen::VectorXf v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    v[i] = r.f32(what + " [" + std::to_string(i) + "]");
  }
  return v;
}

}  // namespace

std::uint32_t crc32c(std::span<const std::byte> bytes) {
  return blob::crc32c({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
}
bool has_float_model_magic(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= sizeof kFloatModelMagic &&
         std::memcmp(bytes.data(), kFloatModelMagic, sizeof kFloatModelMagic) == 0;
}

std::vector<std::byte> serialize_float_model(const FloatMlp& model) {
  model.validate();
  ByteWriter w;
  w.bytes(kFloatModelMagic, sizeof kFloatModelMagic);
  w.u16(kFloatModelFormatVersion);
  w.u16(model.observation_version());
  w.u8(static_cast<std::uint8_t>(model.rule()));
  w.u8(0);
  w.u8(0);
  w.u8(0);
  w.u32(static_cast<std::uint32_t>(model.num_layers()));
  w.u32(static_cast<std::uint32_t>(model.input_dim()));
  for (const DenseLayer& layer : model.layers()) {
    w.u32(static_cast<std::uint32_t>(layer.weights.rows()));
  }
  const InputNormalization& in = model.input();
  for (const Eigen::VectorXf* v : {&in.lo, &in.hi, &in.mean, &in.range}) {
    w.floats(v->data(), static_cast<std::size_t>(v->size()));
  }
  w.floats(model.output().scale.data(), static_cast<std::size_t>(model.output().scale.size()));
  w.floats(model.output().offset.data(), static_cast<std::size_t>(model.output().offset.size()));
  for (const DenseLayer& layer : model.layers()) {
    // Row-major on disk: row o holds the weights of output o.
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows =
        layer.weights;
    w.floats(rows.data(), static_cast<std::size_t>(rows.size()));
    w.floats(layer.bias.data(), static_cast<std::size_t>(layer.bias.size()));
  }
  w.u32(crc32c(w.data()));
  return std::move(w.data());
}

FloatMlp deserialize_float_model(std::span<const std::byte> bytes, const std::string& source) {
  ByteReader r(bytes, "float model '" + source + "'", kWhatToDo);
  if (bytes.size() < sizeof kFloatModelMagic ||
      std::memcmp(bytes.data(), kFloatModelMagic, sizeof kFloatModelMagic) != 0) {
    r.fail("not a float model file: it does not start with the magic \"ACASFMLP\"", 0);
  }
  for (std::size_t i = 0; i < sizeof kFloatModelMagic; ++i) {
    r.u8();
  }
  const std::uint16_t version = r.u16();
  if (version != kFloatModelFormatVersion) {
    r.fail("format version " + std::to_string(version) +
               " is not supported; this toolchain reads "
               "version " +
               std::to_string(kFloatModelFormatVersion),
           8);
  }
  const std::uint16_t observation_version = r.u16();
  const std::uint8_t rule = r.u8();
  if (rule > static_cast<std::uint8_t>(mlp::OutputRule::kArgMin)) {
    r.fail("output rule " + std::to_string(rule) + " is unknown (0 = argmax, 1 = argmin)", 12);
  }
  for (int i = 0; i < 3; ++i) {
    const std::size_t at = r.offset();
    if (r.u8() != 0) {
      r.fail("reserved byte is not zero", at);
    }
  }
  const std::uint32_t num_layers = r.u32();
  if (num_layers < 1 || num_layers > FloatMlp::kMaxLayers) {
    r.fail("layer count " + std::to_string(num_layers) + " is outside [1, " +
               std::to_string(FloatMlp::kMaxLayers) + "]",
           16);
  }
  std::vector<Eigen::Index> dims;
  std::uint64_t floats = 0;
  for (std::uint32_t l = 0; l <= num_layers; ++l) {
    const std::size_t at = r.offset();
    const std::uint32_t d = r.u32();
    if (d < 1 || d > FloatMlp::kMaxWidth) {
      r.fail("width " + std::to_string(d) + " of " +
                 (l == 0 ? std::string("the input") : "layer " + std::to_string(l - 1)) +
                 " is outside [1, " + std::to_string(FloatMlp::kMaxWidth) + "]",
             at);
    }
    if (l > 0) {
      floats += std::uint64_t{d} * static_cast<std::uint64_t>(dims.back()) + d;
    }
    dims.push_back(d);
  }
  floats +=
      4 * static_cast<std::uint64_t>(dims.front()) + 2 * static_cast<std::uint64_t>(dims.back());
  const std::uint64_t expected = r.offset() + 4 * floats + kCrcBytes;
  if (bytes.size() != expected) {
    r.fail("file has " + std::to_string(bytes.size()) + " bytes but its header declares " +
               std::to_string(expected) +
               (bytes.size() < expected ? " (truncated)" : " (trailing bytes)"),
           bytes.size() < expected ? bytes.size() : expected);
  }
  const std::size_t crc_at = bytes.size() - kCrcBytes;
  std::uint32_t stored = 0;
  for (std::size_t i = 0; i < kCrcBytes; ++i) {
    stored |= std::to_integer<std::uint32_t>(bytes[crc_at + i]) << (8 * i);
  }
  if (crc32c(bytes.first(crc_at)) != stored) {
    r.fail("CRC-32C mismatch: the contents do not match the checksum in the trailer", crc_at);
  }

  const Eigen::Index in = dims.front();
  const Eigen::Index out = dims.back();
  InputNormalization norm;
  norm.lo = read_vector(r, in, "input lo");
  norm.hi = read_vector(r, in, "input hi");
  norm.mean = read_vector(r, in, "input mean");
  norm.range = read_vector(r, in, "input range");
  OutputAffine affine;
  affine.scale = read_vector(r, out, "output scale");
  affine.offset = read_vector(r, out, "output offset");
  std::vector<DenseLayer> layers;
  for (std::uint32_t l = 0; l < num_layers; ++l) {
    const Eigen::Index rows = dims[l + 1];
    const Eigen::Index cols = dims[l];
    const std::string name = "layer " + std::to_string(l);
    const Eigen::VectorXf flat = read_vector(r, rows * cols, name + " weight");
    DenseLayer layer;
    layer.weights =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            flat.data(), rows, cols);
    layer.bias = read_vector(r, rows, name + " bias");
    layers.push_back(std::move(layer));
  }
  const std::size_t body_end = r.offset();
  try {
    return FloatMlp(std::move(layers), std::move(norm), std::move(affine),
                    static_cast<mlp::OutputRule>(rule), observation_version);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what(), body_end);
  }
}

void save_float_model(const FloatMlp& model, const std::filesystem::path& path) {
  write_file_atomically(path, serialize_float_model(model));
}

FloatMlp load_float_model(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    throw std::runtime_error("float model '" + path.string() + "': cannot open it (" +
                             std::strerror(errno) + "). Check the path.");
  }
  std::vector<char> data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) {
    throw std::runtime_error("float model '" + path.string() + "': read error. Check the file.");
  }
  return deserialize_float_model(std::as_bytes(std::span<const char>(data)), path.string());
}

}  // namespace acas::offline
