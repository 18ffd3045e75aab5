#include <tnav/ops/cot_send.hpp>

#include <tnav/ops/export.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs12.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

namespace tnav::ops
{

CotUrl parse_cot_url(std::string_view url)
{
  const auto bad = [&](std::string_view why) {
    return UsageError(fmt::format("URL '{}': {} (expected udp://HOST:PORT, tcp://HOST:PORT or tls://HOST:PORT, "
                                  "e.g. {})", url, why, kDefaultCotUrl));
  };
  CotUrl out;
  out.text = std::string(url);
  const std::size_t sep = url.find("://");
  if (sep == std::string_view::npos)
  {
    throw bad("no scheme");
  }
  const std::string_view scheme = url.substr(0, sep);
  if (scheme == "udp")
  {
    out.kind = CotUrl::Kind::udp;
  }
  else if (scheme == "tcp")
  {
    out.kind = CotUrl::Kind::tcp;
  }
  else if (scheme == "tls" || scheme == "ssl")
  {
    out.kind = CotUrl::Kind::tls;
  }
  else
  {
    throw bad(fmt::format("'{}' is not a scheme tnav sends with", scheme));
  }
  std::string_view rest = url.substr(sep + 3);
  if (!rest.empty() && rest.back() == '/')
  {
    rest.remove_suffix(1);
  }
  std::size_t colon = rest.rfind(':');
  if (!rest.empty() && rest.front() == '[')
  {
    const std::size_t close = rest.find(']');
    if (close == std::string_view::npos || close + 1 != colon)
    {
      throw bad("a bracketed IPv6 address needs ]:PORT after it");
    }
    out.host = std::string(rest.substr(1, close - 1));
  }
  else
  {
    if (colon == std::string_view::npos)
    {
      throw bad("no port");
    }
    out.host = std::string(rest.substr(0, colon));
  }
  out.port = std::string(rest.substr(colon + 1));
  if (out.host.empty())
  {
    throw bad("no host");
  }
  if (out.port.empty() || out.port.find_first_not_of("0123456789") != std::string::npos || std::stoul(out.port) == 0 ||
      std::stoul(out.port) > 65535)
  {
    throw bad(fmt::format("port '{}' is not a number in [1, 65535]", out.port));
  }
  return out;
}

namespace
{

std::string ssl_errors()
{
  std::string out;
  while (const unsigned long e = ERR_get_error())
  {
    std::array<char, 256> text{};
    ERR_error_string_n(e, text.data(), text.size());
    out += (out.empty() ? "" : "; ") + std::string(text.data());
  }
  return out.empty() ? std::string("no detail from OpenSSL") : out;
}

struct SslCtxFree
{
  void operator()(SSL_CTX* c) const { SSL_CTX_free(c); }
};

/// The certificate, key and CAs of a PKCS#12 file.
struct Pkcs12
{
  EVP_PKEY* key = nullptr;
  X509* cert = nullptr;
  STACK_OF(X509)* chain = nullptr;
  ~Pkcs12()
  {
    EVP_PKEY_free(key);
    X509_free(cert);
    sk_X509_pop_free(chain, X509_free);
  }
};

bool is_pkcs12(const std::string& file)
{
  const auto ends = [&](std::string_view ext) {
    return file.size() >= ext.size() && file.compare(file.size() - ext.size(), ext.size(), ext) == 0;
  };
  return ends(".p12") || ends(".pfx") || ends(".P12") || ends(".PFX");
}

void read_pkcs12(const std::string& file, const std::string& password, Pkcs12& out)
{
  FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr)
  {
    throw Error(fmt::format("{}: cannot open: {} (expected a PKCS#12 file)", file, std::strerror(errno)));
  }
  PKCS12* p12 = d2i_PKCS12_fp(f, nullptr);
  std::fclose(f);
  if (p12 == nullptr)
  {
    throw Error(fmt::format("{}: not a PKCS#12 file: {} (expected a .p12 as a TAK server issues)", file, ssl_errors()));
  }
  const int ok = PKCS12_parse(p12, password.c_str(), &out.key, &out.cert, &out.chain);
  PKCS12_free(p12);
  if (ok != 1)
  {
    throw Error(fmt::format("{}: cannot read the PKCS#12 file: {} (expected the right --password)", file, ssl_errors()));
  }
}

SSL_CTX* make_context(const TlsOptions& tls)
{
  std::unique_ptr<SSL_CTX, SslCtxFree> ctx(SSL_CTX_new(TLS_client_method()));
  if (!ctx)
  {
    throw Error(fmt::format("TLS: cannot make a context: {}", ssl_errors()));
  }
  SSL_CTX_set_min_proto_version(ctx.get(), TLS1_2_VERSION);
  SSL_CTX_set_verify(ctx.get(), SSL_VERIFY_PEER, nullptr);
  if (!tls.cert.empty())
  {
    if (is_pkcs12(tls.cert))
    {
      Pkcs12 p;
      read_pkcs12(tls.cert, tls.password, p);
      if (p.cert == nullptr || p.key == nullptr || SSL_CTX_use_certificate(ctx.get(), p.cert) != 1 ||
          SSL_CTX_use_PrivateKey(ctx.get(), p.key) != 1)
      {
        throw Error(fmt::format("{}: no usable certificate and key in it: {} (expected a client certificate)", tls.cert,
          ssl_errors()));
      }
    }
    else
    {
      if (SSL_CTX_use_certificate_chain_file(ctx.get(), tls.cert.c_str()) != 1)
      {
        throw Error(fmt::format("{}: not a PEM certificate: {} (expected --cert PEM or .p12)", tls.cert, ssl_errors()));
      }
      const std::string& key = tls.key.empty() ? tls.cert : tls.key;
      if (SSL_CTX_use_PrivateKey_file(ctx.get(), key.c_str(), SSL_FILETYPE_PEM) != 1)
      {
        throw Error(fmt::format("{}: not the certificate's PEM private key: {} (expected --key PEM)", key, ssl_errors()));
      }
    }
    if (SSL_CTX_check_private_key(ctx.get()) != 1)
    {
      throw Error(fmt::format("{}: the key is not the certificate's: {}", tls.cert, ssl_errors()));
    }
  }
  if (tls.ca.empty())
  {
    SSL_CTX_set_default_verify_paths(ctx.get());
  }
  else if (is_pkcs12(tls.ca))
  {
    Pkcs12 p;
    read_pkcs12(tls.ca, tls.password, p);
    X509_STORE* store = SSL_CTX_get_cert_store(ctx.get());
    int added = 0;
    if (p.cert != nullptr)
    {
      added += X509_STORE_add_cert(store, p.cert);
    }
    for (int i = 0; p.chain != nullptr && i < sk_X509_num(p.chain); ++i)
    {
      added += X509_STORE_add_cert(store, sk_X509_value(p.chain, i));
    }
    if (added == 0)
    {
      throw Error(fmt::format("{}: no CA certificate in the truststore (expected a PKCS#12 truststore)", tls.ca));
    }
  }
  else if (SSL_CTX_load_verify_locations(ctx.get(), tls.ca.c_str(), nullptr) != 1)
  {
    throw Error(fmt::format("{}: not a PEM CA certificate: {} (expected --ca PEM or .p12)", tls.ca, ssl_errors()));
  }
  return ctx.release();
}

} // namespace

struct CotSender::Impl
{
  CotUrl url;
  TlsOptions tls;
  std::string interface_address;
  double retry_for = 10;
  int fd = -1;
  SSL_CTX* ctx = nullptr;
  SSL* ssl = nullptr;
  int opened = 0;
  sockaddr_storage peer{};
  socklen_t peer_len = 0;

  ~Impl()
  {
    close();
    SSL_CTX_free(ctx);
  }

  void close()
  {
    if (ssl != nullptr)
    {
      SSL_shutdown(ssl);
      SSL_free(ssl);
      ssl = nullptr;
    }
    if (fd >= 0)
    {
      ::close(fd);
      fd = -1;
    }
  }

  [[nodiscard]] Error failure(std::string_view what) const
  {
    return Error(fmt::format("{}: {} (expected a listener there)", url.text, what));
  }

  addrinfo* resolve(int socktype) const
  {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = socktype;
    addrinfo* res = nullptr;
    if (const int rc = ::getaddrinfo(url.host.c_str(), url.port.c_str(), &hints, &res); rc != 0)
    {
      throw failure(fmt::format("cannot resolve '{}': {}", url.host, gai_strerror(rc)));
    }
    return res;
  }

  void open_udp()
  {
    addrinfo* res = resolve(SOCK_DGRAM);
    fd = ::socket(res->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    std::memcpy(&peer, res->ai_addr, res->ai_addrlen);
    peer_len = res->ai_addrlen;
    const bool multicast = res->ai_family == AF_INET &&
      IN_MULTICAST(ntohl(reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr.s_addr));
    ::freeaddrinfo(res);
    if (fd < 0)
    {
      throw failure(fmt::format("cannot open a socket: {}", std::strerror(errno)));
    }
    if (multicast)
    {
      const unsigned char ttl = 1; // the local network, as ATAK's mesh
      ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
      if (!interface_address.empty())
      {
        in_addr a{};
        if (::inet_pton(AF_INET, interface_address.c_str(), &a) != 1)
        {
          throw UsageError(fmt::format("--interface: '{}' is not an IPv4 address (expected e.g. 192.168.1.10)",
            interface_address));
        }
        if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &a, sizeof a) != 0)
        {
          throw failure(fmt::format("cannot send multicast on {}: {}", interface_address, std::strerror(errno)));
        }
      }
    }
    opened = 1;
  }

  // One attempt to open a stream connection; false (and closed) when it failed.
  bool try_open_stream(std::string& why)
  {
    addrinfo* res = resolve(SOCK_STREAM);
    for (addrinfo* a = res; a != nullptr; a = a->ai_next)
    {
      fd = ::socket(a->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (fd >= 0 && ::connect(fd, a->ai_addr, a->ai_addrlen) == 0)
      {
        break;
      }
      why = fmt::format("cannot connect: {}", std::strerror(errno));
      if (fd >= 0)
      {
        ::close(fd);
        fd = -1;
      }
    }
    ::freeaddrinfo(res);
    if (fd < 0)
    {
      return false;
    }
    if (url.kind == CotUrl::Kind::tls)
    {
      if (ctx == nullptr)
      {
        ctx = make_context(tls);
      }
      ssl = SSL_new(ctx);
      SSL_set_fd(ssl, fd);
      SSL_set_tlsext_host_name(ssl, url.host.c_str());
      X509_VERIFY_PARAM* param = SSL_get0_param(ssl);
      if (X509_VERIFY_PARAM_set1_ip_asc(param, url.host.c_str()) != 1)
      {
        X509_VERIFY_PARAM_set1_host(param, url.host.c_str(), 0);
      }
      if (SSL_connect(ssl) != 1)
      {
        const long verify = SSL_get_verify_result(ssl);
        why = verify != X509_V_OK ? fmt::format("the server's certificate is refused: {}", X509_verify_cert_error_string(verify))
                                  : fmt::format("the TLS handshake failed: {}", ssl_errors());
        close();
        // A certificate refused is not a listener that is down: it will not get better.
        if (verify != X509_V_OK)
        {
          throw failure(why);
        }
        return false;
      }
    }
    if (ssl != nullptr)
    {
      // Under TLS 1.3 a server checks the client's certificate after the client's handshake is done:
      // its refusal (an alert) comes a moment later. Wait that moment, so that a refused
      // certificate fails here instead of the events vanishing.
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 300) > 0 && peer_closed())
      {
        why = fmt::format("the server refused the connection: {}", ssl_errors());
        close();
        throw failure(why);
      }
    }
    ++opened;
    return true;
  }

  // The server closed the connection (or reset it): there is something to read, and it is the end.
  // On TLS what there is to read is a record: the server's close_notify (or data, which a sender
  // has no use for and drops).
  bool peer_closed()
  {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0)
    {
      return false;
    }
    if ((p.revents & (POLLHUP | POLLERR)) != 0)
    {
      return true;
    }
    if (ssl != nullptr)
    {
      // Without blocking: a record that is not data (a TLS 1.3 session ticket) leaves nothing to read.
      const int flags = ::fcntl(fd, F_GETFL);
      ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
      std::array<char, 4096> scratch{};
      const int n = SSL_read(ssl, scratch.data(), static_cast<int>(scratch.size()));
      const int error = n > 0 ? SSL_ERROR_NONE : SSL_get_error(ssl, n);
      ::fcntl(fd, F_SETFL, flags);
      return n <= 0 && error != SSL_ERROR_WANT_READ && error != SSL_ERROR_WANT_WRITE;
    }
    char c = 0;
    const ssize_t n = ::recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
  }

  bool write_all(std::string_view data)
  {
    while (!data.empty())
    {
      ssize_t n = 0;
      if (ssl != nullptr)
      {
        const int w = SSL_write(ssl, data.data(), static_cast<int>(data.size()));
        if (w <= 0)
        {
          return false;
        }
        n = w;
      }
      else
      {
        n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
        {
          continue;
        }
        if (n <= 0)
        {
          return false;
        }
      }
      data.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }

  void send_stream(std::string_view data)
  {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(retry_for);
    auto pause = std::chrono::milliseconds(50);
    std::string why = "the connection was closed";
    for (;;)
    {
      if (fd >= 0 && peer_closed())
      {
        close();
      }
      if (fd >= 0 || try_open_stream(why))
      {
        if (write_all(data))
        {
          return;
        }
        why = fmt::format("the write failed: {}", ssl != nullptr ? ssl_errors() : std::string(std::strerror(errno)));
        close();
      }
      if (std::chrono::steady_clock::now() + pause > deadline)
      {
        throw failure(fmt::format("{}, for {} s of retries", why, retry_for));
      }
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::milliseconds(1000));
    }
  }
};

CotSender::CotSender(CotUrl url, TlsOptions tls, std::string interface_address, double retry_for)
  : impl_(std::make_unique<Impl>())
{
  impl_->url = std::move(url);
  impl_->tls = std::move(tls);
  impl_->interface_address = std::move(interface_address);
  impl_->retry_for = retry_for;
  if (impl_->url.kind == CotUrl::Kind::udp)
  {
    impl_->open_udp();
  }
  else if (impl_->url.kind == CotUrl::Kind::tls)
  {
    // OpenSSL writes with write(2): a server gone would raise SIGPIPE instead of failing the write.
    std::signal(SIGPIPE, SIG_IGN);
    impl_->ctx = make_context(impl_->tls); // a bad certificate file is an error before any connection
  }
}

CotSender::~CotSender() = default;

int CotSender::connections() const noexcept
{
  return impl_->opened;
}

void CotSender::send(std::string_view document)
{
  // Nothing after </event>: stream receivers split there, and a datagram is the event alone.
  while (!document.empty() && (document.back() == '\n' || document.back() == '\r'))
  {
    document.remove_suffix(1);
  }
  if (impl_->url.kind == CotUrl::Kind::udp)
  {
    if (::sendto(impl_->fd, document.data(), document.size(), 0, reinterpret_cast<const sockaddr*>(&impl_->peer),
          impl_->peer_len) != static_cast<ssize_t>(document.size()))
    {
      throw impl_->failure(fmt::format("sending the datagram failed: {}", std::strerror(errno)));
    }
    return;
  }
  impl_->send_stream(document);
}

struct CotFeed::Impl
{
  struct Pending
  {
    std::string uid;
    std::string xml;
  };

  Impl(CotUrl u, TlsOptions tls, std::string interface_address, std::size_t cap, double retry_for)
    : text(u.text), sender(std::move(u), std::move(tls), std::move(interface_address), retry_for), capacity(cap)
  {
  }

  void run()
  {
    std::unique_lock lock(mutex);
    while (!stop)
    {
      wake.wait(lock, [&] { return stop || !queue.empty(); });
      if (stop)
      {
        return;
      }
      // The head is taken out while it is sent, so that a post meanwhile queues a new document
      // for that uid behind it instead of changing what is on the wire.
      Pending head = std::move(queue.front());
      queue.pop_front();
      in_flight = true;
      lock.unlock();
      std::string error;
      try
      {
        sender.send(head.xml);
      }
      catch (const std::exception& e)
      {
        error = e.what();
      }
      lock.lock();
      in_flight = false;
      connections = sender.connections();
      if (error.empty())
      {
        ++sent;
        last_error.clear();
      }
      else
      {
        last_error = error;
        // Back at the head, unless a newer document of that uid is waiting already.
        if (std::ranges::none_of(queue, [&](const Pending& p) { return p.uid == head.uid; }))
        {
          queue.push_front(std::move(head));
        }
        wake.wait_for(lock, std::chrono::seconds(1), [&] { return stop; });
      }
      idle.notify_all();
    }
  }

  std::string text;
  CotSender sender;
  std::size_t capacity;
  mutable std::mutex mutex;
  std::condition_variable wake;
  std::condition_variable idle;
  std::deque<Pending> queue;
  std::map<std::string, std::string, std::less<>> last_posted; // uid -> document (the shell's thread)
  bool in_flight = false;
  bool stop = false;
  int connections = 0;
  std::size_t sent = 0;
  std::size_t dropped = 0;
  std::string last_error;
  std::thread thread;
};

CotFeed::CotFeed(CotUrl url, TlsOptions tls, std::string interface_address, std::size_t capacity, double retry_for)
  : impl_(std::make_unique<Impl>(std::move(url), std::move(tls), std::move(interface_address), std::max<std::size_t>(capacity, 1),
      retry_for))
{
  impl_->thread = std::thread([this] { impl_->run(); });
}

CotFeed::~CotFeed()
{
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  impl_->thread.join();
}

std::size_t CotFeed::post(std::span<const storage::CotEvent> events)
{
  std::size_t queued = 0;
  {
    const std::lock_guard lock(impl_->mutex);
    for (const storage::CotEvent& e : events)
    {
      auto [last, added] = impl_->last_posted.try_emplace(e.uid, e.xml);
      if (!added)
      {
        if (last->second == e.xml)
        {
          continue;
        }
        last->second = e.xml;
      }
      ++queued;
      const auto waiting = std::ranges::find(impl_->queue, e.uid, &Impl::Pending::uid);
      if (waiting != impl_->queue.end())
      {
        waiting->xml = e.xml;
        continue;
      }
      if (impl_->queue.size() >= impl_->capacity)
      {
        impl_->queue.pop_front();
        ++impl_->dropped;
      }
      impl_->queue.push_back({e.uid, e.xml});
    }
  }
  impl_->wake.notify_all();
  return queued;
}

bool CotFeed::flush(double seconds)
{
  std::unique_lock lock(impl_->mutex);
  return impl_->idle.wait_for(lock, std::chrono::duration<double>(seconds),
    [&] { return impl_->queue.empty() && !impl_->in_flight; });
}

CotFeed::Status CotFeed::status() const
{
  const std::lock_guard lock(impl_->mutex);
  return {impl_->sent, impl_->queue.size() + (impl_->in_flight ? 1 : 0), impl_->dropped, impl_->connections,
    impl_->last_error};
}

const std::string& CotFeed::url() const noexcept
{
  return impl_->text;
}

void define_cot_send(CLI::App& cmd, CotSendOptions& o)
{
  cmd.description("Send each named target's Cursor-on-Target event to a team: UDP multicast (ATAK's mesh, the "
                  "default), UDP unicast, TCP (a TAK server's streaming input) or TLS with a client certificate");
  cmd.add_option("FILE", o.file, "The project file (*.gpkg)")->required()->type_name("FILE.gpkg");
  cmd.add_option("URL", o.url, fmt::format("udp://HOST:PORT, tcp://HOST:PORT or tls://HOST:PORT (default {})", kDefaultCotUrl))
    ->type_name("URL");
  cmd.add_option("--session", o.session, "Only this session's targets")->type_name("S");
  cmd.add_option("--cert", o.tls.cert, "tls: the client certificate, PEM (with --key) or PKCS#12 (.p12, with --password)")
    ->type_name("PEM|P12");
  cmd.add_option("--key", o.tls.key, "tls: the client certificate's private key (PEM; default: in --cert)")->type_name("PEM");
  cmd.add_option("--ca", o.tls.ca, "tls: the CA of the server's certificate, PEM or a PKCS#12 truststore (default: the system's)")
    ->type_name("PEM|P12");
  cmd.add_option("--password", o.tls.password, "tls: the password of the PKCS#12 files")->type_name("P");
  cmd.add_option("--interface", o.interface_address, "udp multicast: the IPv4 address of the interface to send on")
    ->type_name("ADDR");
  cmd.add_option("--interval", o.interval, "Seconds between two events (default 0)")->type_name("S")
    ->check(CLI::Range(0.0, 3600.0));
  cmd.add_option("--retry-for", o.retry_for, "tcp, tls: seconds to keep reconnecting to a server that is down or "
    "closed the connection (default 10)")->type_name("S")->check(CLI::Range(0.0, 86400.0));
}

void run_cot_send(const storage::Project& project, const CotSendOptions& o)
{
  const CotUrl url = parse_cot_url(o.url);
  const std::vector<storage::CotEvent> events =
    project_cot_events(project, o.session.empty() ? std::nullopt : std::optional(o.session));
  CotSender sender(url, o.tls, o.interface_address, o.retry_for);
  for (std::size_t i = 0; i < events.size(); ++i)
  {
    if (i > 0 && o.interval > 0)
    {
      std::this_thread::sleep_for(std::chrono::duration<double>(o.interval));
    }
    sender.send(events[i].xml);
  }
  std::cout << fmt::format("sent {} event{} to {}{}\n", events.size(), events.size() == 1 ? "" : "s", url.text,
    sender.connections() > 1 ? fmt::format(" ({} connections)", sender.connections()) : std::string());
}

} // namespace tnav::ops
