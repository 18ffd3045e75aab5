#include "create_beside.hpp"

#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <random>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace tnav::storage::detail
{
namespace
{

std::string message_of(int error)
{
  return std::error_code(error, std::generic_category()).message();
}

std::filesystem::path folder_of(const std::filesystem::path& file)
{
  return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

} // namespace

std::filesystem::path create_beside(const std::filesystem::path& file)
{
  static constexpr char kLetters[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device seed;
  std::mt19937_64 random(seed());
  std::uniform_int_distribution<std::size_t> pick(0, sizeof kLetters - 2);
  for (int attempt = 0; attempt < 100; ++attempt)
  {
    std::string suffix = ".new.";
    for (int i = 0; i < 6; ++i)
    {
      suffix += kLetters[pick(random)];
    }
    const std::filesystem::path path = file.string() + suffix;
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0)
    {
      ::close(fd);
      return path;
    }
    if (errno != EEXIST)
    {
      const int error = errno;
      std::error_code ec;
      if (!std::filesystem::is_directory(folder_of(file), ec))
      {
        throw StorageError(fmt::format("{}: cannot create it: the folder '{}' does not exist (expected a path in an "
                                       "existing folder)",
          file.string(), folder_of(file).string()));
      }
      throw StorageError(fmt::format("{}: cannot create a file in '{}': {} (expected a writable folder)", file.string(),
        folder_of(file).string(), message_of(error)));
    }
  }
  throw StorageError(fmt::format("{}: cannot find a free temporary name beside it", file.string()));
}

void rename_into_place(const std::filesystem::path& built, const std::filesystem::path& file)
{
  if (::renameat2(AT_FDCWD, built.c_str(), AT_FDCWD, file.c_str(), RENAME_NOREPLACE) != 0)
  {
    int error = errno;
    if (error == EINVAL || error == ENOSYS)
    {
      // A file system without RENAME_NOREPLACE: a hard link refuses an existing name too.
      error = ::link(built.c_str(), file.c_str()) == 0 ? 0 : errno;
      ::unlink(built.c_str());
    }
    else
    {
      ::unlink(built.c_str());
    }
    if (error == EEXIST)
    {
      throw StorageError(fmt::format("{}: the file already exists (expected a new file name)", file.string()));
    }
    if (error != 0)
    {
      throw StorageError(fmt::format("{}: cannot move the new project into place: {}", file.string(), message_of(error)));
    }
  }
  const int dir = ::open(folder_of(file).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0)
  {
    (void)::fsync(dir);
    ::close(dir);
  }
}

} // namespace tnav::storage::detail
