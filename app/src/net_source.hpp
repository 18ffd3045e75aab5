#pragma once
/// @file
/// A device stream over the network, as GNSS receivers and INS units serve it: `tcp://HOST:PORT`
/// (tnav connects to the device's NMEA server, and connects again when the connection drops) or
/// `udp://[HOST:]PORT` (tnav binds the port, default all addresses, and reads the datagrams sent
/// to it), or `gpsd://[HOST[:PORT]]` (default 127.0.0.1:2947: tnav connects to gpsd and asks it
/// with `?WATCH` for its JSON reports and its devices' raw NMEA, one line each, interleaved; the
/// reader takes the fixes and attitude from the reports and the laser's shots from the sentences:
/// NmeaOptions::gpsd). Linux sockets; used through DeviceInput.

#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>
#include <sys/types.h>

namespace tnav::app
{

struct NetOptions
{
  /// Seconds to keep trying to connect again after a TCP connection drops; 0: end at the drop.
  double reconnect_s = 10;
  /// Seconds without a byte after which the stream ends; 0: never.
  double idle_s = 0;
};

/// `tcp://...`, `udp://...` or `gpsd://...`.
[[nodiscard]] bool is_net_url(std::string_view path);
/// `gpsd://...`: a stream of gpsd's JSON reports and raw NMEA (read with NmeaOptions::gpsd).
[[nodiscard]] bool is_gpsd_url(std::string_view path);

class NetSource
{
public:
  /// Connects (TCP, gpsd) or binds (UDP); a tnav::Error naming the URL and the reason, or a
  /// UsageError for a URL that is not `tcp://HOST:PORT`, `udp://[HOST:]PORT` or
  /// `gpsd://[HOST[:PORT]]`.
  NetSource(std::string url, NetOptions options);
  ~NetSource();
  NetSource(const NetSource&) = delete;
  NetSource& operator=(const NetSource&) = delete;

  /// The socket (the same descriptor across reconnections).
  [[nodiscard]] int fd() const noexcept { return fd_; }

  /// Up to `size` bytes, waiting until some come; 0 at the end of the stream. A TCP connection
  /// that drops is connected again (a note on stderr each way); a line it cut is ended there, so
  /// it is not glued to the first line of the new connection.
  ssize_t read(char* data, std::size_t size);

private:
  int connect_tcp(std::string& why) const;
  bool reconnect();
  void note(const std::string& text) const;

  std::string url_;
  NetOptions options_;
  bool tcp_ = true;
  bool gpsd_ = false;
  std::string host_;
  std::string port_;
  int fd_ = -1;
  bool line_open_ = false;  ///< the last byte given was not an end of line
  bool end_line_ = false;   ///< give an end of line first (after a reconnection cut one)
  std::chrono::steady_clock::time_point last_data_;
};

} // namespace tnav::app
