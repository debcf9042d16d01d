#include <grasp/core/io_util.h>

#include <algorithm>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace grasp {
namespace {

TEST(IoUtil, WriteFileAtomicReplacesAndLeavesNoTemporary) {
  test::TempDir tmp;
  const auto p = tmp.path() / "sub" / "a.txt";
  WriteFileAtomic(p, "first");
  WriteFileAtomic(p, "second\n");
  EXPECT_EQ(ReadTextFile(p), "second\n");
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(IoUtil, ReadTextFileNamesAMissingFile) {
  test::TempDir tmp;
  try {
    ReadTextFile(tmp.path() / "nope.txt");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.txt"), std::string::npos) << e.what();
  }
}

TEST(IoUtil, WarningSaysFileAndLine) {
  const Warning w{"a/b.txt", 7, "odd value"};
  const std::string s = w.ToString();
  EXPECT_NE(s.find("a/b.txt"), std::string::npos) << s;
  EXPECT_NE(s.find("7"), std::string::npos) << s;
  EXPECT_NE(s.find("odd value"), std::string::npos) << s;
}

// The files of a folder, temporaries (".NAME.tmpPID_RANDOM") included.
std::vector<std::string> Names(const std::filesystem::path& dir) {
  std::vector<std::string> n;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

TEST(IoUtil, OutputErrorNamesThePathAndTheReason) {
  const OutputError e("out/p.json", "cannot write", ENOSPC);
  EXPECT_EQ(std::string(e.what()), "out/p.json: cannot write: No space left on device");
  EXPECT_EQ(e.path(), "out/p.json");
  EXPECT_EQ(std::string(OutputError("a", "b").what()), "a: b");
}

TEST(IoUtil, AFolderThatCannotBeCreatedIsAnOutputErrorNamingTheTarget) {
  test::TempDir tmp;
  WriteFileAtomic(tmp.path() / "blocker", "x");
  try {
    WriteFileAtomic(tmp.path() / "blocker" / "sub" / "a.json", "{}");
    ADD_FAILURE();
  } catch (const OutputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind((tmp.path() / "blocker" / "sub" / "a.json").string() + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("Not a directory"), std::string::npos) << m;
  }
  EXPECT_THROW(CreateOutputFolder(tmp.path() / "blocker" / "run"), OutputError);
  EXPECT_EQ(ReadTextFile(tmp.path() / "blocker"), "x");
  EXPECT_EQ(Names(tmp.path()), std::vector<std::string>{"blocker"});
}

TEST(IoUtil, AWriterNotCommittedLeavesTheOldFileAndNothingElse) {
  test::TempDir tmp;
  const auto p = tmp.path() / "a.txt";
  WriteFileAtomic(p, "old");
  {
    AtomicFileWriter w(p);
    w.Write("new, but never committed", 24);
  }
  EXPECT_EQ(ReadTextFile(p), "old");
  EXPECT_EQ(Names(tmp.path()), std::vector<std::string>{"a.txt"});
  AtomicFileWriter w(p);
  w.Write("ne", 2);
  w.Write("w", 1);
  w.Commit();
  EXPECT_EQ(ReadTextFile(p), "new");
  EXPECT_THROW(w.Commit(), OutputError);
  EXPECT_EQ(Names(tmp.path()), std::vector<std::string>{"a.txt"});
}

// A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored) makes write() fail with EFBIG, as a full disk fails with ENOSPC:
// in a child process, so the limit does not outlive the test.
TEST(IoUtil, AWriteFailureIsAnOutputErrorAndLeavesTheOldFileAndNoTemporary) {
  test::TempDir tmp;
  const auto p = tmp.path() / "big.txt";
  WriteFileAtomic(p, "old");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{1000, 1000};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      WriteFileAtomic(p, std::string(5000, 'x'));
    } catch (const OutputError& e) {
      const std::string m = e.what();
      ::_exit(m == p.string() + ": cannot write: File too large" ? 0 : 2);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: another message, 3: another exception, 4: no exception";
  EXPECT_EQ(ReadTextFile(p), "old");
  EXPECT_EQ(Names(tmp.path()), std::vector<std::string>{"big.txt"});
}

TEST(IoUtil, WritersOfOneFileAtOnceLeaveOneWholeVersion) {
  test::TempDir tmp;
  const auto p = tmp.path() / "shared.txt";
  std::vector<std::string> versions;
  for (char c : std::string("abcd")) versions.push_back(std::string(200000, c) + "\n");
  std::vector<std::thread> threads;
  for (const std::string& v : versions)
    threads.emplace_back([&p, &v]() {
      for (int i = 0; i < 5; ++i) WriteFileAtomic(p, v);
    });
  for (int i = 0; i < 50; ++i) {  // meanwhile every read is one whole version (or the file is not there yet)
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) continue;
    const std::string now = ReadTextFile(p);
    EXPECT_NE(std::find(versions.begin(), versions.end(), now), versions.end()) << now.size() << " bytes";
  }
  for (auto& t : threads) t.join();
  EXPECT_NE(std::find(versions.begin(), versions.end(), ReadTextFile(p)), versions.end());
  EXPECT_EQ(Names(tmp.path()), std::vector<std::string>{"shared.txt"});
}

}  // namespace
}  // namespace grasp
