// The protobuf wire reader and writer: what the writer emits reads back field by field, and
// malformed bytes fail with the byte offset instead of reading past the end.
#include "offline/onnx/onnx_wire.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "tests/support/throws.h"

namespace acas::offline {
namespace {

using acas::testing::throws_with;

TEST(OnnxWire, WrittenFieldsReadBack) {
  WireWriter nested;
  nested.text(1, "name");
  WireWriter w;
  w.varint(1, 300);
  w.int64(2, -5);
  w.float32(3, 1.5F);
  w.message(4, nested);
  const std::vector<float> floats{0.25F, -2.0F};
  std::vector<std::uint8_t> packed;
  append_le_floats(packed, floats);
  w.bytes(5, packed);

  WireReader r(w.data(), "mem");
  WireField f;
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.number, 1U);
  EXPECT_EQ(r.int64(f), 300);
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(r.int64(f), -5);  // ten-byte two's complement varint, as protobuf writes int64
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(r.float32(f), 1.5F);
  ASSERT_TRUE(r.next(f));
  WireReader inner = r.nested(f);
  WireField g;
  ASSERT_TRUE(inner.next(g));
  EXPECT_EQ(inner.text(g), "name");
  EXPECT_FALSE(inner.next(g));
  ASSERT_TRUE(r.next(f));
  std::vector<float> read;
  r.append_floats(f, read);
  EXPECT_EQ(read, floats);
  EXPECT_FALSE(r.next(f));
}

TEST(OnnxWire, PackedAndUnpackedRepeatedIntsBothRead) {
  WireWriter w;
  w.int64(1, 7);
  std::vector<std::uint8_t> payload{2, 0x96, 0x01};  // 2, 150
  w.bytes(1, payload);
  WireReader r(w.data(), "mem");
  std::vector<std::int64_t> out;
  WireField f;
  while (r.next(f)) {
    r.append_int64s(f, out);
  }
  EXPECT_EQ(out, (std::vector<std::int64_t>{7, 2, 150}));
}

TEST(OnnxWire, TruncationAndGarbageNameTheByte) {
  WireWriter w;
  w.text(2, "producer");
  std::vector<std::uint8_t> bytes = w.data();
  bytes.pop_back();
  WireReader truncated(bytes, "t.onnx");
  WireField f;
  EXPECT_TRUE(throws_with<std::runtime_error>([&] { truncated.next(f); }, {"t.onnx: byte 0: "}));
  const std::vector<std::uint8_t> group{0x0B};  // field 1, wire type 3 (start group)
  WireReader g(group, "g.onnx");
  EXPECT_TRUE(throws_with<std::runtime_error>([&] { g.next(f); }, {"wire type 3"}));
  const std::vector<std::uint8_t> endless(11, 0xFF);
  WireReader v(endless, "v.onnx");
  EXPECT_TRUE(throws_with<std::runtime_error>([&] { v.next(f); }, {"longer than 10 bytes"}));
  WireWriter typed;
  typed.varint(1, 1);
  WireReader t(typed.data(), "w.onnx");
  ASSERT_TRUE(t.next(f));
  EXPECT_TRUE(throws_with<std::runtime_error>([&] { t.text(f); },
                                              {"field 1 is varint, expected length-delimited"}));
}

}  // namespace
}  // namespace acas::offline
