#pragma once
/// The monitor's live stream: a Foxglove WebSocket server (foxglove.websocket.v1) and a static
/// HTTP server on one address, over Boost.Beast, on a thread of its own. The monitor hands it
/// every recorded sample with publish(), which never blocks: each client has a bounded queue, and
/// a client that cannot keep up is thinned (its messages dropped and counted, a status sent to
/// it), so no client can slow the bench.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lunar/live/foxglove.hpp"

namespace lunar::live {

/// How the server listens and whom it serves.
struct LiveServerOptions {
  /// A loopback address (127.0.0.0/8 or ::1): the stream never leaves the host.
  std::string address = "127.0.0.1";
  /// TCP port; 0 takes a free one (port() tells which).
  std::uint16_t port = 8765;
  /// When the port is taken, take a free one instead of failing (and say so in the log).
  bool fallback_to_free_port = true;
  std::string name = "lunar-monitor";           ///< serverInfo name
  std::map<std::string, std::string> metadata;  ///< serverInfo metadata (scenario, run id...)
  /// Bytes queued for one client beyond which its new messages are dropped.
  std::size_t client_queue_bytes = 4 * 1024 * 1024;
  /// Clients at once; one more is refused (HTTP 503).
  std::size_t max_clients = 16;
  /// Files served over HTTP on the same port ("/" is index.html); empty: none.
  std::filesystem::path static_dir;
  /// Accept client publications (operator commands).
  bool client_publish = true;
};

/// Counters of the stream (all clients since start).
struct LiveStats {
  std::uint64_t clients_connected = 0;  ///< WebSocket sessions opened
  std::uint64_t clients_now = 0;        ///< WebSocket sessions open now
  std::uint64_t messages_sent = 0;      ///< Message Data frames written to clients
  std::uint64_t messages_dropped = 0;   ///< thinned: dropped because a client's queue was full
  std::uint64_t bytes_sent = 0;
  std::uint64_t http_requests = 0;  ///< HTTP requests read (upgrades included)
  std::uint64_t client_errors = 0;  ///< malformed or refused client messages
};

/// What the owner says of a client publication: accepted or refused, and a message saying what was
/// done or why not (sent back to that client as an info or error status).
struct PublicationVerdict {
  bool accepted = false;  ///< taken (an info status) or refused (an error status)
  std::string message;    ///< what was done, or the reason of the refusal
};
/// Called on the server's thread for every client publication.
using PublicationHandler = std::function<PublicationVerdict(const ClientPublication&)>;

class LiveServer {
 public:
  /// Binds and listens at once (throws std::invalid_argument for an address that is not one,
  /// std::runtime_error naming the address when it cannot listen), then
  /// serves on its own thread until destroyed.
  LiveServer(LiveServerOptions options, std::vector<LiveChannel> channels, PublicationHandler on_publication);
  /// Stops (see stop()).
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// The port it listens on.
  std::uint16_t port() const;
  /// ws://ADDRESS:PORT/
  std::string url() const;

  /// One sample of a channel to every client subscribed to it. Thread-safe, never blocks.
  void publish(std::uint32_t channel_id, std::uint64_t log_time_ns, const std::uint8_t* data, std::size_t size);
  /// The bench's sim time (the `time` capability), sent to every client when it changed.
  void set_time(std::uint64_t sim_time_ns);
  /// A status message to every client (a command's outcome, the verdict).
  void broadcast_status(StatusLevel level, const std::string& message);

  /// The counters so far (after stop(): final).
  LiveStats stats() const;

  /// Closes every client once what is queued for it is sent, and stops the server's thread.
  /// Blocks up to 1 s (a client that does not read is cut off then). publish() after it does
  /// nothing. Idempotent.
  void stop();

  /// The implementation (named here so its sessions, in the .cpp, can refer to it).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace lunar::live
