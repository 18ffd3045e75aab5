#pragma once
/// @file
/// Opening a device stream for reading: a file, a FIFO, standard input (`-`), a serial device
/// (a character device is put in raw mode at the given baud rate, 8 data bits, no parity, one stop
/// bit, through termios) or a network source (`tcp://HOST:PORT`, `udp://[HOST:]PORT`:
/// net_source.hpp).

#include "net_source.hpp"

#include <istream>
#include <memory>
#include <streambuf>
#include <string>

namespace tnav::app
{

/// A std::istream over a file descriptor. Move-only; closes what it opened.
class DeviceInput
{
public:
  /// Opens `path` (`-` is standard input). `baud` applies to serial devices only: one of 4800,
  /// 9600, 19200, 38400, 57600, 115200, 230400. Throws tnav::Error naming the path and the reason.
  DeviceInput(const std::string& path, int baud, NetOptions net = {});
  ~DeviceInput();
  DeviceInput(const DeviceInput&) = delete;
  DeviceInput& operator=(const DeviceInput&) = delete;

  [[nodiscard]] std::istream& stream() { return stream_; }
  /// True for a regular file (which can be read twice, e.g. to detect its format).
  [[nodiscard]] bool seekable() const noexcept { return seekable_; }
  /// The file descriptor read (for poll(); still owned by this object).
  [[nodiscard]] int fd() const noexcept { return fd_; }
  /// Reads what has come (waiting for something), as read(2) does; a network source connects
  /// again after a drop (NetSource::read). 0 at the end of the stream.
  ssize_t read_some(char* data, std::size_t size);

private:
  class Buffer : public std::streambuf
  {
  public:
    Buffer(int fd, DeviceInput* owner) : fd_(fd), owner_(owner) {}

  protected:
    int_type underflow() override;
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override;
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override;

  private:
    int fd_;
    DeviceInput* owner_;
    char data_[4096];
  };

  int fd_ = -1;
  bool owned_ = false;
  std::unique_ptr<NetSource> net_;
  bool seekable_ = false;
  std::unique_ptr<Buffer> buffer_;
  std::istream stream_{nullptr};
};

} // namespace tnav::app
