#include "tests/unit/runtime/core/fc/fc_test_support.h"

#include <gtest/gtest.h>

#include "offline/export/blob_writer.h"
#include "runtime/core/can/codec.h"
#include "runtime/core/mlp/dispatch.h"
#include "tools/harness/random_network.h"

namespace acas::fc::testing {

Outputs decode_outputs(std::span<const can::Frame> frames) {
  Outputs out;
  for (const can::Frame& frame : frames) {
    switch (can::classify(frame.id)) {
      case can::MessageKind::kAdvisory: {
        can::AdvisoryMsg m;
        EXPECT_EQ(can::decode(frame, m), can::CodecStatus::kOk);
        out.advisories.push_back(m);
        break;
      }
      case can::MessageKind::kQValues: {
        can::QValueMsg m;
        EXPECT_EQ(can::decode(frame, m), can::CodecStatus::kOk);
        out.qvalues.push_back(m);
        break;
      }
      case can::MessageKind::kStatus: {
        can::StatusMsg m;
        m.report = out.status;
        EXPECT_EQ(can::decode(frame, m), can::CodecStatus::kOk);
        out.status = m.report;
        out.status_pages.push_back(m.page);
        break;
      }
      default:
        ADD_FAILURE() << "the flight computer sent identifier 0x" << std::hex << frame.id;
    }
  }
  return out;
}

offline::QuantizedModel observation_network(const std::vector<std::uint16_t>& hidden,
                                            std::uint64_t seed) {
  std::vector<std::uint16_t> dims = {obs::kFeatureCount};
  dims.insert(dims.end(), hidden.begin(), hidden.end());
  dims.push_back(advisory::kActionCount);
  offline::QuantizedModel model = harness::random_network(dims, seed);
  model.observation_version = obs::kObservationVersion;
  for (std::size_t f = 0; f < obs::kFeatureCount; ++f) {
    const obs::FeatureSpec& spec = obs::kFeatureSpecs[f];
    model.input_lo[f] = spec.lo;
    model.input_hi[f] = spec.hi;
    model.input_mean[f] = (spec.lo + spec.hi) / 2.0F;
    model.input_range[f] = (spec.hi - spec.lo) / 2.0F;
  }
  return model;
}

TestBlob make_blob(const offline::QuantizedModel& model, std::uint8_t lookahead_s) {
  TestBlob blob;
  blob.key = offline::generate_signing_key();
  blob.trusted.keys[0] = blob.key.public_key;
  blob.trusted.count = 1;
  offline::BlobContents contents;
  contents.model = &model;
  std::vector<float> golden(2 * obs::kFeatureCount);
  const advisory::AdvisoryState clear;
  EXPECT_EQ(obs::build_observation(cruising_ownship(), head_on_intruder(), clear,
                                   std::span(golden).first(obs::kFeatureCount)),
            obs::ObsStatus::kOk);
  EXPECT_EQ(obs::build_observation(cruising_ownship(), head_on_intruder(3000.0F, 200.0F), clear,
                                   std::span(golden).last(obs::kFeatureCount)),
            obs::ObsStatus::kOk);
  contents.golden_inputs = golden;
  contents.manifest_json = R"({"test":"flight core"})";
  contents.lookahead_s = lookahead_s;
  blob.bytes = offline::write_blob(contents, blob.key);
  return blob;
}

const mlp::KernelOps& best_kernel() {
  const mlp::KernelOps* ops = nullptr;
  EXPECT_EQ(mlp::select_kernel(mlp::kernel_request(nullptr).name, mlp::detect_cpu_features(), &ops),
            mlp::DispatchStatus::kOk);
  return *ops;
}

obs::OwnshipState cruising_ownship() {
  return {200.0F, 0.0F, 0.0F};
}

obs::IntruderTrack head_on_intruder(float range_ft, float rel_up_ft) {
  return {range_ft, 150.0F, rel_up_ft, -180.0F, 5.0F, -2.0F};
}

}  // namespace acas::fc::testing
