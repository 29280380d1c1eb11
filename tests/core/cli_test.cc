#include <gtest/gtest.h>

#include "test_util.h"

namespace coplanar {
namespace {

TEST(Cli, VersionAndHelpSucceed) {
  auto version = testing::RunCoplanar("version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("coplanar 0."), std::string::npos);
  auto help = testing::RunCoplanar("help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("commands:"), std::string::npos);
}

TEST(Cli, UnknownCommandIsExitTwo) {
  auto result = testing::RunCoplanar("frobnicate");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("unknown command"), std::string::npos);
}

}  // namespace
}  // namespace coplanar
