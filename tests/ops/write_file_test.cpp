// ops::write_file: what it leaves behind when it succeeds, when the writer fails, and what it
// refuses to write over.

#include <tnav/ops/write_file.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <sys/stat.h>
#include <unistd.h>

namespace tnav::ops
{
namespace
{

namespace fs = std::filesystem;

class WriteFile : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = fs::temp_directory_path() / ("tnav_write_file_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read(const fs::path& p)
  {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  /// The files in the folder, so that a leftover temporary file shows.
  [[nodiscard]] std::size_t entries() const
  {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
};

TEST_F(WriteFile, WritesTheStreamAndLeavesNoTemporaryFile)
{
  const fs::path out = dir_ / "out.csv";
  std::string big(300000, 'x'); // several buffers' worth
  write_file(out, [&](PendingFile& f) { f.stream() << "a,b\n" << big; });
  EXPECT_EQ(read(out), "a,b\n" + big);
  EXPECT_EQ(entries(), 1U);
}

TEST_F(WriteFile, AWriterThatThrowsLeavesTheOldFileAsItWas)
{
  const fs::path out = dir_ / "out.csv";
  put(out, "old");
  EXPECT_THROW(write_file(out,
                 [](PendingFile& f) {
                   f.stream() << "half";
                   throw std::runtime_error("interrupted");
                 }),
    std::runtime_error);
  EXPECT_EQ(read(out), "old");
  EXPECT_EQ(entries(), 1U);
}

TEST_F(WriteFile, AWriterByPathWritesTheTemporaryFileInTheSameFolder)
{
  const fs::path out = dir_ / "picture.png";
  fs::path seen;
  write_file(out, [&](PendingFile& f) {
    seen = f.path();
    EXPECT_TRUE(fs::exists(f.path()));
    put(f.path(), "png bytes");
  });
  EXPECT_EQ(seen.parent_path(), dir_);
  EXPECT_NE(seen, out);
  EXPECT_FALSE(fs::exists(seen));
  EXPECT_EQ(read(out), "png bytes");
}

TEST_F(WriteFile, KeepsTheModeOfTheFileItReplaces)
{
  const fs::path out = dir_ / "out.csv";
  put(out, "old");
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  write_file(out, [](PendingFile& f) { f.stream() << "new"; });
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all,
    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(read(out), "new");
}

TEST_F(WriteFile, ANewFileGetsTheUmasksMode)
{
  const mode_t mask = ::umask(027);
  const fs::path out = dir_ / "new.csv";
  write_file(out, [](PendingFile& f) { f.stream() << "new"; });
  ::umask(mask);
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all,
    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

TEST_F(WriteFile, FollowsASymbolicLinkToItsTarget)
{
  const fs::path target = dir_ / "target.csv";
  const fs::path link = dir_ / "link.csv";
  put(target, "old");
  fs::create_symlink(target, link);
  write_file(link, [](PendingFile& f) { f.stream() << "new"; });
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read(target), "new");
}

TEST_F(WriteFile, RefusesAFileToKeepUnderAnyName)
{
  const fs::path project = dir_ / "p.gpkg";
  put(project, "the project");
  fs::create_symlink(project, dir_ / "alias.gpkg");
  const KeptFile keep[] = {{project, "the project file"}};
  for (const fs::path& out : {project, dir_ / "alias.gpkg", dir_ / "." / "p.gpkg"})
  {
    try
    {
      write_file(out, [](PendingFile& f) { f.stream() << "export"; }, keep);
      ADD_FAILURE() << out << " was written over";
    }
    catch (const Error& e)
    {
      EXPECT_NE(std::string(e.what()).find("is the project file itself"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read(project), "the project");
  EXPECT_EQ(entries(), 2U);
}

TEST_F(WriteFile, RefusesWhatIsNotARegularFile)
{
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::pair<fs::path, std::string> cases[] = {
    {dir_, "is a directory"}, {fifo, "is a FIFO"}, {"/dev/null", "is a character device"}};
  for (const auto& [out, what] : cases)
  {
    try
    {
      write_file(out, [](PendingFile& f) { f.stream() << "x"; });
      ADD_FAILURE() << out << " was written";
    }
    catch (const Error& e)
    {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(entries(), 1U);
}

TEST_F(WriteFile, NamesAFolderThatDoesNotExist)
{
  try
  {
    write_file(dir_ / "missing" / "out.csv", [](PendingFile& f) { f.stream() << "x"; });
    FAIL() << "written into a folder that does not exist";
  }
  catch (const Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

} // namespace
} // namespace tnav::ops
