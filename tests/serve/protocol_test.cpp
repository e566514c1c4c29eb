// The openpi policy protocol end to end: a WebSocket client written here (Beast, msgpack-c++
// packing the way openpi's msgpack_numpy does) talks to a real Server whose ActionSource is a
// tiny Policy loaded from a checkpoint and whose session drives the real SimRobot.
#include <gtest/gtest.h>

#include <cstring>
#include <msgpack.hpp>

#include "openpi_pack.h"
#include "serve_fixture.h"
#include "test_client.h"

namespace vla::serve::testing {
namespace {

// openpi: {b"__ndarray__": True, b"data": arr.tobytes(), b"dtype": arr.dtype.str,
// b"shape": arr.shape}
void pack_uint8_image(Packer& pk, int h, int w, int shade) {
  std::string data(static_cast<std::size_t>(h * w * 3), '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>((i * 7 + shade) & 255);
  pack_ndarray(pk, "|u1", {h, w, 3}, data);
}

std::string observation(int shade, const std::string& prompt, int sequence = -1) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(sequence >= 0 ? 3 : 2);
  pk.pack(std::string("observation/image"));
  pack_uint8_image(pk, 48, 64, shade);
  pk.pack(std::string("prompt"));
  pk.pack(prompt);
  if (sequence >= 0) {
    pk.pack(std::string("sequence"));
    pk.pack(sequence);
  }
  return std::string(buf.data(), buf.size());
}

const msgpack::object* find(const msgpack::object& map, std::string_view key) {
  if (map.type != msgpack::type::MAP) return nullptr;
  for (std::uint32_t i = 0; i < map.via.map.size; ++i) {
    const msgpack::object& k = map.via.map.ptr[i].key;
    const std::string_view name = k.type == msgpack::type::BIN
                                      ? std::string_view(k.via.bin.ptr, k.via.bin.size)
                                      : std::string_view(k.via.str.ptr, k.via.str.size);
    if (name == key) return &map.via.map.ptr[i].val;
  }
  return nullptr;
}

struct Actions {
  std::vector<std::int64_t> shape;
  std::vector<float> values;
  std::uint64_t sequence = 0;
};

Actions decode_reply(const WsFrame& frame) {
  EXPECT_TRUE(frame.binary) << frame.data;
  auto h = msgpack::unpack(frame.data.data(), frame.data.size());
  const msgpack::object* actions = find(h.get(), "actions");
  EXPECT_NE(actions, nullptr);
  Actions out;
  if (!actions) return out;
  EXPECT_EQ(find(*actions, "__ndarray__")->via.boolean, true);
  const msgpack::object* dtype = find(*actions, "dtype");
  EXPECT_EQ(std::string(dtype->via.str.ptr, dtype->via.str.size), "<f4");
  for (const auto& d : find(*actions, "shape")->as<std::vector<std::int64_t>>())
    out.shape.push_back(d);
  const msgpack::object* data = find(*actions, "data");
  out.values.resize(data->via.bin.size / sizeof(float));
  std::memcpy(out.values.data(), data->via.bin.ptr, out.values.size() * sizeof(float));
  out.sequence = find(h.get(), "sequence")->via.u64;
  EXPECT_NE(find(h.get(), "server_timing"), nullptr);
  return out;
}

TEST(PolicyWebSocket, MetadataThenActionsForObservations) {
  auto f = start_server();
  WsClient ws(f->port, "/");  // where openpi clients connect
  const WsFrame hello = ws.read();
  ASSERT_TRUE(hello.binary);
  auto meta = msgpack::unpack(hello.data.data(), hello.data.size());
  ASSERT_NE(find(meta.get(), "action_horizon"), nullptr);
  EXPECT_EQ(find(meta.get(), "action_horizon")->via.u64, 4u);
  EXPECT_EQ(find(meta.get(), "action_dim")->via.u64, 2u);

  ws.send_binary(observation(0, "go to the red ball", 41));
  const Actions a = decode_reply(ws.read());
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{4, 2}));
  EXPECT_EQ(a.values.size(), 8u);
  EXPECT_EQ(a.sequence, 41u);
  for (float v : a.values) EXPECT_TRUE(std::isfinite(v));

  // Without a sequence the connection counts requests.
  ws.send_binary(observation(50, "go to the red ball"));
  EXPECT_EQ(decode_reply(ws.read()).sequence, 2u);
  ws.close();
}

TEST(PolicyWebSocket, ErrorFramesKeepTheConnectionServing) {
  auto f = start_server({}, /*with_session=*/false);
  WsClient ws(f->port, "/v1/policy");
  ws.read();  // metadata

  const std::string good = observation(3, "find the medical kit", 1);
  ws.send_binary(good.substr(0, good.size() - 100));  // truncated msgpack
  WsFrame e = ws.read();
  EXPECT_FALSE(e.binary);
  EXPECT_NE(e.data.find("truncated"), std::string::npos) << e.data;

  msgpack::sbuffer wrong;
  Packer pk(wrong);
  pk.pack_map(2);
  pk.pack(std::string("observation/image"));
  pk.pack_map(4);
  bin(pk, "__ndarray__");
  pk.pack(true);
  bin(pk, "data");
  bin(pk, std::string(8 * 8 * 3 * 8, '\0'));
  bin(pk, "dtype");
  pk.pack(std::string("<c16"));  // complex: refused
  bin(pk, "shape");
  pk.pack(std::vector<int>{8, 8, 3});
  pk.pack(std::string("prompt"));
  pk.pack(std::string("go"));
  ws.send_binary(std::string(wrong.data(), wrong.size()));
  e = ws.read();
  EXPECT_FALSE(e.binary);
  EXPECT_NE(e.data.find("dtype"), std::string::npos) << e.data;

  ws.send_binary(observation(3, "go \xff\xfe"));  // not UTF-8
  e = ws.read();
  EXPECT_NE(e.data.find("UTF-8"), std::string::npos) << e.data;

  ws.send_text("{\"prompt\": \"json is not the protocol\"}");
  e = ws.read();
  EXPECT_NE(e.data.find("binary"), std::string::npos) << e.data;

  // Still serving on the same connection.
  ws.send_binary(good);
  EXPECT_EQ(decode_reply(ws.read()).shape, (std::vector<std::int64_t>{4, 2}));
}

}  // namespace
}  // namespace vla::serve::testing
