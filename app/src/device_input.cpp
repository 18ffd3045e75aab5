#include "device_input.hpp"

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

namespace tnav::app
{
namespace
{

speed_t baud_constant(int baud, const std::string& path)
{
  switch (baud)
  {
  case 4800:
    return B4800;
  case 9600:
    return B9600;
  case 19200:
    return B19200;
  case 38400:
    return B38400;
  case 57600:
    return B57600;
  case 115200:
    return B115200;
  case 230400:
    return B230400;
  default:
    throw UsageError(fmt::format("--baud: {} for {} (expected 4800, 9600, 19200, 38400, 57600, 115200 or 230400)",
      baud, path));
  }
}

} // namespace

DeviceInput::DeviceInput(const std::string& path, int baud, NetOptions net)
{
  if (is_net_url(path))
  {
    net_ = std::make_unique<NetSource>(path, net);
    fd_ = net_->fd();
  }
  else if (path == "-")
  {
    fd_ = STDIN_FILENO;
  }
  else
  {
    fd_ = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC);
    if (fd_ < 0)
    {
      throw Error(fmt::format("{}: cannot open for reading: {}", path, std::strerror(errno)));
    }
    owned_ = true;
  }
  struct stat st
  {
  };
  if (!net_ && ::fstat(fd_, &st) == 0)
  {
    seekable_ = S_ISREG(st.st_mode);
    if (S_ISCHR(st.st_mode) && ::isatty(fd_) == 1 && path != "-")
    {
      termios tio{};
      if (::tcgetattr(fd_, &tio) != 0)
      {
        const std::string why = std::strerror(errno);
        ::close(fd_);
        throw Error(fmt::format("{}: cannot read the serial settings: {}", path, why));
      }
      ::cfmakeraw(&tio);
      const speed_t speed = baud_constant(baud, path);
      ::cfsetispeed(&tio, speed);
      ::cfsetospeed(&tio, speed);
      tio.c_cflag |= CLOCAL | CREAD;
      tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
      tio.c_cc[VMIN] = 1; // block until a byte arrives
      tio.c_cc[VTIME] = 0;
      if (::tcsetattr(fd_, TCSANOW, &tio) != 0)
      {
        const std::string why = std::strerror(errno);
        ::close(fd_);
        throw Error(fmt::format("{}: cannot set {} baud 8N1: {}", path, baud, why));
      }
    }
  }
  buffer_ = std::make_unique<Buffer>(fd_, this);
  stream_.rdbuf(buffer_.get());
}

DeviceInput::~DeviceInput()
{
  if (owned_)
  {
    ::close(fd_);
  }
}

ssize_t DeviceInput::read_some(char* data, std::size_t size)
{
  if (net_)
  {
    return net_->read(data, size);
  }
  ssize_t n = 0;
  do
  {
    n = ::read(fd_, data, size);
  } while (n < 0 && errno == EINTR);
  return n;
}

DeviceInput::Buffer::int_type DeviceInput::Buffer::underflow()
{
  if (gptr() < egptr())
  {
    return traits_type::to_int_type(*gptr());
  }
  const ssize_t n = owner_->read_some(data_, sizeof data_);
  if (n <= 0)
  {
    return traits_type::eof();
  }
  setg(data_, data_, data_ + n);
  return traits_type::to_int_type(*gptr());
}

DeviceInput::Buffer::pos_type DeviceInput::Buffer::seekoff(
  off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which)
{
  if (!(which & std::ios_base::in))
  {
    return pos_type(off_type(-1));
  }
  if (dir == std::ios_base::cur)
  {
    // The kernel's offset is past what is buffered and not yet read.
    const off_type buffered = egptr() - gptr();
    const off_t at = ::lseek(fd_, 0, SEEK_CUR);
    if (at < 0)
    {
      return pos_type(off_type(-1));
    }
    if (off == 0)
    {
      return pos_type(at - buffered);
    }
    return seekpos(pos_type(at - buffered + off), which);
  }
  const off_t at = ::lseek(fd_, off, dir == std::ios_base::beg ? SEEK_SET : SEEK_END);
  setg(data_, data_, data_);
  return at < 0 ? pos_type(off_type(-1)) : pos_type(at);
}

DeviceInput::Buffer::pos_type DeviceInput::Buffer::seekpos(pos_type pos, std::ios_base::openmode which)
{
  return seekoff(off_type(pos), std::ios_base::beg, which);
}

} // namespace tnav::app
