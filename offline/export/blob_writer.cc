#include "offline/export/blob_writer.h"

#include <sodium.h>

#include <cstring>
#include <stdexcept>

#include "runtime/core/blob/blob_format.h"
#include "runtime/core/blob/crc32c.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"

namespace acas::offline {
namespace {

using blob::Section;

template <typename T>
void put(std::vector<std::uint8_t>& out, const Section& s, const std::vector<T>& values) {
  if (values.size() * sizeof(T) != s.bytes) {
    throw std::logic_error("blob writer: tensor size disagrees with the layout");
  }
  std::memcpy(out.data() + s.offset, values.data(), s.bytes);
}

std::vector<std::int32_t> golden_outputs(const QuantizedModel& model,
                                         const std::vector<float>& inputs, std::size_t count) {
  const mlp::ModelView view = model.view();
  const mlp::KernelOps& reference = *mlp::kernel_ops(mlp::KernelId::kReference);
  std::vector<std::byte> arena(mlp::arena_bytes_needed(view, reference));
  mlp::Engine engine;
  const mlp::EngineStatus status = engine.init(view, reference, arena);
  if (status != mlp::EngineStatus::kOk) {
    throw std::runtime_error(std::string("quantized model refused by the runtime engine: ") +
                             mlp::to_string(status));
  }
  std::vector<std::int32_t> out(count * model.output_dim());
  if (engine.infer_accumulators(inputs, count, out) != mlp::EngineStatus::kOk) {
    throw std::logic_error("blob writer: golden inference failed");
  }
  return out;
}

}  // namespace

std::vector<std::uint8_t> write_blob(const BlobContents& contents, const SigningKey& key) {
  const QuantizedModel& model = *contents.model;
  const std::size_t in = model.input_dim();
  if (in == 0 || contents.golden_inputs.empty() || contents.golden_inputs.size() % in != 0) {
    throw std::invalid_argument("golden inputs must be a whole number of input rows");
  }
  const std::size_t golden = contents.golden_inputs.size() / in;
  if (golden > config::kMaxGoldenVectors) {
    throw std::invalid_argument("at most " + std::to_string(config::kMaxGoldenVectors) +
                                " golden vectors fit a blob");
  }
  if (contents.manifest_json.size() > config::kMaxManifestBytes) {
    throw std::invalid_argument("manifest is " + std::to_string(contents.manifest_json.size()) +
                                " bytes; the runtime reads at most " +
                                std::to_string(config::kMaxManifestBytes));
  }
  if (model.layers.size() > config::kMaxLayers) {
    throw std::invalid_argument("model has more layers than the runtime holds");
  }
  blob::Header header;
  header.observation_version = model.observation_version;
  header.num_layers = static_cast<std::uint8_t>(model.layers.size());
  header.output_rule = static_cast<std::uint8_t>(model.rule);
  header.golden_count = static_cast<std::uint16_t>(golden);
  header.manifest_bytes = static_cast<std::uint32_t>(contents.manifest_json.size());
  header.dims[0] = model.input_dim();
  for (std::size_t l = 0; l < model.layers.size(); ++l) {
    header.dims[l + 1] = model.layers[l].outputs;
  }
  header.input_scale = model.input_scale;
  header.key_id = blob::key_id(key.public_key);
  header.precision = static_cast<std::uint8_t>(model.precision);
  header.lookahead_s = contents.lookahead_s;

  std::array<std::uint8_t, blob::kHeaderBytes> probe{};
  blob::encode_header(header, probe);
  if (const auto status = blob::check_header(header, probe); status != blob::BlobStatus::kOk) {
    throw std::invalid_argument("model does not fit blob format v" +
                                std::to_string(blob::kFormatVersion) + ": " +
                                blob::to_string(status));
  }
  const blob::Layout layout = blob::compute_layout(header);
  header.total_bytes = static_cast<std::uint32_t>(layout.total_bytes);

  std::vector<std::uint8_t> out(layout.total_bytes, 0);
  blob::encode_header(header,
                      std::span<std::uint8_t, blob::kHeaderBytes>(out.data(), blob::kHeaderBytes));
  put(out, layout.input[blob::kInputLo], model.input_lo);
  put(out, layout.input[blob::kInputHi], model.input_hi);
  put(out, layout.input[blob::kInputMean], model.input_mean);
  put(out, layout.input[blob::kInputRange], model.input_range);
  for (std::size_t l = 0; l < model.layers.size(); ++l) {
    const QuantizedLayer& q = model.layers[l];
    const auto& s = layout.layers[l];
    if (model.precision == mlp::Precision::kInt16) {
      put(out, s[blob::kWeights], q.weights16);
    } else {
      put(out, s[blob::kWeights], q.weights);
    }
    put(out, s[blob::kBias], q.bias);
    if (l + 1 < model.layers.size()) {
      put(out, s[blob::kParamA], q.multiplier);
      put(out, s[blob::kParamB], q.shift);
    } else {
      put(out, s[blob::kParamA], q.out_scale);
      put(out, s[blob::kParamB], q.out_offset);
    }
  }
  put(out, layout.golden_inputs, contents.golden_inputs);
  put(out, layout.golden_outputs, golden_outputs(model, contents.golden_inputs, golden));
  std::memcpy(out.data() + layout.manifest.offset, contents.manifest_json.data(),
              contents.manifest_json.size());
  seal_blob(out, key);
  return out;
}

void seal_blob(std::vector<std::uint8_t>& blob, const SigningKey& key) {
  if (blob.size() < blob::kMinBlobBytes) {
    throw std::invalid_argument("too short to be a blob");
  }
  const std::size_t trailer = blob.size() - blob::kTrailerBytes;
  const std::uint32_t crc = blob::crc32c(std::span(blob.data(), trailer));
  std::memcpy(blob.data() + trailer + blob::kTrailerCrcOffset, &crc, sizeof(crc));
  const blob::Digest digest =
      blob::sha256(std::span(blob.data(), trailer + blob::kTrailerDigestOffset));
  std::memcpy(blob.data() + trailer + blob::kTrailerDigestOffset, digest.data(), digest.size());
  crypto_sign_detached(blob.data() + trailer + blob::kTrailerSignatureOffset, nullptr,
                       digest.data(), digest.size(), key.secret.data());
}

}  // namespace acas::offline
