// The openpi observation mapping (policy_protocol.h) on hand-packed messages: every key form,
// and each malformed input answered with an error that names the problem.
#include <gtest/gtest.h>

#include <msgpack.hpp>

#include "openpi_pack.h"
#include "vla/core/error.h"
#include "vla/serve/msgpack_numpy.h"
#include "vla/serve/policy_protocol.h"

namespace vla::serve {
namespace {

using testing::bin;
using testing::Packer;

runtime::ActionSourceInfo two_cameras() {
  runtime::ActionSourceInfo info;
  info.head = "flow";
  info.horizon = 4;
  info.action_dim = 2;
  info.cameras = {"front", "wrist"};
  info.state_dim = 3;
  return info;
}

void array(Packer& pk, const std::string& dtype, std::vector<int> shape, const std::string& data) {
  testing::pack_ndarray(pk, dtype, shape, data);
}

void image(Packer& pk, int h = 8, int w = 8) {
  array(pk, "|u1", {h, w, 3}, std::string(static_cast<std::size_t>(h * w * 3), '\x40'));
}

void state(Packer& pk) {
  const double v[3] = {1.5, -2.0, 0.25};
  array(pk, "<f8", {3}, std::string(reinterpret_cast<const char*>(v), sizeof v));
}

std::string str(const msgpack::sbuffer& b) {
  return std::string(b.data(), b.size());
}

std::string message_error(const std::string& bytes) {
  try {
    decode_policy_request(bytes, two_cameras());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PolicyProtocol, MapsOpenpiKeys) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(5);
  pk.pack(std::string("observation/image"));
  image(pk);
  pk.pack(std::string("observation/wrist_image"));
  image(pk, 4, 6);
  pk.pack(std::string("observation/state"));
  state(pk);
  pk.pack(std::string("prompt"));
  pk.pack(std::string("go to the red ball"));
  pk.pack(std::string("sequence"));
  pk.pack(17);
  const DecodedPolicyRequest r = decode_policy_request(str(buf), two_cameras());
  const Observation& o = r.request.observation;
  ASSERT_EQ(o.images.size(), 2u);
  EXPECT_EQ(o.images.at("front").width, 8);
  EXPECT_EQ(o.images.at("wrist").width, 6);
  EXPECT_EQ(o.state, (std::vector<double>{1.5, -2.0, 0.25}));
  EXPECT_EQ(o.instruction, "go to the red ball");
  EXPECT_TRUE(r.has_sequence);
  EXPECT_EQ(r.request.sequence, 17u);
}

TEST(PolicyProtocol, MapsLibvlaDottedAndNestedKeys) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(3);
  pk.pack(std::string("observation.images.front"));
  image(pk);
  pk.pack(std::string("observation"));  // nested: {"observation": {"images": {"wrist": ...}}}
  pk.pack_map(1);
  pk.pack(std::string("images"));
  pk.pack_map(1);
  pk.pack(std::string("wrist"));
  image(pk);
  pk.pack(std::string("instruction"));
  pk.pack(std::string("find the medical kit"));
  const DecodedPolicyRequest r = decode_policy_request(str(buf), two_cameras());
  EXPECT_EQ(r.request.observation.images.size(), 2u);
  EXPECT_FALSE(r.has_sequence);
  EXPECT_EQ(r.request.observation.instruction, "find the medical kit");
}

TEST(PolicyProtocol, RefusesUnknownKeysAndCameras) {
  msgpack::sbuffer a;
  Packer pa(a);
  pa.pack_map(1);
  pa.pack(std::string("observation/joint_position"));
  state(pa);
  EXPECT_NE(message_error(str(a)).find("unknown observation key 'observation/joint_position'"),
            std::string::npos);

  msgpack::sbuffer b;
  Packer pb(b);
  pb.pack_map(1);
  pb.pack(std::string("observation/images/overhead"));
  image(pb);
  EXPECT_NE(message_error(str(b)).find("camera 'overhead' is not read by this policy"),
            std::string::npos);
}

TEST(PolicyProtocol, RefusesTruncatedTrailingAndNonMapMessages) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(1);
  pk.pack(std::string("observation/image"));
  image(pk);
  const std::string whole = str(buf);
  EXPECT_NE(message_error(whole.substr(0, whole.size() / 2)).find("truncated"), std::string::npos);
  EXPECT_NE(message_error(whole + "xx").find("trailing"), std::string::npos);
  EXPECT_NE(message_error("\xc1").find("malformed msgpack"), std::string::npos);
  msgpack::sbuffer list;
  Packer pl(list);
  pl.pack(std::vector<int>{1, 2});
  EXPECT_NE(message_error(str(list)).find("must be a msgpack map"), std::string::npos);
  // A map that declares 2^32-1 entries must not allocate them.
  EXPECT_NE(message_error(std::string("\xdf\xff\xff\xff\xff", 5)).find("malformed msgpack"),
            std::string::npos);
}

TEST(PolicyProtocol, RefusesWrongDtypeShapeAndPrompt) {
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("observation/image"));
    array(pk, "<i4", {2, 2, 3}, std::string(48, '\0'));
    EXPECT_NE(message_error(str(buf)).find("dtype must be uint8"), std::string::npos);
  }
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("observation/image"));
    array(pk, "|u1", {2, 2, 2, 3}, std::string(24, '\0'));
    EXPECT_NE(message_error(str(buf)).find("image shape"), std::string::npos);
  }
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("observation/state"));
    array(pk, "<f4", {1, 2}, std::string(8, '\0'));
    EXPECT_NE(message_error(str(buf)).find("state must be 1-D"), std::string::npos);
  }
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("observation/state"));
    array(pk, "<f4", {2}, std::string(8, '\0'));
    EXPECT_NE(message_error(str(buf)).find("this policy reads 3"), std::string::npos);
  }
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("prompt"));
    pk.pack(std::string("go \xff\xfe there"));
    EXPECT_NE(message_error(str(buf)).find("UTF-8"), std::string::npos);
  }
  {
    msgpack::sbuffer buf;
    Packer pk(buf);
    pk.pack_map(1);
    pk.pack(std::string("prompt"));
    pk.pack(3);
    EXPECT_NE(message_error(str(buf)).find("must be a string"), std::string::npos);
  }
}

TEST(PolicyProtocol, ReplyCarriesActionsSequenceAndTiming) {
  runtime::ActionReply reply;
  reply.sequence = 9;
  reply.actions = {{0.1, 0.2}, {0.3, 0.4}, {0.5, 0.6}};
  ServerTiming timing;
  timing.infer_ms = 3.5;
  const std::string bytes = encode_policy_reply(reply, timing);
  auto h = msgpack::unpack(bytes.data(), bytes.size());
  const msgpack::object* actions = map_find(h.get(), "actions");
  ASSERT_NE(actions, nullptr);
  const NdArray a = ndarray_from_msgpack(*actions, "actions");
  EXPECT_EQ(a.dtype, "<f4");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(map_find(h.get(), "sequence")->via.u64, 9u);
  const msgpack::object* timing_map = map_find(h.get(), "server_timing");
  ASSERT_NE(timing_map, nullptr);
  EXPECT_DOUBLE_EQ(map_find(*timing_map, "infer_ms")->via.f64, 3.5);
}

}  // namespace
}  // namespace vla::serve
