#pragma once
/// The Foxglove WebSocket protocol (subprotocol `foxglove.websocket.v1`, the published spec of
/// foxglove/ws-protocol) as pure functions and one client's protocol state: no sockets, no
/// threads, no clock. lunar::live::LiveServer carries these bytes over Boost.Beast.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lunar::live {

/// The subprotocol a client must offer in its handshake.
inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// One channel the server advertises: a bench topic.
struct LiveChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         ///< message encoding, "cdr"
  std::string schema_name;      ///< e.g. "lunar::msg::TruthState"
  std::string schema;           ///< the schema text (the IDL, as in the recording)
  std::string schema_encoding;  ///< "omgidl"
};

/// Status levels of the spec.
enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

/// serverInfo: name, capabilities, the encodings a client may publish in, metadata, session id.
std::string server_info_json(const std::string& name, const std::vector<std::string>& capabilities,
                             const std::vector<std::string>& supported_encodings,
                             const std::map<std::string, std::string>& metadata, const std::string& session_id);
/// advertise: every channel with its schema.
std::string advertise_json(const std::vector<LiveChannel>& channels);
/// status: a message to the client (the reason of a refusal, a warning that it is thinned).
std::string status_json(StatusLevel level, const std::string& message, const std::string& id = "");

/// Message Data header: opcode 0x01, u32 subscription id, u64 log time [ns], all little-endian;
/// the payload follows.
inline constexpr std::size_t kMessageDataHeaderBytes = 13;
std::array<std::uint8_t, kMessageDataHeaderBytes> message_data_header(std::uint32_t subscription_id,
                                                                      std::uint64_t log_time_ns);
/// Time: opcode 0x02, u64 time [ns] (the `time` capability: the bench's sim time).
std::array<std::uint8_t, 9> time_frame(std::uint64_t time_ns);

/// A message a client published on one of its advertised channels.
struct ClientPublication {
  std::uint32_t client_channel_id = 0;
  std::string topic;
  std::string encoding;
  std::string payload;
};

/// Limits of one client's protocol state.
inline constexpr std::size_t kMaxSubscriptions = 256;
inline constexpr std::size_t kMaxClientChannels = 16;
inline constexpr std::size_t kMaxClientMessageBytes = std::size_t{64} * 1024;

/// One client's protocol state: its subscriptions and the channels it advertised. Every
/// malformed or refused message gets a status reply naming what was wrong; nothing throws.
class ClientSession {
 public:
  /// channels: the server's (must outlive the session). publish_allowed: the server has the
  /// clientPublish capability.
  ClientSession(const std::vector<LiveChannel>* channels, bool publish_allowed)
      : channels_(channels), publish_allowed_(publish_allowed) {}

  /// A text message from the client: the status replies to send back (empty when all is well).
  std::vector<std::string> on_text(std::string_view text);
  /// A binary message from the client: a Client Message Data on an advertised channel is
  /// returned in `out`; replies as for on_text.
  std::vector<std::string> on_binary(const std::uint8_t* data, std::size_t size, std::optional<ClientPublication>& out);

  /// The client's subscription id for a server channel, if it subscribed.
  std::optional<std::uint32_t> subscription_for(std::uint32_t channel_id) const;
  std::size_t subscriptions() const { return by_channel_.size(); }
  std::size_t client_channels() const { return client_channels_.size(); }

 private:
  struct ClientChannel {
    std::string topic;
    std::string encoding;
  };
  const std::vector<LiveChannel>* channels_;
  bool publish_allowed_;
  std::map<std::uint32_t, std::uint32_t> by_channel_;       ///< channel id -> subscription id
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  ///< subscription id -> channel id
  std::map<std::uint32_t, ClientChannel> client_channels_;
};

/// An operator command from the console or any client, published as JSON on BenchControl:
/// {"command": "arm"|"descend"|"abort"|"retarget", "token": "...", "lat_deg": x, "lon_deg": y}.
struct OperatorRequest {
  enum class Command { kArm, kDescend, kAbort, kRetarget };
  Command command = Command::kAbort;
  double lat_deg = 0.0;  ///< retarget only [deg], in [-90, 90]
  double lon_deg = 0.0;  ///< retarget only [deg], in [-180, 180]
};

/// The topic operator commands are published on (the DDS topic they go out on).
inline constexpr const char* kCommandTopic = "lunar/BenchControl";

/// Parses and checks one operator command; nullopt and `error` (the field, the value, the bound;
/// "token: missing" or "token: wrong") when refused. The token is compared in constant time.
std::optional<OperatorRequest> parse_operator_request(std::string_view json, const std::string& token,
                                                      std::string& error);
/// "arm", "descend", "abort", "retarget".
const char* command_name(OperatorRequest::Command c);

}  // namespace lunar::live
