#include <tnav/ops/write_file.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <streambuf>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace tnav::ops
{

/// Buffered writes to a descriptor; remembers the first error.
struct PendingFile::Buffer : std::streambuf
{
  explicit Buffer(int descriptor) : fd(descriptor), bytes(std::size_t{1} << 16)
  {
    setp(bytes.data(), bytes.data() + bytes.size());
  }

  int_type overflow(int_type c) override
  {
    if (!drain())
    {
      return traits_type::eof();
    }
    if (!traits_type::eq_int_type(c, traits_type::eof()))
    {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }

  int sync() override { return drain() ? 0 : -1; }

  bool drain()
  {
    const char* p = pbase();
    while (p < pptr() && error == 0)
    {
      const ssize_t n = ::write(fd, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR)
      {
        continue;
      }
      if (n <= 0)
      {
        error = n < 0 ? errno : EIO;
        break;
      }
      p += n;
    }
    setp(bytes.data(), bytes.data() + bytes.size());
    return error == 0;
  }

  int fd;
  int error = 0;
  std::vector<char> bytes;
};

PendingFile::PendingFile(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}

PendingFile::~PendingFile()
{
  if (fd_ >= 0)
  {
    ::close(fd_);
  }
}

std::ostream& PendingFile::stream()
{
  if (!stream_)
  {
    buffer_ = std::make_unique<Buffer>(fd_);
    stream_ = std::make_unique<std::ostream>(buffer_.get());
  }
  return *stream_;
}

namespace
{

std::string kind_of(std::filesystem::file_type type)
{
  switch (type)
  {
  case std::filesystem::file_type::directory:
    return "a directory";
  case std::filesystem::file_type::fifo:
    return "a FIFO";
  case std::filesystem::file_type::character:
    return "a character device";
  case std::filesystem::file_type::block:
    return "a block device";
  case std::filesystem::file_type::socket:
    return "a socket";
  default:
    return "not a regular file";
  }
}

/// Where `out` is written: the target of a symbolic link, else `out`.
std::filesystem::path destination(const std::filesystem::path& out)
{
  std::error_code ec;
  if (std::filesystem::is_symlink(std::filesystem::symlink_status(out, ec)))
  {
    const std::filesystem::path target = std::filesystem::weakly_canonical(out, ec);
    if (!ec)
    {
      return target;
    }
  }
  return out;
}

std::string system_message(int error)
{
  return std::error_code(error, std::generic_category()).message();
}

/// The mode of a new file: 0666 less the umask (read without changing it, where /proc says it).
mode_t new_file_mode()
{
  mode_t mask = 022;
  if (std::FILE* f = std::fopen("/proc/self/status", "r"))
  {
    char line[256];
    while (std::fgets(line, sizeof line, f) != nullptr)
    {
      unsigned int value = 0;
      if (std::sscanf(line, "Umask: %o", &value) == 1)
      {
        mask = static_cast<mode_t>(value);
        break;
      }
    }
    std::fclose(f);
  }
  return static_cast<mode_t>(0666 & ~mask);
}

} // namespace

void check_output(const std::filesystem::path& out, std::span<const KeptFile> keep)
{
  if (out.empty())
  {
    throw Error("the output file name is empty (expected a file to write)");
  }
  const std::filesystem::path target = destination(out);
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(target, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
  {
    throw Error(fmt::format("{}: is {}, not a regular file (expected a file to write, or a new name)", out.string(),
      kind_of(status.type())));
  }
  if (std::filesystem::exists(status))
  {
    for (const KeptFile& k : keep)
    {
      if (std::filesystem::equivalent(target, k.path, ec) && !ec)
      {
        throw Error(fmt::format("{}: is {} itself (expected another file to write to)", out.string(), k.what));
      }
    }
  }
}

void write_file(const std::filesystem::path& out, const std::function<void(PendingFile&)>& write,
  std::span<const KeptFile> keep)
{
  check_output(out, keep);
  const std::filesystem::path target = destination(out);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string name = (folder / (target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0)
  {
    const int error = errno;
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec))
    {
      throw Error(fmt::format("{}: cannot write: the folder '{}' does not exist", out.string(), folder.string()));
    }
    throw Error(fmt::format("{}: cannot create a file in '{}': {}", out.string(), folder.string(), system_message(error)));
  }
  PendingFile file(fd, name);
  const auto fail = [&](const std::string& what, int error) {
    ::unlink(name.c_str());
    throw Error(fmt::format("{}: {}: {}", out.string(), what, system_message(error)));
  };
  struct stat existing{};
  const mode_t mode =
    ::stat(target.c_str(), &existing) == 0 ? static_cast<mode_t>(existing.st_mode & 07777) : new_file_mode();
  if (::fchmod(fd, mode) != 0)
  {
    fail("cannot set the mode of the new file", errno);
  }
  try
  {
    write(file);
  }
  catch (...)
  {
    ::unlink(name.c_str());
    throw;
  }
  if (file.stream_)
  {
    file.stream_->flush();
    if (file.buffer_->error != 0 || !*file.stream_)
    {
      fail("writing failed", file.buffer_->error != 0 ? file.buffer_->error : EIO);
    }
  }
  if (::fsync(fd) != 0)
  {
    fail("writing failed", errno);
  }
  if (::rename(name.c_str(), target.c_str()) != 0)
  {
    fail("cannot move the written file into place", errno);
  }
  // The rename itself is durable once the folder is.
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0)
  {
    (void)::fsync(dir);
    ::close(dir);
  }
}

} // namespace tnav::ops
