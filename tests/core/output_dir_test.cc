#include "coplanar/core/output_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "coplanar/core/error.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(OutputDir, NothingAppearsUnderFinalNamesWithoutCommit) {
  testing::TempDir dir("out");
  testing::WriteText(dir / "keep.txt", "user data");
  {
    OutputDir out(dir.str());
    std::ofstream(out.Stage("a.csv")) << "x";
    // no Commit(): simulated failure
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "a.csv"));
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);  // staging removed
  EXPECT_EQ(testing::ReadText(dir / "keep.txt"), "user data");
}

TEST(OutputDir, CommitRenamesStagedFiles) {
  testing::TempDir dir("out");
  {
    OutputDir out(dir / "sub");
    std::ofstream(out.Stage("a.csv")) << "x";
    out.Commit();
  }
  EXPECT_EQ(testing::ReadText(dir / "sub/a.csv"), "x");
  EXPECT_EQ(testing::CountEntries(dir / "sub"), 1);
}

TEST(OutputDir, UnwritableFolderIsInputError) {
  testing::TempDir dir("out");
  testing::WriteText(dir / "file", "");
  EXPECT_THROW(OutputDir(dir / "file"), InputError);
  EXPECT_THROW(OutputDir("/proc/coplanar-cannot-write"), InputError);
}

}  // namespace
}  // namespace coplanar
