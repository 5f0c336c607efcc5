#include "lunar/live/live_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <random>
#include <stdexcept>
#include <thread>

namespace lunar::live {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

/// Queued posts from publish() not yet run on the server's thread, beyond which publish() drops.
constexpr std::uint64_t kMaxPendingPosts = 100'000;

/// Connections at once (HTTP and WebSocket) per allowed client, beyond which a new one is closed.
constexpr std::uint64_t kMaxConnectionsPerClient = 4;

/// Whether a Host header names this server (127.0.0.1, localhost or [::1] with its port): a
/// page on another name reaching 127.0.0.1 by DNS rebinding is refused.
bool host_is_ours(std::string_view host, std::uint16_t port) {
  const std::string p = ":" + std::to_string(port);
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
    if (host == std::string(name) + p) {
      return true;
    }
  }
  return false;
}

/// Whether a WebSocket handshake's Origin may connect: none (a program, not a page), this
/// server's own pages, or Foxglove's web app.
bool origin_allowed(std::string_view origin, std::uint16_t port) {
  if (origin.empty()) {
    return true;
  }
  const std::string p = ":" + std::to_string(port);
  return origin == "http://127.0.0.1" + p || origin == "http://localhost" + p || origin == "http://[::1]" + p ||
         origin == "https://app.foxglove.dev";
}

const char* mime_type(const std::filesystem::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

/// The file a request target names under the static folder, or "" when it names none: no "..",
/// no "//" (root / "/etc/passwd" would be /etc/passwd), no backslash, no NUL, and what is left
/// must still lie under the folder once both are made canonical.
std::filesystem::path static_file(const std::filesystem::path& root, std::string_view target) {
  if (root.empty()) {
    return {};
  }
  const std::size_t q = target.find_first_of("?#");
  std::string_view path = target.substr(0, q);
  if (path.empty() || path.front() != '/' || path.find("..") != std::string_view::npos ||
      path.find("//") != std::string_view::npos || path.find('\\') != std::string_view::npos ||
      path.find('\0') != std::string_view::npos) {
    return {};
  }
  std::string rel(path.substr(1));
  if (rel.empty() || rel.back() == '/') {
    rel += "index.html";
  }
  if (std::filesystem::path(rel).has_root_path()) {
    return {};
  }
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::weakly_canonical(root, ec);
  const std::filesystem::path file = std::filesystem::weakly_canonical(root / rel, ec);
  if (ec) {
    return {};
  }
  const auto [b, f] = std::mismatch(base.begin(), base.end(), file.begin(), file.end());
  return b == base.end() ? file : std::filesystem::path();
}

}  // namespace

class WsSession;

struct LiveServer::Impl {
  Impl(LiveServerOptions o, std::vector<LiveChannel> c, PublicationHandler h)
      : opts(std::move(o)), channels(std::move(c)), on_publication(std::move(h)), acceptor(ioc) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  LiveServerOptions opts;
  const std::vector<LiveChannel> channels;
  PublicationHandler on_publication;
  std::string server_info;
  std::string advertise;
  std::uint16_t port = 0;

  // The server's thread only.
  std::vector<std::weak_ptr<WsSession>> sessions;
  std::uint64_t time_ns = 0;
  bool stopping = false;

  std::atomic<std::uint64_t> pending{0};
  std::atomic<std::uint64_t> connections{0};  ///< HTTP and WebSocket connections open
  std::atomic<std::uint64_t> websockets{0};   ///< WebSocket sessions, handshake done or not
  bool stopped = false;
  std::atomic<std::uint64_t> clients_connected{0};
  std::atomic<std::uint64_t> clients_now{0};
  std::atomic<std::uint64_t> messages_sent{0};
  std::atomic<std::uint64_t> messages_dropped{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> client_errors{0};

  // Last, so they go first: the handlers the io_context destroys still find the counters above.
  asio::io_context ioc;
  tcp::acceptor acceptor;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::thread thread;

  void accept();
  template <class F>
  void for_each_session(F&& f);
};

/// One WebSocket client. Lives on the server's thread; kept alive by its pending operations.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, LiveServer::Impl& srv)
      : ws_(std::move(socket)), srv_(srv), proto_(&srv.channels, srv.opts.client_publish) {
    ++srv_.connections;
    ++srv_.websockets;
  }

  ~WsSession() {
    if (registered_) {
      --srv_.clients_now;
    }
    --srv_.websockets;
    --srv_.connections;
  }

  void start(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "lunar-monitor");
    }));
    ws_.read_message_max(kMaxClientMessageBytes + 4096);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  /// One sample of a channel, if this client subscribed to it and has room for it.
  void send_message(std::uint32_t channel_id, std::uint64_t log_time_ns,
                    const std::shared_ptr<const std::string>& body) {
    const std::optional<std::uint32_t> sub = proto_.subscription_for(channel_id);
    if (!sub || closing_) {
      return;
    }
    const std::size_t n = kMessageDataHeaderBytes + body->size();
    if (queued_bytes_ + n > srv_.opts.client_queue_bytes) {
      ++dropped_;
      ++srv_.messages_dropped;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_warning_ > 5s) {
        last_warning_ = now;
        send_text(status_json(StatusLevel::kWarning,
                              "this client is thinned: " + std::to_string(dropped_) +
                                  " messages dropped so far (its queue of " +
                                  std::to_string(srv_.opts.client_queue_bytes) + " bytes is full)",
                              "thinned"));
      }
      return;
    }
    const auto h = message_data_header(*sub, log_time_ns);
    enqueue(Frame{false, true, std::string(h.begin(), h.end()), body});
  }

  void send_time(std::uint64_t t_ns) {
    if (queued_bytes_ + 9 > srv_.opts.client_queue_bytes) {
      return;  // a later time frame supersedes it
    }
    const auto f = time_frame(t_ns);
    enqueue(Frame{false, false, std::string(f.begin(), f.end()), nullptr});
  }

  void send_text(std::string text) { enqueue(Frame{true, false, std::move(text), nullptr}); }

  /// Sends what is queued, then the close (the server's 1 s deadline bounds a client that
  /// does not read).
  void close() {
    closing_ = true;
    if (!writing_) {
      do_close();
    }
  }

 private:
  struct Frame {
    bool text;
    bool data;  ///< a Message Data frame (counted as sent)
    std::string head;
    std::shared_ptr<const std::string> body;
    std::size_t size() const { return head.size() + (body ? body->size() : 0); }
  };

  void on_accept(beast::error_code ec) {
    if (ec || srv_.stopping) {
      return;
    }
    registered_ = true;
    ++srv_.clients_now;
    ++srv_.clients_connected;
    srv_.sessions.push_back(weak_from_this());
    send_text(srv_.server_info);
    send_text(srv_.advertise);
    if (srv_.time_ns != 0) {
      send_time(srv_.time_ns);
    }
    read();
  }

  void read() {
    ws_.async_read(rbuf_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      closing_ = true;  // closed by the client, or broken: nothing more is written
      return;
    }
    const auto bytes = rbuf_.cdata();
    std::vector<std::string> replies;
    if (ws_.got_text()) {
      replies = proto_.on_text(std::string_view(static_cast<const char*>(bytes.data()), bytes.size()));
      srv_.client_errors += replies.size();
    } else {
      std::optional<ClientPublication> pub;
      replies = proto_.on_binary(static_cast<const std::uint8_t*>(bytes.data()), bytes.size(), pub);
      srv_.client_errors += replies.size();
      if (pub) {
        PublicationVerdict v;
        if (srv_.on_publication) {
          v = srv_.on_publication(*pub);
        } else {
          v.message = "this server takes no publications";
        }
        if (!v.accepted) {
          ++srv_.client_errors;
        }
        replies.push_back(status_json(v.accepted ? StatusLevel::kInfo : StatusLevel::kError,
                                      (v.accepted ? "accepted: " : "refused: ") + v.message, "command"));
      }
    }
    rbuf_.consume(rbuf_.size());
    for (auto& r : replies) {
      send_text(std::move(r));
    }
    // A client that sends without reading our replies is not read again until its queue has
    // room: the queue stays bounded whatever it sends.
    if (queued_bytes_ > srv_.opts.client_queue_bytes) {
      read_paused_ = true;
      return;
    }
    read();
  }

  void enqueue(Frame f) {
    if (closing_) {
      return;
    }
    queued_bytes_ += f.size();
    queue_.push_back(std::move(f));
    if (!writing_) {
      write_next();
    }
  }

  void write_next() {
    if (queue_.empty()) {
      writing_ = false;
      if (closing_) {
        do_close();
      }
      return;
    }
    writing_ = true;
    const Frame& f = queue_.front();
    ws_.text(f.text);
    const std::array<asio::const_buffer, 2> buffers{asio::buffer(f.head),
                                                    f.body ? asio::buffer(*f.body) : asio::const_buffer()};
    ws_.async_write(buffers,
                    [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_write(ec, n); });
  }

  void on_write(beast::error_code ec, std::size_t n) {
    const Frame& f = queue_.front();
    queued_bytes_ -= f.size();
    if (f.data && !ec) {
      ++srv_.messages_sent;
    }
    srv_.bytes_sent += n;
    queue_.pop_front();
    if (ec) {
      closing_ = true;
      writing_ = false;
      queue_.clear();
      queued_bytes_ = 0;
      return;
    }
    if (read_paused_ && !closing_ && queued_bytes_ <= srv_.opts.client_queue_bytes / 2) {
      read_paused_ = false;
      read();
    }
    write_next();
  }

  void do_close() {
    if (close_sent_) {
      return;
    }
    close_sent_ = true;
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
  }

  websocket::stream<beast::tcp_stream> ws_;
  LiveServer::Impl& srv_;
  ClientSession proto_;
  beast::flat_buffer rbuf_;
  std::deque<Frame> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool close_sent_ = false;
  bool registered_ = false;
  bool read_paused_ = false;
  std::uint64_t dropped_ = 0;
  std::chrono::steady_clock::time_point last_warning_{};
};

/// One HTTP connection: static files, or the upgrade to a WebSocket session.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, LiveServer::Impl& srv) : stream_(std::move(socket)), srv_(srv) { ++srv_.connections; }
  ~HttpSession() { --srv_.connections; }
  HttpSession(const HttpSession&) = delete;
  HttpSession& operator=(const HttpSession&) = delete;

  void start() { read(); }

 private:
  void read() {
    req_ = {};
    stream_.expires_after(30s);
    http::async_read(stream_, buf_, req_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    ++srv_.http_requests;
    if (!host_is_ours(req_[http::field::host], srv_.port)) {
      return send_error(http::status::forbidden, "Host must be 127.0.0.1:" + std::to_string(srv_.port) + "\n");
    }
    if (websocket::is_upgrade(req_)) {
      if (!origin_allowed(req_[http::field::origin], srv_.port)) {
        return send_error(http::status::forbidden, "a page of another origin may not open the stream\n");
      }
      if (!http::token_list{req_[http::field::sec_websocket_protocol]}.exists(kSubprotocol)) {
        return send_error(http::status::bad_request,
                          std::string("the WebSocket stream speaks only the subprotocol ") + kSubprotocol + "\n");
      }
      if (srv_.websockets.load() >= srv_.opts.max_clients) {
        return send_error(http::status::service_unavailable,
                          "more than " + std::to_string(srv_.opts.max_clients) + " clients at once\n");
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), srv_)->start(std::move(req_));
      return;
    }
    if (req_.method() != http::verb::get && req_.method() != http::verb::head) {
      return send_error(http::status::method_not_allowed, "only GET and HEAD\n");
    }
    const std::filesystem::path file = static_file(srv_.opts.static_dir, req_.target());
    beast::error_code fec;
    http::file_body::value_type body;
    if (!file.empty()) {
      body.open(file.c_str(), beast::file_mode::scan, fec);
    }
    if (file.empty() || fec) {
      return send_error(http::status::not_found, "not found\n");
    }
    http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                        std::make_tuple(http::status::ok, req_.version())};
    res.set(http::field::server, "lunar-monitor");
    res.set(http::field::content_type, mime_type(file));
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.keep_alive(req_.keep_alive());
    res.prepare_payload();
    if (req_.method() == http::verb::head) {
      http::response<http::empty_body> head{http::status::ok, req_.version()};
      head.base() = res.base();
      return send(std::move(head));
    }
    send(std::move(res));
  }

  void send_error(http::status status, std::string text) {
    http::response<http::string_body> res{status, req_.version()};
    res.set(http::field::server, "lunar-monitor");
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.keep_alive(false);
    res.body() = std::move(text);
    res.prepare_payload();
    send(std::move(res));
  }

  template <class Body>
  void send(http::response<Body>&& res) {
    auto sp = std::make_shared<http::response<Body>>(std::move(res));
    const bool close = sp->need_eof();
    http::async_write(stream_, *sp, [self = shared_from_this(), sp, close](beast::error_code ec, std::size_t) {
      if (ec || close) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }

  beast::tcp_stream stream_;
  LiveServer::Impl& srv_;
  beast::flat_buffer buf_;
  http::request<http::string_body> req_;
};

void LiveServer::Impl::accept() {
  acceptor.async_accept(ioc, [this](beast::error_code ec, tcp::socket socket) {
    if (stopping) {
      return;
    }
    if (ec) {
      // Out of file descriptors, say: try again in 100 ms instead of spinning on the error.
      auto retry = std::make_shared<asio::steady_timer>(ioc, 100ms);
      retry->async_wait([this, retry](beast::error_code) { accept(); });
      return;
    }
    if (connections.load() >= opts.max_clients * kMaxConnectionsPerClient) {
      beast::error_code ignored;
      socket.close(ignored);  // too many connections at once: this one is closed unread
    } else {
      std::make_shared<HttpSession>(std::move(socket), *this)->start();
    }
    accept();
  });
}

template <class F>
void LiveServer::Impl::for_each_session(F&& f) {
  std::size_t live = 0;
  for (auto& w : sessions) {
    if (auto s = w.lock()) {
      f(*s);
      sessions[live++] = w;
    }
  }
  sessions.resize(live);
}

LiveServer::LiveServer(LiveServerOptions options, std::vector<LiveChannel> channels, PublicationHandler on_publication)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(channels), std::move(on_publication))) {
  Impl& s = *impl_;
  beast::error_code ec;
  const asio::ip::address addr = asio::ip::make_address(s.opts.address, ec);
  if (ec) {
    throw std::invalid_argument("live: address '" + s.opts.address + "' is not an IP address");
  }
  if (!addr.is_loopback()) {
    throw std::invalid_argument("live: address '" + s.opts.address +
                                "' is not a loopback address (127.0.0.0/8 or ::1): the stream stays on this host");
  }
  const auto listen_on = [&](std::uint16_t port) {
    beast::error_code e;
    const tcp::endpoint ep(addr, port);
    if (s.acceptor.is_open()) {
      s.acceptor.close(e);
    }
    s.acceptor.open(ep.protocol(), e);
    if (!e) s.acceptor.set_option(asio::socket_base::reuse_address(true), e);
    if (!e) s.acceptor.bind(ep, e);
    if (!e) s.acceptor.listen(asio::socket_base::max_listen_connections, e);
    return e;
  };
  ec = listen_on(s.opts.port);
  if (ec == asio::error::address_in_use && s.opts.port != 0 && s.opts.fallback_to_free_port) {
    spdlog::warn("live: {}:{} is in use; taking a free port instead", s.opts.address, s.opts.port);
    ec = listen_on(0);
  }
  if (ec) {
    throw std::runtime_error("live: cannot listen on " + s.opts.address + ":" + std::to_string(s.opts.port) + ": " +
                             ec.message());
  }
  s.port = s.acceptor.local_endpoint().port();

  std::random_device rd;
  std::vector<std::string> caps = {"time"};
  if (s.opts.client_publish) {
    caps.emplace_back("clientPublish");
  }
  s.server_info = server_info_json(
      s.opts.name, caps, s.opts.client_publish ? std::vector<std::string>{"json"} : std::vector<std::string>{},
      s.opts.metadata, std::to_string(rd()));
  s.advertise = advertise_json(s.channels);
  s.work.emplace(s.ioc.get_executor());
  s.accept();
  s.thread = std::thread([&s] {
    for (;;) {
      try {
        s.ioc.run();
        return;
      } catch (const std::exception& e) {
        spdlog::error("live: {}", e.what());  // one client's handler failed; the server goes on
      }
    }
  });
}

LiveServer::~LiveServer() {
  stop();
}

void LiveServer::stop() {
  Impl& s = *impl_;
  if (s.stopped) {
    return;
  }
  s.stopped = true;
  // Close every client (after the frame it is being sent), give them a second to go, then stop.
  asio::post(s.ioc, [&s] {
    s.stopping = true;
    beast::error_code ignored;
    s.acceptor.close(ignored);
    s.for_each_session([](WsSession& w) { w.close(); });
  });
  s.work.reset();
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  while (s.clients_now.load() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  s.ioc.stop();
  s.thread.join();
}

std::uint16_t LiveServer::port() const {
  return impl_->port;
}

std::string LiveServer::url() const {
  return "ws://" + impl_->opts.address + ":" + std::to_string(impl_->port) + "/";
}

void LiveServer::publish(std::uint32_t channel_id, std::uint64_t log_time_ns, const std::uint8_t* data,
                         std::size_t size) {
  Impl& s = *impl_;
  if (s.clients_now.load(std::memory_order_relaxed) == 0 || s.stopped) {
    return;
  }
  if (s.pending.load(std::memory_order_relaxed) > kMaxPendingPosts) {
    ++s.messages_dropped;
    return;
  }
  auto body = std::make_shared<const std::string>(reinterpret_cast<const char*>(data), size);
  ++s.pending;
  asio::post(s.ioc, [&s, channel_id, log_time_ns, body = std::move(body)] {
    --s.pending;
    s.for_each_session([&](WsSession& w) { w.send_message(channel_id, log_time_ns, body); });
  });
}

void LiveServer::set_time(std::uint64_t sim_time_ns) {
  Impl& s = *impl_;
  asio::post(s.ioc, [&s, sim_time_ns] {
    if (sim_time_ns == s.time_ns) {
      return;
    }
    s.time_ns = sim_time_ns;
    s.for_each_session([&](WsSession& w) { w.send_time(sim_time_ns); });
  });
}

void LiveServer::broadcast_status(StatusLevel level, const std::string& message) {
  Impl& s = *impl_;
  asio::post(s.ioc, [&s, text = status_json(level, message)] {
    s.for_each_session([&](WsSession& w) { w.send_text(text); });
  });
}

LiveStats LiveServer::stats() const {
  const Impl& s = *impl_;
  LiveStats st;
  st.clients_connected = s.clients_connected.load();
  st.clients_now = s.clients_now.load();
  st.messages_sent = s.messages_sent.load();
  st.messages_dropped = s.messages_dropped.load();
  st.bytes_sent = s.bytes_sent.load();
  st.http_requests = s.http_requests.load();
  st.client_errors = s.client_errors.load();
  return st;
}

}  // namespace lunar::live
