#include "tools/acas/blob_proof.h"

#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "offline/export/signing_key.h"
#include "offline/verify/symmetry.h"
#include "offline/verify/vnnlib.h"
#include "runtime/core/blob/blob_loader.h"
#include "tools/acas/cli_support.h"

namespace acas::cli {

BlobUnderProof open_for_proof(std::vector<std::uint8_t> bytes, const blob::PublicKey& key,
                              const mlp::KernelOps& kernel, const std::string& name) {
  BlobUnderProof blob{name, {}, {}, {}};
  try {
    blob.armed = offline::arm_blob(std::move(bytes), key, blob::kAnyObservation, kernel);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(name + ": " + e.what());
  }
  blob::TrustedKeys trusted;
  trusted.keys[0] = key;
  trusted.count = 1;
  blob::BlobInfo info;
  const blob::BlobStatus status =
      blob::verify(blob.armed.bytes, trusted, blob::kAnyObservation, &info, &blob.view);
  if (status != blob::BlobStatus::kOk) {
    throw std::runtime_error(name + ": rejected: " + blob::to_string(status));
  }
  blob.manifest = nlohmann::json::parse(info.manifest.begin(), info.manifest.end());
  return blob;
}

namespace {

// The float model's units the manifest records, for properties in network units.
offline::verify::IntegerUnits units_of(const BlobUnderProof& blob,
                                       const offline::verify::Property& property, bool physical) {
  offline::verify::IntegerUnits units;
  if (physical) {
    return units;
  }
  const nlohmann::json& m = blob.manifest;
  if (!m.contains("model") || !m["model"].contains("network_units")) {
    throw std::invalid_argument(
        blob.name +
        ": its manifest records no network_units, so the normalised inputs and raw "
        "outputs of " +
        property.source +
        " mean nothing for it; state the property in physical inputs and reported outputs "
        "(--physical), or re-export the blob with this acas");
  }
  const nlohmann::json& u = m["model"]["network_units"];
  const auto vector = [&u](const char* key) {
    const auto v = u.at(key).get<std::vector<double>>();
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  units.input_mean = vector("input_mean");
  units.input_range = vector("input_range");
  units.output_scale = vector("output_scale");
  units.output_offset = vector("output_offset");
  return units;
}

}  // namespace

std::string vector_text(const char* symbol, const Eigen::VectorXd& v) {
  std::ostringstream out;
  out << std::setprecision(9);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out << (i == 0 ? "" : ", ") << symbol << "_" << i << " = " << v(i);
  }
  return out.str();
}

const char* to_string(PropertyUnits units) {
  switch (units) {
    case PropertyUnits::kNetwork:
      return "network";
    case PropertyUnits::kPhysical:
      return "physical";
    case PropertyUnits::kState:
      return "state";
  }
  return "?";
}

offline::verify::IntegerVerifyResult prove(BlobUnderProof& blob,
                                           const offline::verify::Property& property, bool physical,
                                           double timeout_seconds, unsigned threads) {
  const offline::verify::IntegerUnits units = units_of(blob, property, physical);
  return offline::verify::verify_integer(blob.view, blob.armed.loader->engine(), property, units,
                                         {timeout_seconds, threads});
}

offline::verify::StateVerifyResult prove_state(BlobUnderProof& blob,
                                               const offline::verify::StateProperty& property,
                                               double timeout_seconds, std::size_t samples,
                                               unsigned threads) {
  return offline::verify::verify_state_integer(blob.view, blob.armed.loader->engine(), property,
                                               {timeout_seconds, threads}, samples);
}

offline::verify::StateVerifyResult prove_symmetry(BlobUnderProof& blob,
                                                  const offline::verify::StateProperty& property,
                                                  double timeout_seconds, std::size_t samples,
                                                  unsigned threads) {
  return offline::verify::verify_symmetry_integer(blob.view, blob.armed.loader->engine(),
                                                  property.regions, property.advisory,
                                                  {timeout_seconds, threads}, samples);
}

namespace {

// One gate's answer, and its witness as a line for the table.
struct GateOutcome {
  offline::verify::VerifyResult result;
  std::string witness;
};

GateOutcome decide(BlobUnderProof& blob, const PropertyFile& file, double timeout_seconds) {
  if (file.units == PropertyUnits::kState) {
    const offline::verify::StateVerifyResult r = prove_state(
        blob, offline::verify::to_state_property(offline::verify::read_vnnlib(file.path)),
        timeout_seconds, kStateSamples, 0);
    return {r.result, "the engine's witness, a state: " +
                          vector_text("s", r.result.counterexample.cast<double>())};
  }
  const offline::verify::IntegerVerifyResult r =
      prove(blob, offline::verify::read_vnnlib(file.path), file.units == PropertyUnits::kPhysical,
            timeout_seconds, 0);
  return {r.result,
          "the engine's witness, physical: " + vector_text("x", r.physical_input.cast<double>())};
}

}  // namespace

nlohmann::json enforce_property_gates(BlobUnderProof& blob, const std::vector<PropertyFile>& files,
                                      double timeout_seconds, const std::string& output) {
  nlohmann::json records = nlohmann::json::array();
  std::string violated;
  for (const PropertyFile& file : files) {
    const GateOutcome g = decide(blob, file, timeout_seconds);
    const offline::verify::VerifyResult& r = g.result;
    const char* units = to_string(file.units);
    std::cout << "property " << file.path << " (" << units
              << " units) on the integer network: " << offline::verify::to_string(r.verdict)
              << std::fixed << std::setprecision(1) << " in " << r.seconds << " s, " << r.boxes
              << " boxes" << std::defaultfloat << (r.reason.empty() ? "" : " (" + r.reason + ")")
              << "\n";
    if (r.verdict == offline::verify::Verdict::kViolated) {
      std::cout << "  " << g.witness << "\n";
      violated += (violated.empty() ? "" : ", ") + file.path;
    }
    nlohmann::json record = file_reference(file.path);
    record["units"] = units;
    record["network"] = "integer, as the runtime engine computes it";
    record["result"] = offline::verify::to_string(r.verdict);
    record["seconds"] = r.seconds;
    record["boxes"] = r.boxes;
    record["timeout_seconds"] = timeout_seconds;
    records.push_back(std::move(record));
  }
  if (!violated.empty()) {
    throw std::runtime_error("certification failed, property gate(s) violated: " + violated +
                             ": no blob written (" + output +
                             " untouched); the witness above is an input (or a state) at which "
                             "the engine breaks the property");
  }
  return records;
}

}  // namespace acas::cli
