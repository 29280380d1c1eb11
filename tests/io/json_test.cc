#include "coplanar/io/json.h"

#include <gtest/gtest.h>

#include <cmath>

namespace coplanar {
namespace {

TEST(Json, DumpThenParseKeepsValuesAndOrder) {
  Json j = Json::Object();
  j["zeta"] = 1;
  j["alpha"] = "text with \"quotes\"\nand a newline";
  j["list"] = Json::Numbers({1.5, -2.25, 1e-7});
  j["nested"]["flag"] = true;
  j["nested"]["none"] = nullptr;
  for (int indent : {-1, 2}) {
    Json back = Json::Parse(j.Dump(indent));
    ASSERT_TRUE(back.is_object());
    ASSERT_EQ(back.members().size(), 4u);
    EXPECT_EQ(back.members()[0].first, "zeta");
    EXPECT_EQ(back.Get("zeta")->number(), 1);
    EXPECT_EQ(back.Get("alpha")->string(), j.Get("alpha")->string());
    ASSERT_EQ(back.Get("list")->size(), 3u);
    EXPECT_DOUBLE_EQ(back.Get("list")->at(1).number(), -2.25);
    EXPECT_DOUBLE_EQ(back.Get("list")->at(2).number(), 1e-7);
    EXPECT_TRUE(back.Get("nested")->Get("flag")->boolean());
    EXPECT_TRUE(back.Get("nested")->Get("none")->is_null());
  }
}

TEST(Json, NonFiniteNumbersBecomeNull) {
  Json j = Json::Numbers({NAN, INFINITY, 2.0});
  EXPECT_EQ(j.Dump(-1), "[null,null,2]");
}

TEST(Json, ParseRejectsMalformedText) {
  EXPECT_THROW(Json::Parse("{\"a\": }"), std::runtime_error);
  EXPECT_THROW(Json::Parse("[1, 2"), std::runtime_error);
  EXPECT_THROW(Json::Parse("{} extra"), std::runtime_error);
}

TEST(Json, ControlCharactersAreEscaped) {
  EXPECT_EQ(JsonQuote(std::string("a\tb\x01", 4)), "\"a\\tb\\u0001\"");
}

}  // namespace
}  // namespace coplanar
