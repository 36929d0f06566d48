// Writes the blob fuzzers' seed corpus: valid blobs of several shapes signed with the test key
// (test_signing_key.h), so that mutations start behind the signature, plus a few damaged ones.
// Usage: make_blob_seeds OUT_DIR (the committed seeds are in tests/fuzz/corpus/blob/).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "offline/export/blob_writer.h"
#include "tests/fuzz/test_signing_key.h"
#include "tools/harness/random_network.h"

namespace {

void write_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "make_blob_seeds: cannot write %s\n", path.c_str());
    std::exit(1);
  }
  std::printf("%s (%zu bytes)\n", path.c_str(), bytes.size());
}

struct Shape {
  const char* name;
  std::vector<std::uint16_t> dims;
  std::size_t golden_count;
  acas::harness::Values values;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_blob_seeds OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::filesystem::create_directories(dir);
  const acas::offline::SigningKey key = acas::fuzz::test_signing_key();

  const std::vector<Shape> shapes = {
      {"valid_1_1", {1, 1}, 1, acas::harness::Values::kTypical},
      {"valid_3_5_2", {3, 5, 2}, 3, acas::harness::Values::kTypical},
      {"valid_5_16_16_5", {5, 16, 16, 5}, 4, acas::harness::Values::kTypical},
      {"valid_4_17_3_saturating", {4, 17, 3}, 2, acas::harness::Values::kSaturating},
      {"valid_2_8_8_8_8_3", {2, 8, 8, 8, 8, 3}, 1, acas::harness::Values::kTypical},
  };
  std::vector<std::uint8_t> first;
  std::uint64_t seed = 1;
  for (const Shape& shape : shapes) {
    acas::offline::QuantizedModel model =
        acas::harness::random_network(shape.dims, seed++, shape.values);
    acas::offline::BlobContents contents;
    contents.model = &model;
    for (std::size_t i = 0; i < shape.golden_count * shape.dims.front(); ++i) {
      contents.golden_inputs.push_back(static_cast<float>(i % 7) * 0.25F - 0.75F);
    }
    contents.manifest_json = std::string(R"({"seed":")") + shape.name + R"("})";
    const std::vector<std::uint8_t> blob = acas::offline::write_blob(contents, key);
    write_file(dir / (std::string(shape.name) + ".blob"), blob);
    if (first.empty()) {
      first = blob;
    }
  }
  // Damaged: truncated, header only, a flipped weight byte (bad CRC), garbage.
  write_file(dir / "truncated.blob", std::vector<std::uint8_t>(first.begin(), first.end() - 1));
  write_file(dir / "header_only.blob",
             std::vector<std::uint8_t>(first.begin(), first.begin() + 128));
  std::vector<std::uint8_t> flipped = first;
  flipped[130] ^= 0x01;
  write_file(dir / "bad_crc.blob", flipped);
  write_file(dir / "garbage.blob", std::vector<std::uint8_t>{'n', 'o', 't', ' ', 'a', ' ', 'b'});
  return 0;
}
