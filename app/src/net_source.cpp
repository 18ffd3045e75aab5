#include "net_source.hpp"

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <string_view>
#include <thread>

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace tnav::app
{

bool is_net_url(std::string_view path)
{
  return path.starts_with("tcp://") || path.starts_with("udp://") || is_gpsd_url(path);
}

bool is_gpsd_url(std::string_view path)
{
  return path.starts_with("gpsd://");
}

NetSource::NetSource(std::string url, NetOptions options) : url_(std::move(url)), options_(options)
{
  gpsd_ = url_.starts_with("gpsd://");
  tcp_ = gpsd_ || url_.starts_with("tcp://");
  std::string rest = url_.substr(gpsd_ ? 7 : 6);
  if (gpsd_ && rest.empty())
  {
    rest = "127.0.0.1:2947";
  }
  else if (gpsd_ && rest.find(':') == std::string::npos)
  {
    rest += ":2947";
  }
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos)
  {
    host_ = tcp_ ? "" : "0.0.0.0";
    port_ = rest;
  }
  else
  {
    host_ = rest.substr(0, colon);
    port_ = rest.substr(colon + 1);
  }
  if (host_.size() > 2 && host_.front() == '[' && host_.back() == ']')
  {
    host_ = host_.substr(1, host_.size() - 2); // [::1]
  }
  const bool digits = !port_.empty() && port_.size() <= 5 && port_.find_first_not_of("0123456789") == std::string::npos;
  if (host_.empty() || !digits || std::stoi(port_) == 0 || std::stoi(port_) > 65535)
  {
    throw UsageError(fmt::format("{}: not a network source (expected tcp://HOST:PORT, udp://[HOST:]PORT or "
                                 "gpsd://[HOST[:PORT]], a port from 1 to 65535)",
      url_));
  }
  if (tcp_)
  {
    std::string why;
    fd_ = connect_tcp(why);
    if (fd_ < 0)
    {
      throw Error(fmt::format("{}: cannot connect: {}", url_, why));
    }
    if (gpsd_)
    {
      note("watching gpsd (its TPV, ATT, SKY and GST reports, and its devices' NMEA for the laser)");
    }
  }
  else
  {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_PASSIVE;
    addrinfo* found = nullptr;
    if (const int e = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &found); e != 0)
    {
      throw Error(fmt::format("{}: cannot resolve {}: {}", url_, host_, ::gai_strerror(e)));
    }
    std::string why = "no address";
    for (addrinfo* a = found; a != nullptr && fd_ < 0; a = a->ai_next)
    {
      const int s = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (s < 0)
      {
        why = std::strerror(errno);
        continue;
      }
      const int yes = 1;
      (void)::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
      if (::bind(s, a->ai_addr, a->ai_addrlen) == 0)
      {
        fd_ = s;
      }
      else
      {
        why = std::strerror(errno);
        ::close(s);
      }
    }
    ::freeaddrinfo(found);
    if (fd_ < 0)
    {
      throw Error(fmt::format("{}: cannot listen: {}", url_, why));
    }
    note("listening for datagrams");
  }
  last_data_ = std::chrono::steady_clock::now();
}

NetSource::~NetSource()
{
  if (fd_ >= 0)
  {
    ::close(fd_);
  }
}

void NetSource::note(const std::string& text) const
{
  std::cerr << "tnav: note: " << url_ << ": " << text << std::endl;
}

int NetSource::connect_tcp(std::string& why) const
{
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int e = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &found); e != 0)
  {
    why = fmt::format("cannot resolve {}: {}", host_, ::gai_strerror(e));
    return -1;
  }
  int fd = -1;
  why = "no address";
  for (addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next)
  {
    const int s = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (s < 0)
    {
      why = std::strerror(errno);
      continue;
    }
    if (::connect(s, a->ai_addr, a->ai_addrlen) == 0)
    {
      fd = s;
      // gpsd: its JSON reports, and its devices' sentences as they come, verbatim, between them
      // (docs/user-guide.md, "gpsd"); the reader (NmeaOptions::gpsd) reads both.
      static constexpr std::string_view kWatch = "?WATCH={\"enable\":true,\"json\":true,\"nmea\":true};\n";
      if (gpsd_ && ::send(s, kWatch.data(), kWatch.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(kWatch.size()))
      {
        why = fmt::format("cannot ask gpsd to watch: {}", std::strerror(errno));
        ::close(s);
        fd = -1;
      }
    }
    else
    {
      why = std::strerror(errno);
      ::close(s);
    }
  }
  ::freeaddrinfo(found);
  return fd;
}

bool NetSource::reconnect()
{
  if (options_.reconnect_s <= 0)
  {
    note("the connection dropped: the stream ends");
    return false;
  }
  note(fmt::format("the connection dropped; connecting again (for up to {:g} s)", options_.reconnect_s));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.reconnect_s);
  std::string why;
  while (true)
  {
    const int s = connect_tcp(why);
    if (s >= 0)
    {
      // The same descriptor number, so that a caller polling it goes on with the new connection.
      ::dup2(s, fd_);
      ::close(s);
      note("connected again");
      last_data_ = std::chrono::steady_clock::now();
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline)
    {
      note(fmt::format("could not connect again within {:g} s ({}): the stream ends", options_.reconnect_s, why));
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

ssize_t NetSource::read(char* data, std::size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  while (true)
  {
    if (end_line_)
    {
      end_line_ = false;
      line_open_ = false;
      data[0] = '\n';
      return 1;
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 200);
    if (ready < 0 && errno != EINTR)
    {
      return 0;
    }
    if (ready <= 0)
    {
      if (options_.idle_s > 0 &&
          std::chrono::steady_clock::now() - last_data_ > std::chrono::duration<double>(options_.idle_s))
      {
        note(fmt::format("no data for {:g} s: the stream ends", options_.idle_s));
        return 0;
      }
      continue;
    }
    const ssize_t n = ::recv(fd_, data, size, 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN))
    {
      continue;
    }
    if (n > 0)
    {
      last_data_ = std::chrono::steady_clock::now();
      const auto kept = static_cast<std::size_t>(n);
      line_open_ = data[kept - 1] != '\n' && data[kept - 1] != '\r';
      return static_cast<ssize_t>(kept);
    }
    if (!tcp_)
    {
      continue; // an empty datagram
    }
    if (!reconnect())
    {
      return 0;
    }
    end_line_ = line_open_;
  }
}

} // namespace tnav::app
