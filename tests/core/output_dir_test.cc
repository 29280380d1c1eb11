#include "coplanar/core/output_dir.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "coplanar/core/error.h"
#include "test_util.h"

namespace coplanar {
namespace {
namespace fs = std::filesystem;

// A folder an earlier run committed, holding `name` = `text`.
void CommitResult(const std::string& dir, const std::string& name,
                  const std::string& text) {
  OutputDir out(dir);
  testing::WriteText(out.Stage(name), text);
  out.Commit();
}

TEST(OutputDir, FailedRunLeavesThePreviousResultAndNothingElse) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "a.csv", "old");
  {
    OutputDir out(dir);
    testing::WriteText(out.Stage("a.csv"), "new");
    testing::WriteText(out.Stage("b.csv"), "new");
    // no Commit(): simulated failure
  }
  EXPECT_EQ(testing::ReadText(dir + "/a.csv"), "old");
  EXPECT_FALSE(fs::exists(dir + "/b.csv"));
  EXPECT_EQ(testing::CountEntries(root.str()), 1);  // no staging, no lock
}

TEST(OutputDir, CommitRenamesStagedFiles) {
  testing::TempDir dir("out");
  CommitResult(dir / "sub", "a.csv", "x");
  EXPECT_EQ(testing::ReadText(dir / "sub/a.csv"), "x");
  // a.csv and the manifest that makes the folder the next run's to replace
  EXPECT_EQ(testing::CountEntries(dir / "sub"), 2);
  EXPECT_EQ(testing::ReadText(dir / "sub/.coplanar-output"), "a.csv\n");
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

TEST(OutputDir, CommitReplacesTheWholeFolderSoNothingStaleStays) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "overlay.mp4", "earlier clip");
  CommitResult(dir, "a.csv", "new");
  EXPECT_FALSE(fs::exists(dir + "/overlay.mp4"));
  EXPECT_EQ(testing::ReadText(dir + "/a.csv"), "new");
  EXPECT_EQ(testing::CountEntries(root.str()), 1);
}

TEST(OutputDir, EntryOfTheOldResultReplacedByAFolderIsReplacedToo) {
  // Issue 15 case 3: a rename onto summary.json failed when it was a folder.
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "summary.json", "{}");
  fs::remove(dir + "/summary.json");
  fs::create_directory(dir + "/summary.json");
  CommitResult(dir, "summary.json", "{\"new\": 1}");
  EXPECT_EQ(testing::ReadText(dir + "/summary.json"), "{\"new\": 1}");
}

TEST(OutputDir, FailedSwapPutsThePreviousResultBack) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "a.csv", "old");
  {
    OutputDir out(dir);
    testing::WriteText(out.Stage("a.csv"), "new");
    OutputDir::FailNextSwapForTesting();
    try {
      out.Commit();
      ADD_FAILURE() << "Commit() did not throw";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("previous result is back"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(testing::ReadText(dir + "/a.csv"), "old");
  EXPECT_EQ(testing::CountEntries(dir), 2);
  EXPECT_EQ(testing::CountEntries(root.str()), 1);
}

TEST(OutputDir, FolderWithFilesCoplanarDidNotWriteIsRefused) {
  testing::TempDir dir("out");
  testing::WriteText(dir / "keep.txt", "user data");
  try {
    OutputDir out(dir.str());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'keep.txt'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(testing::ReadText(dir / "keep.txt"), "user data");
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

TEST(OutputDir, InputInsideTheFolderIsRefused) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "camera.yml", "calibration");
  try {
    OutputDir out(dir, {"", dir + "/camera.yml"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inside the output folder"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(testing::ReadText(dir + "/camera.yml"), "calibration");
  // Beside the folder is fine.
  testing::WriteText(root / "camera.yml", "calibration");
  EXPECT_NO_THROW(OutputDir(dir, {root / "camera.yml"}));
}

TEST(OutputDir, SecondRunOnTheSameFolderIsLockedOut) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  OutputDir first(dir);
  try {
    OutputDir second(dir);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another coplanar run (pid " +
                                         std::to_string(::getpid()) + ")"),
              std::string::npos)
        << e.what();
  }
  testing::WriteText(first.Stage("a.csv"), "x");
  first.Commit();
  EXPECT_EQ(testing::ReadText(dir + "/a.csv"), "x");
}

TEST(OutputDir, LeftoversOfAKilledRunAreCleanedUp) {
  testing::TempDir root("out");
  const std::string dir = root / "result";
  CommitResult(dir, "a.csv", "old");
  // A run killed mid-swap: the old result aside, its staging folder.
  fs::rename(dir, root / ".result.coplanar-old-999999");
  fs::create_directory(root / ".result.coplanar-staging-999999");
  { OutputDir out(dir); }
  EXPECT_EQ(testing::ReadText(dir + "/a.csv"), "old");
  EXPECT_EQ(testing::CountEntries(root.str()), 1);
}

TEST(OutputDir, ParentsARunCreatedAreRemovedWhenItFails) {
  testing::TempDir root("out");
  { OutputDir out(root / "a/b/c"); }
  EXPECT_EQ(testing::CountEntries(root.str()), 0);
  {
    OutputDir out(root / "a/b/c");
    testing::WriteText(out.Stage("x"), "x");
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(root / "a/b/c/x"));
}

TEST(OutputDir, UnwritableFolderIsInputError) {
  testing::TempDir dir("out");
  testing::WriteText(dir / "file", "");
  EXPECT_THROW(OutputDir(dir / "file"), InputError);
  EXPECT_THROW(OutputDir("/proc/coplanar-cannot-write"), InputError);
  EXPECT_THROW(OutputDir("/"), InputError);
}

TEST(OutputFile, FullDiskIsInputErrorNamingTheFile) {
  OutputFile out("/dev/full");
  out << std::string(100, 'x');
  try {
    out.Close();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/full: write failed: No space left on device");
  }
  EXPECT_THROW(WriteTextFile("/dev/full", "x"), InputError);
  EXPECT_THROW(WriteTextFile("/proc/coplanar-no/file", "x"), InputError);
}

TEST(AtomicFile, NothingUnderTheFinalNameUntilCommit) {
  testing::TempDir dir("out");
  {
    AtomicFile file(dir / "a.json");
    testing::WriteText(file.temp_path(), "x");
    EXPECT_FALSE(fs::exists(dir / "a.json"));
  }
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
  AtomicFile file(dir / "a.json");
  testing::WriteText(file.temp_path(), "x");
  file.Commit();
  EXPECT_EQ(testing::ReadText(dir / "a.json"), "x");
}

}  // namespace
}  // namespace coplanar
