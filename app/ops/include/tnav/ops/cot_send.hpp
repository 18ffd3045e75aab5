#pragma once
/// @file
/// Sending Cursor-on-Target events to a team: UDP (multicast, as ATAK's mesh, or unicast), TCP
/// (streaming XML to a TAK server) and TLS with a client certificate. The one sender of
/// `tnav cot-send`; the events are ops `project_cot_events` (export.hpp), the same documents
/// `export --format cot` writes.

#include <tnav/storage/export.hpp>
#include <tnav/storage/project.hpp>

#include <CLI/CLI.hpp>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace tnav::ops
{

/// ATAK's situational-awareness multicast group and port.
inline constexpr std::string_view kDefaultCotUrl = "udp://239.2.3.1:6969";

/// Where events go: `udp://HOST:PORT` (multicast when HOST is a multicast address), `tcp://HOST:PORT`
/// or `tls://HOST:PORT`.
struct CotUrl
{
  enum class Kind
  {
    udp,
    tcp,
    tls,
  };
  Kind kind = Kind::udp;
  std::string host;
  std::string port;
  std::string text; ///< as given
};

/// Parses a URL; throws UsageError naming the URL and the forms expected.
[[nodiscard]] CotUrl parse_cot_url(std::string_view url);

/// The client side of TLS: a client certificate as PEM (`cert` and `key`, or one file holding
/// both) or PKCS#12 (`cert` ending in .p12 or .pfx, with `password`), and the CA that signed the
/// server's certificate (PEM, or a PKCS#12 truststore with `password`). Without `ca`, the
/// system's CAs.
struct TlsOptions
{
  std::string cert;
  std::string key;
  std::string ca;
  std::string password;
};

/// A connection that sends one event document at a time. TCP and TLS: each document is written
/// whole, without the newline after `</event>` (receivers split the stream there); a connection the
/// server closed is noticed before a write and opened again, retried with a growing pause for up to
/// `retry_for` seconds, and the event that failed is written again on the new one. UDP: one
/// datagram per document.
class CotSender
{
public:
  CotSender(CotUrl url, TlsOptions tls, std::string interface_address = {}, double retry_for = 10.0);
  ~CotSender();
  CotSender(const CotSender&) = delete;
  CotSender& operator=(const CotSender&) = delete;

  /// Sends one document (storage CotEvent::xml). Throws tnav::Error naming the URL and why when
  /// the send does not succeed within `retry_for`.
  void send(std::string_view document);
  /// How many connections were opened (TCP and TLS; 1 without a reconnect).
  [[nodiscard]] int connections() const noexcept;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A CotSender on a thread of its own, behind a bounded queue: the survey shell's `--cot`, which
/// sends each stored or updated target as it happens. `post` never blocks and never does network
/// work: it queues the events whose document differs from the one last queued for their uid (an
/// unchanged target is not sent again), replacing the document of a uid that is still waiting (the
/// target's latest state, in its place in the queue); a full queue drops its oldest event and
/// counts it. The thread sends in queue order; an event it cannot send (a server down beyond the
/// sender's `retry_for`) stays at the head and is tried again a second later, so a listener that
/// restarts gets every target once and in order.
class CotFeed
{
public:
  struct Status
  {
    std::size_t sent = 0;
    std::size_t waiting = 0; ///< queued, or being sent
    std::size_t dropped = 0; ///< dropped from a full queue
    int connections = 0;
    std::string last_error; ///< the latest failure to send, empty once a send succeeds again
  };

  /// Opens the sender on the calling thread (a bad URL or certificate file is an error at once).
  CotFeed(CotUrl url, TlsOptions tls, std::string interface_address = {}, std::size_t capacity = 4096,
    double retry_for = 2.0);
  /// Stops the thread; what is still waiting is not sent (call `flush` first).
  ~CotFeed();
  CotFeed(const CotFeed&) = delete;
  CotFeed& operator=(const CotFeed&) = delete;

  /// Queues the events that changed since they were last queued; returns how many.
  std::size_t post(std::span<const storage::CotEvent> events);
  /// Waits until nothing is waiting or `seconds` have passed; true when nothing is waiting.
  bool flush(double seconds);
  [[nodiscard]] Status status() const;
  [[nodiscard]] const std::string& url() const noexcept;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The options of `cot-send`, as typed.
struct CotSendOptions
{
  std::string file;
  std::string url = std::string(kDefaultCotUrl);
  std::string session;
  TlsOptions tls;
  std::string interface_address; ///< --interface: the IPv4 address of the interface to send multicast on
  double interval = 0;           ///< --interval: seconds between two events
  double retry_for = 10;         ///< --retry-for: seconds to keep reconnecting
};

void define_cot_send(CLI::App& cmd, CotSendOptions& options);
/// Sends every named target's event of the project (or of one session), in the targets' order, and
/// prints "sent N events to URL".
void run_cot_send(const storage::Project& project, const CotSendOptions& options);

} // namespace tnav::ops
