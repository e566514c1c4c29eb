// JSON through a config's visit() list: round trip, and the same key-naming errors as YAML.
#include "vla/core/config_json.h"

#include <gtest/gtest.h>

#include "vla/core/error.h"

namespace {

struct Inner {
  double lr = 2e-4;
  std::vector<std::string> names = {"q_proj", "v_proj"};
  template <class V>
  void visit(V& v) {
    v("lr", lr);
    v("names", names);
  }
  void validate() const {
    if (lr <= 0) vla::throw_bad_config("inner.lr must be > 0");
  }
};

struct Outer {
  std::string head = "flow";
  bool flag = false;
  std::int64_t steps = 100;
  std::vector<std::int64_t> widths = {32, 64};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v("head", head);
    v("flag", flag);
    v("steps", steps);
    v("widths", widths);
    v("inner", inner);
  }
};

std::string error_of(const nlohmann::json& j) {
  try {
    vla::config::from_json<Outer>(j, "ckpt/config.json");
  } catch (const vla::Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigJson, RoundTripKeepsEveryFieldAndType) {
  Outer o;
  o.head = "true";  // a string that looks like a YAML boolean stays a string
  o.flag = true;
  o.steps = 123456789012;
  o.widths = {1, 2, 3};
  o.inner.lr = 0.1 + 0.2;  // not exactly representable in short decimal
  o.inner.names = {"a b", "ü"};
  const nlohmann::json j = vla::config::to_json(o);
  EXPECT_TRUE(j["flag"].is_boolean());
  EXPECT_TRUE(j["steps"].is_number_integer());
  EXPECT_TRUE(j["head"].is_string());
  const Outer back = vla::config::from_json<Outer>(j, "x.json");
  EXPECT_EQ(back.head, "true");
  EXPECT_TRUE(back.flag);
  EXPECT_EQ(back.steps, 123456789012);
  EXPECT_EQ(back.widths, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(back.inner.lr, 0.1 + 0.2);  // bit-exact
  EXPECT_EQ(back.inner.names, (std::vector<std::string>{"a b", "ü"}));
  EXPECT_EQ(vla::config::to_json(back), j);
}

TEST(ConfigJson, MissingKeysKeepDefaults) {
  const Outer o = vla::config::from_json<Outer>(nlohmann::json{{"steps", 7}}, "x.json");
  EXPECT_EQ(o.steps, 7);
  EXPECT_EQ(o.head, "flow");
  EXPECT_EQ(o.inner.lr, 2e-4);
}

TEST(ConfigJson, ErrorsNameTheKeyAndTheFile) {
  const std::string unknown = error_of({{"inner", {{"lrr", 1.0}}}});
  EXPECT_NE(unknown.find("inner.lrr"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("ckpt/config.json"), std::string::npos) << unknown;
  const std::string type = error_of({{"steps", "many"}});
  EXPECT_NE(type.find("steps"), std::string::npos) << type;
  const std::string list = error_of({{"widths", {1, "x"}}});
  EXPECT_NE(list.find("widths[1]"), std::string::npos) << list;
  const std::string invalid = error_of({{"inner", {{"lr", -1.0}}}});
  EXPECT_NE(invalid.find("inner.lr must be > 0"), std::string::npos) << invalid;
  EXPECT_NE(error_of(nlohmann::json::array()), "");
}

}  // namespace
