#include "offline/export/exporter.h"

#include <algorithm>
#include <stdexcept>

#include "offline/common/eigen_threads.h"
#include "offline/eval/evaluate.h"
#include "offline/export/blob_writer.h"
#include "offline/quantize/quantize.h"
#include "runtime/core/advisory/actions.h"
#include "runtime/core/mlp/dispatch.h"

namespace acas::offline {

Calibration in_flight_calibration(const FloatMlp& model, const std::vector<Encounter>& encounters,
                                  std::size_t per_half, const DynamicsConfig& dynamics,
                                  const std::string& source) {
  const std::size_t half = encounters.size() / 2;
  if (half == 0) {
    throw std::invalid_argument(source + ": needs at least 2 encounters to calibrate and check");
  }
  const std::vector<Encounter> first(encounters.begin(),
                                     encounters.begin() + static_cast<std::ptrdiff_t>(half));
  const std::vector<Encounter> second(encounters.begin() + static_cast<std::ptrdiff_t>(half),
                                      encounters.end());
  const PolicyFactory policy = float_policy(model);
  FlyOptions options;
  options.dynamics = dynamics;
  Calibration c;
  c.inputs = collect_observations(first, policy, options, per_half);
  c.check = collect_observations(second, policy, options, per_half);
  c.inputs_source = {{"kind", "observations in flight"},
                     {"encounters", source},
                     {"flown", std::min(per_half, half)},
                     {"count", c.inputs.cols()}};
  c.check_source = {{"kind", "observations in flight, other encounters"},
                    {"encounters", source},
                    {"flown", std::min(per_half, encounters.size() - half)},
                    {"count", c.check.cols()}};
  return c;
}

std::vector<std::string> output_names(const FloatMlp& model) {
  if (model.output_dim() == advisory::kActionCount && model.rule() == mlp::OutputRule::kArgMax) {
    std::vector<std::string> names;
    for (std::uint8_t a = 0; a < advisory::kActionCount; ++a) {
      names.emplace_back(advisory::action_name(a));  // the DBC's and every tool's spelling
    }
    return names;
  }
  if (model.output_dim() == 5 && model.rule() == mlp::OutputRule::kArgMin) {
    return {"COC", "weak left", "weak right", "strong left", "strong right"};
  }
  return {};
}

namespace {

nlohmann::json network_units(const FloatMlp& model) {
  const auto list = [](const Eigen::VectorXf& v) {
    return std::vector<float>(v.data(), v.data() + v.size());
  };
  return {{"input_mean", list(model.input().mean)},
          {"input_range", list(model.input().range)},
          {"output_scale", list(model.output().scale)},
          {"output_offset", list(model.output().offset)}};
}

QuantizeOptions quantize_options(const ExportSettings& settings) {
  QuantizeOptions options;
  if (settings.activation == "search") {
    // The default: the best of the quantizer's grid on a validation set of its own seed.
    options.search = true;
  } else if (settings.activation == "percentile") {
    options.activation = ActivationCalibration::kPercentile;
    options.percentile = settings.percentile;
  } else if (settings.activation == "max") {
    options.activation = ActivationCalibration::kMax;
  } else {
    throw std::invalid_argument("activation must be search, max or percentile, not '" +
                                settings.activation + "'");
  }
  if (settings.precision == "auto") {
    options.precision = PrecisionChoice::kAuto;
  } else if (settings.precision == "int8") {
    options.precision = PrecisionChoice::kInt8;
  } else if (settings.precision == "int16") {
    options.precision = PrecisionChoice::kInt16;
  } else {
    throw std::invalid_argument("precision must be auto, int8 or int16, not '" +
                                settings.precision + "'");
  }
  return options;
}

}  // namespace

PreparedExport prepare_export(const FloatMlp& model, const Calibration& calibration,
                              const ExportSettings& settings) {
  // The report's float products on one thread too, so that the manifest, like the network, is
  // the same whatever the thread count.
  const SingleThreadedEigen single_threaded;
  const QuantizeOptions options = quantize_options(settings);
  PreparedExport p;
  p.quantized = quantize(model, calibration.inputs, options, &p.diagnostics);
  const char* kernel = settings.kernel != nullptr ? mlp::to_string(settings.kernel->id) : nullptr;
  p.report = compare(model, p.quantized, calibration.check, kernel);
  const QuantizationReport& r = p.report;
  p.quantization = {
      {"calibration", calibration.inputs_source},
      {"activation", settings.activation},
      {"precision_asked", settings.precision},
      {"precision", to_string(p.quantized.precision)},
      {"int8_validation_agreement", p.diagnostics.int8_validation_agreement},
      {"validation_agreement", p.diagnostics.validation_agreement},
      {"validation_samples", p.diagnostics.validation_samples},
      {"check", calibration.check_source},
      {"kernel", r.kernel},
      {"max_abs_q_error", r.max_abs_error},
      {"mean_abs_q_error", r.mean_abs_error},
      {"action_agreement", r.agreement_rate},
      {"disagreements", r.disagreements},
      {"margin",
       {{"delta", r.disagreement_margin},
        {"statement",
         "on the check inputs, the blob picks the float network's action wherever the float "
         "network's best-vs-second margin exceeds delta"}}}};
  return p;
}

ExportResult seal_export(const FloatMlp& model, const PreparedExport& prepared,
                         const Calibration& calibration, const SigningKey& key,
                         const ExportSettings& settings) {
  check_lookahead(settings.lookahead_s);
  ExportResult result;
  result.report = prepared.report;
  result.precision = prepared.quantized.precision;
  result.golden =
      std::min<std::size_t>(settings.golden, static_cast<std::size_t>(calibration.check.cols()));
  BlobContents contents;
  contents.model = &prepared.quantized;
  contents.golden_inputs.assign(
      calibration.check.data(),
      calibration.check.data() + result.golden * calibration.check.rows());

  std::vector<int> dims{static_cast<int>(model.input_dim())};
  for (const DenseLayer& layer : model.layers()) {
    dims.push_back(static_cast<int>(layer.weights.rows()));
  }
  result.manifest = {
      {"format", "acas-blob-manifest/1"},
      {"model",
       {{"dims", dims},
        {"output_rule", model.rule() == mlp::OutputRule::kArgMax ? "argmax" : "argmin"},
        {"output_names", output_names(model)},
        // The float model's own units, which the blob's re-centred input transform and its
        // reported outputs no longer show: properties stated in them (VNN-LIB's normalised inputs
        // and raw outputs) reach the engine through these (acas verify of a blob).
        {"network_units", network_units(model)},
        {"observation_version", model.observation_version()},
        {"lookahead_s", settings.lookahead_s}}},
      {"quantization", prepared.quantization},
      {"golden", {{"count", result.golden}, {"from", "first rows of the check set"}}}};
  result.manifest.update(settings.provenance);
  contents.manifest_json = result.manifest.dump();
  contents.lookahead_s = settings.lookahead_s;
  result.blob = write_blob(contents, key);
  return result;
}

ExportResult export_blob(const FloatMlp& model, const Calibration& calibration,
                         const SigningKey& key, const ExportSettings& settings) {
  return seal_export(model, prepare_export(model, calibration, settings), calibration, key,
                     settings);
}

}  // namespace acas::offline
