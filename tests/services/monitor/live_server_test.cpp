// The live server over real loopback sockets, with a Boost.Beast client: the handshake and its
// subprotocol, what a subscriber receives, a slow client thinned while a fast one gets every
// message, operator commands accepted or refused with the reason, static files over HTTP.
#include "lunar/live/live_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

namespace lunar::live {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

std::vector<LiveChannel> channels() {
  return {{1, "TruthState", "cdr", "lunar::msg::TruthState", "module lunar { struct TruthState {}; };", "omgidl"},
          {2, "SimClock", "cdr", "lunar::msg::SimClock", "module lunar { struct SimClock {}; };", "omgidl"}};
}

LiveServerOptions free_port() {
  LiveServerOptions o;
  o.port = 0;
  return o;
}

/// A synchronous WebSocket client of the server.
struct Client {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};

  explicit Client(std::uint16_t port, const char* subprotocol = kSubprotocol, const char* origin = nullptr) {
    tcp::resolver resolver(ioc);
    asio::connect(ws.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws.set_option(websocket::stream_base::decorator([subprotocol, origin](websocket::request_type& req) {
      if (subprotocol != nullptr) {
        req.set(http::field::sec_websocket_protocol, subprotocol);
      }
      if (origin != nullptr) {
        req.set(http::field::origin, origin);
      }
    }));
    websocket::response_type res;
    ws.handshake(res, "127.0.0.1:" + std::to_string(port), "/");
    EXPECT_EQ(res[http::field::sec_websocket_protocol], kSubprotocol);
  }
  /// The next message: text as JSON, binary as bytes.
  std::pair<bool, std::string> next() {
    beast::flat_buffer b;
    ws.read(b);
    return {ws.got_text(), beast::buffers_to_string(b.data())};
  }
  json next_json() {
    auto [text, s] = next();
    EXPECT_TRUE(text) << "a binary message where a text one was due";
    return json::parse(s);
  }
  void send(const json& j) {
    ws.text(true);
    ws.write(asio::buffer(j.dump()));
  }
  void send_binary(const std::string& bytes) {
    ws.binary(true);
    ws.write(asio::buffer(bytes));
  }
};

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}
std::uint64_t u64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

/// Publishes until pred() or 10 s (a subscription reaches the server after the client sent it).
template <class P>
bool eventually(P pred) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(LiveServerTest, AClientGetsServerInfoTheChannelsAndWhatItSubscribedTo) {
  LiveServer server(free_port(), channels(), {});
  Client c(server.port());
  const json info = c.next_json();
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json({"time", "clientPublish"}));
  const json adv = c.next_json();
  ASSERT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2U);
  EXPECT_EQ(adv["channels"][1]["topic"], "SimClock");
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 5}, {"channelId", 2}}}}});
  // Channel 1 is not subscribed: none of its messages may arrive. The subscription is in once a
  // status for a bad one sent after it comes back (messages of one connection keep their order).
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 6}, {"channelId", 99}}}}});
  EXPECT_EQ(c.next_json()["level"], 2);
  const std::string payload = std::string("\x00\x01\x00\x00", 4) + "clock";
  for (std::uint64_t i = 0; i < 100; ++i) {
    server.publish(1, i, reinterpret_cast<const std::uint8_t*>("truth"), 5);
    server.publish(2, 1000 + i, reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size());
  }
  server.set_time(2'000'000'000);
  for (std::uint64_t i = 0; i < 100; ++i) {
    auto [text, m] = c.next();
    ASSERT_FALSE(text);
    ASSERT_EQ(m.size(), 13 + payload.size());
    EXPECT_EQ(m[0], 0x01);
    EXPECT_EQ(u32(m, 1), 5U);
    EXPECT_EQ(u64(m, 5), 1000 + i);
    EXPECT_EQ(m.substr(13), payload);
  }
  auto [text, t] = c.next();
  ASSERT_FALSE(text);
  ASSERT_EQ(t.size(), 9U);
  EXPECT_EQ(t[0], 0x02);
  EXPECT_EQ(u64(t, 1), 2'000'000'000U);
  EXPECT_TRUE(eventually([&] { return server.stats().messages_sent == 100; }));
  EXPECT_EQ(server.stats().messages_dropped, 0U);
}

TEST(LiveServerTest, AHandshakeWithoutTheSubprotocolIsRefused) {
  LiveServer server(free_port(), channels(), {});
  EXPECT_THROW(Client(server.port(), nullptr), boost::system::system_error);
  EXPECT_THROW(Client(server.port(), "foxglove.websocket.v2"), boost::system::system_error);
  Client ok(server.port(), "other, foxglove.websocket.v1");  // one of several offered
  EXPECT_EQ(ok.next_json()["op"], "serverInfo");
  // A page of another origin may not open the stream; the server's own pages may.
  EXPECT_THROW(Client(server.port(), kSubprotocol, "http://evil.example"), boost::system::system_error);
  const std::string own = "http://127.0.0.1:" + std::to_string(server.port());
  Client page(server.port(), kSubprotocol, own.c_str());
  EXPECT_EQ(page.next_json()["op"], "serverInfo");
}

TEST(LiveServerTest, ASlowClientIsThinnedWhileAFastOneGetsEveryMessage) {
  LiveServerOptions o = free_port();
  o.client_queue_bytes = 256 * 1024;
  LiveServer server(o, channels(), {});
  const json sub = {{"op", "subscribe"}, {"subscriptions", {{{"id", 0}, {"channelId", 1}}}}};
  // Subscribed once the status of a bad subscription sent after it is back.
  const json bad = {{"op", "subscribe"}, {"subscriptions", {{{"id", 9}, {"channelId", 99}}}}};
  const auto subscribe = [&](Client& c) {
    c.next_json();
    c.next_json();
    c.send(sub);
    c.send(bad);
    EXPECT_EQ(c.next_json()["level"], 2);
  };
  Client slow(server.port());  // subscribes, then never reads
  subscribe(slow);
  Client fast(server.port());
  subscribe(fast);
  ASSERT_TRUE(eventually([&] { return server.stats().clients_now == 2; }));
  std::atomic<std::uint64_t> received{0};
  std::thread reader([&] {
    for (;;) {
      auto [text, m] = fast.next();
      if (!text && m.size() > 13 && m[13] == 'E') return;  // the end marker
      if (!text) ++received;
    }
  });
  const std::string big(64 * 1024, 'x');
  constexpr std::uint64_t kMessages = 2000;  // 128 MiB for each subscriber
  for (std::uint64_t i = 0; i < kMessages; ++i) {
    server.publish(1, i, reinterpret_cast<const std::uint8_t*>(big.data()), big.size());
    // The fast client keeps up (at most one message behind: two in its queue at most); the slow one's
    // socket buffers fill and then its queue.
    ASSERT_TRUE(eventually([&] { return received.load() >= i; }))
        << "message " << i << ": received " << received.load() << ", dropped " << server.stats().messages_dropped;
  }
  server.publish(1, kMessages, reinterpret_cast<const std::uint8_t*>("EEEEEEEEEEEEEEEE"), 16);
  reader.join();
  EXPECT_EQ(received.load(), kMessages);
  const LiveStats st = server.stats();
  // Loopback socket buffers hold a few MiB of the slow client's 128 MiB: the rest was dropped.
  EXPECT_GT(st.messages_dropped, kMessages / 2);
  EXPECT_GE(st.messages_sent, kMessages);
}

TEST(LiveServerTest, ACommandIsAcceptedOrRefusedAndTheClientIsToldWhy) {
  std::mutex mu;
  std::vector<ClientPublication> got;
  LiveServer server(free_port(), channels(), [&](const ClientPublication& p) -> PublicationVerdict {
    const std::scoped_lock lock(mu);
    got.push_back(p);
    if (p.payload.find("good") != std::string::npos) {
      return {true, "abort sent"};
    }
    return {false, "token: wrong"};
  });
  Client c(server.port());
  c.next_json();
  c.next_json();
  c.send({{"op", "advertise"}, {"channels", {{{"id", 3}, {"topic", "BenchControl"}, {"encoding", "json"}}}}});
  c.send_binary(std::string("\x01\x03\x00\x00\x00", 5) + R"({"good":1})");
  json s = c.next_json();
  EXPECT_EQ(s["level"], 0);
  EXPECT_EQ(s["message"], "accepted: abort sent");
  c.send_binary(std::string("\x01\x03\x00\x00\x00", 5) + R"({"bad":1})");
  s = c.next_json();
  EXPECT_EQ(s["level"], 2);
  EXPECT_EQ(s["message"], "refused: token: wrong");
  c.send_binary(std::string("\x01\x04\x00\x00\x00", 5) + "{}");  // channel 4 never advertised
  s = c.next_json();
  EXPECT_EQ(s["level"], 2);
  EXPECT_NE(s["message"].get<std::string>().find("channel 4 was not advertised"), std::string::npos);
  const std::scoped_lock lock(mu);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].topic, "BenchControl");
  EXPECT_EQ(got[0].encoding, "json");
  EXPECT_EQ(server.stats().client_errors, 2U);
}

/// One HTTP request: status and body (Host: 127.0.0.1:PORT unless given).
std::pair<unsigned, std::string> http_request(std::uint16_t port, http::verb verb, const std::string& target,
                                              const std::string& host = "") {
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  tcp::resolver resolver(ioc);
  stream.connect(resolver.resolve("127.0.0.1", std::to_string(port)));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  http::write(stream, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(stream, b, res);
  return {res.result_int(), res.body()};
}

TEST(LiveServerTest, HttpServesTheConsoleFolderAndNothingOutsideIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("lunar-live-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "js");
  std::ofstream(dir / "index.html") << "<p>console</p>";
  std::ofstream(dir / "js" / "app.js") << "let x = 1;";
  LiveServerOptions o = free_port();
  o.static_dir = dir;
  LiveServer server(o, channels(), {});
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/"), std::make_pair(200U, std::string("<p>console</p>")));
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/js/app.js?v=2").second, "let x = 1;");
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/../" + dir.filename().string() + "/index.html").first, 404U);
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/missing.html").first, 404U);
  // An absolute path after the first slash would leave the folder (root / "/etc" is /etc).
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/" + (dir / "index.html").string()).first, 404U);
  EXPECT_EQ(http_request(server.port(), http::verb::get, "//etc/hostname").first, 404U);
  // So would a link inside it that points out.
  std::filesystem::create_symlink("/etc/hostname", dir / "out.txt");
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/out.txt").first, 404U);
  // A name other than this server's (DNS rebinding) is refused.
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/", "evil.example:" + std::to_string(server.port())).first,
            403U);
  EXPECT_EQ(http_request(server.port(), http::verb::get, "/", "localhost:" + std::to_string(server.port())).first,
            200U);
  EXPECT_EQ(http_request(server.port(), http::verb::post, "/").first, 405U);
  std::filesystem::remove_all(dir);
}

TEST(LiveServerTest, ConnectionsBeyondTheCapAreClosedUnread) {
  LiveServerOptions o = free_port();
  o.max_clients = 2;  // the cap: 4 connections a client, 8 in all
  LiveServer server(o, channels(), {});
  asio::io_context ioc;
  std::vector<std::unique_ptr<tcp::socket>> open;
  const tcp::endpoint ep(asio::ip::make_address("127.0.0.1"), server.port());
  for (int i = 0; i < 8; ++i) {
    open.push_back(std::make_unique<tcp::socket>(ioc));
    open.back()->connect(ep);
  }
  // The ninth is accepted and closed at once: its first read ends, well before the 30 s an
  // accepted connection is given to send its request (the read is given 5 s).
  tcp::socket ninth(ioc);
  ninth.connect(ep);
  char byte = 0;
  beast::error_code ec = asio::error::would_block;
  ninth.async_read_some(asio::buffer(&byte, 1), [&ec](beast::error_code e, std::size_t) { ec = e; });
  ioc.run_for(5s);
  EXPECT_EQ(ec, asio::error::eof) << ec.message();
  // One of the eight closed: a new one is served again.
  open.front()->close();
  open.erase(open.begin());
  ASSERT_TRUE(eventually([&] {
    try {
      return http_request(server.port(), http::verb::get, "/").first == 404U;  // no console folder here
    } catch (const boost::system::system_error&) {
      return false;
    }
  }));
}

TEST(LiveServerTest, ATakenPortFallsBackToAFreeOneOrFailsNamingTheAddress) {
  LiveServer first(free_port(), channels(), {});
  LiveServerOptions o;
  o.port = first.port();
  LiveServer second(o, channels(), {});
  EXPECT_NE(second.port(), first.port());
  o.fallback_to_free_port = false;
  try {
    LiveServer third(o, channels(), {});
    ADD_FAILURE() << "listened on a taken port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << e.what();
  }
  o.address = "localhost:80";
  EXPECT_THROW(LiveServer(o, channels(), {}), std::invalid_argument);
  o.address = "0.0.0.0";  // every interface: the stream would leave the host
  try {
    LiveServer any(o, channels(), {});
    ADD_FAILURE() << "listened on 0.0.0.0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a loopback address"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lunar::live
