// The Host / Origin rules against DNS-rebinding names: hosts that merely start like a loopback
// name ("127.evil.com", "localhost.evil.com") are names an attacker's DNS answers for, so they
// must fail the loopback check; only literal loopback addresses, "localhost" and (without an
// Origin) "0.0.0.0" pass.
#include "vla/serve/access.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace vla::serve {
namespace {

Request request_with(const std::string& host, const std::string& origin = "") {
  Request r;
  r.method = "POST";
  r.target = "/v1/estop";
  r.headers["host"] = host;
  if (!origin.empty()) r.headers["origin"] = origin;
  return r;
}

const std::vector<std::string> kRebindingHosts = {
    "127.evil.com", "127.0.0.1.evil.com", "localhost.evil.com",
    "0x7f.1",       "0x7f000001",         "127.1",
    "0177.0.0.1",   "127.000.000.001",    "2130706433",
    "localhost.",   "[::1].evil.com",     "[fe80::1%lo]",
    "::1",  // unbracketed IPv6 is not a valid Host
};

TEST(AccessHosts, LoopbackLiteralsOnly) {
  for (const char* ok : {"127.0.0.1", "127.1.2.3", "localhost", "LocalHost", "::1", "[::1]",
                         "[0:0:0:0:0:0:0:1]", "[::ffff:127.0.0.1]"}) {
    EXPECT_TRUE(is_loopback_host(ok)) << ok;
  }
  for (const char* bad : {"127.evil.com", "127.0.0.1.evil.com", "localhost.evil.com", "0x7f.1",
                          "127.1", "0177.0.0.1", "127.000.000.001", "2130706433", "0.0.0.0",
                          "192.168.1.2", "", "[::1", "[]", "[fe80::1%lo]", "[::2]", "evil.com"}) {
    EXPECT_FALSE(is_loopback_host(bad)) << bad;
  }
}

TEST(AccessHosts, ParsesAuthorities) {
  const auto v4 = parse_authority("127.0.0.1:8000");
  ASSERT_TRUE(v4);
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, "8000");
  const auto v6 = parse_authority("[::1]:8000");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "[::1]");
  EXPECT_EQ(v6->port, "8000");
  EXPECT_EQ(parse_authority("localhost")->port, "");
  for (const char* bad : {"", ":8000", "::1", "[::1]8000", "[::1]:", "127.0.0.1:", "a:b",
                          "127.0.0.1:8000:1", "127.0.0.1:123456", "[::1", "x]:1"}) {
    EXPECT_FALSE(parse_authority(bad).has_value()) << bad;
  }
}

TEST(AccessHosts, RebindingNamesAreRefusedWithAndWithoutPortAndOrigin) {
  const AccessPolicy policy("", /*loopback_bind=*/true);
  for (const std::string& host : kRebindingHosts) {
    for (const std::string& authority : {host, host + ":8000"}) {
      const auto bare = policy.check(request_with(authority), /*needs_token=*/true);
      ASSERT_TRUE(bare.has_value()) << authority;
      EXPECT_EQ(bare->status, 403) << authority;
      // The page's own origin matches its Host, which is how rebinding got past before.
      const auto same_origin =
          policy.check(request_with(authority, "http://" + authority), /*needs_token=*/true);
      ASSERT_TRUE(same_origin.has_value()) << authority;
      EXPECT_EQ(same_origin->status, 403) << authority;
      // A rebinding page's Origin on an otherwise loopback Host: cross-origin.
      const auto cross = policy.check(request_with("127.0.0.1:8000", "http://" + authority),
                                      /*needs_token=*/true);
      ASSERT_TRUE(cross.has_value()) << authority;
      EXPECT_EQ(cross->status, 403) << authority;
    }
  }
}

TEST(AccessHosts, LoopbackHostsPassWithTheirOwnOrigin) {
  const AccessPolicy policy("", /*loopback_bind=*/true);
  for (const std::string& authority :
       {"127.0.0.1", "127.0.0.1:8000", "localhost:8000", "[::1]", "[::1]:8000", "127.3.4.5:1"}) {
    EXPECT_FALSE(policy.check(request_with(authority), true).has_value()) << authority;
    EXPECT_FALSE(policy.check(request_with(authority, "http://" + authority), true).has_value())
        << authority;
  }
}

TEST(AccessHosts, AnyAddressOnlyWithoutOrigin) {
  const AccessPolicy policy("", /*loopback_bind=*/true);
  // openpi's stock client: ws://0.0.0.0:PORT, no Origin.
  EXPECT_FALSE(policy.check(request_with("0.0.0.0:8000"), true).has_value());
  EXPECT_FALSE(policy.check(request_with("0.0.0.0"), true).has_value());
  // A browser page at http://0.0.0.0:8000 sends its Origin: refused, even though it matches.
  for (const std::string& authority : {"0.0.0.0", "0.0.0.0:8000"}) {
    const auto r = policy.check(request_with(authority, "http://" + authority), true);
    ASSERT_TRUE(r.has_value()) << authority;
    EXPECT_EQ(r->status, 403) << authority;
  }
  // Nor does an Origin of 0.0.0.0 pass on a loopback Host.
  EXPECT_EQ(policy.check(request_with("127.0.0.1:8000", "http://0.0.0.0:8000"), true)->status, 403);
  // "0.0.0.0" spelt otherwise is not the any-address.
  EXPECT_EQ(policy.check(request_with("0.0.0.0.evil.com:8000"), true)->status, 403);
  EXPECT_EQ(policy.check(request_with("0:8000"), true)->status, 403);
}

TEST(AccessHosts, NonLoopbackBindChecksOnlyOriginAndToken) {
  // Bound to a LAN address with a token: the Host is whatever name the LAN uses.
  const AccessPolicy policy("t0ken", /*loopback_bind=*/false);
  Request r = request_with("robot.lan:8000");
  r.headers["authorization"] = "Bearer t0ken";
  EXPECT_FALSE(policy.check(r, true).has_value());
  r.headers["origin"] = "http://127.evil.com:8000";
  EXPECT_EQ(policy.check(r, true)->status, 403);
}

}  // namespace
}  // namespace vla::serve
