#include "lunar/live/foxglove.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace lunar::live {
namespace {

using nlohmann::json;

void put_le(std::uint8_t* out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    out[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

std::uint32_t get_u32_le(const std::uint8_t* in) {
  return static_cast<std::uint32_t>(in[0]) | (static_cast<std::uint32_t>(in[1]) << 8) |
         (static_cast<std::uint32_t>(in[2]) << 16) | (static_cast<std::uint32_t>(in[3]) << 24);
}

/// An id field: an integer in [0, 2^32).
bool get_id(const json& obj, const char* field, std::uint32_t& out) {
  const auto it = obj.find(field);
  if (it == obj.end() || !it->is_number_integer()) {
    return false;
  }
  const auto v = it->get<std::int64_t>();
  if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) {
    return false;
  }
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool get_string(const json& obj, const char* field, std::string& out) {
  const auto it = obj.find(field);
  if (it == obj.end() || !it->is_string()) {
    return false;
  }
  out = it->get<std::string>();
  return true;
}

std::string error_status(const std::string& what) {
  return status_json(StatusLevel::kError, what);
}

}  // namespace

std::string server_info_json(const std::string& name, const std::vector<std::string>& capabilities,
                             const std::vector<std::string>& supported_encodings,
                             const std::map<std::string, std::string>& metadata, const std::string& session_id) {
  json j = {{"op", "serverInfo"},           {"name", name},
            {"capabilities", capabilities}, {"supportedEncodings", supported_encodings},
            {"metadata", metadata},         {"sessionId", session_id}};
  return j.dump();
}

std::string advertise_json(const std::vector<LiveChannel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_json(StatusLevel level, const std::string& message, const std::string& id) {
  json j = {{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}};
  if (!id.empty()) {
    j["id"] = id;
  }
  // Replace invalid UTF-8 (a message may quote a client's bytes) instead of throwing.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::array<std::uint8_t, kMessageDataHeaderBytes> message_data_header(std::uint32_t subscription_id,
                                                                      std::uint64_t log_time_ns) {
  std::array<std::uint8_t, kMessageDataHeaderBytes> h{};
  h[0] = 0x01;
  put_le(&h[1], subscription_id, 4);
  put_le(&h[5], log_time_ns, 8);
  return h;
}

std::array<std::uint8_t, 9> time_frame(std::uint64_t time_ns) {
  std::array<std::uint8_t, 9> f{};
  f[0] = 0x02;
  put_le(&f[1], time_ns, 8);
  return f;
}

std::vector<std::string> ClientSession::on_text(std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return {error_status("not a JSON object")};
  }
  std::string op;
  if (!get_string(j, "op", op)) {
    return {error_status("message has no string field op")};
  }
  std::vector<std::string> replies;
  if (op == "subscribe") {
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) {
      return {error_status("subscribe: subscriptions must be an array")};
    }
    for (std::size_t i = 0; i < subs->size(); ++i) {
      const json& s = (*subs)[i];
      std::uint32_t sub_id = 0;
      std::uint32_t channel_id = 0;
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      if (!s.is_object() || !get_id(s, "id", sub_id) || !get_id(s, "channelId", channel_id)) {
        replies.push_back(error_status(where + " needs integer id and channelId in [0, 2^32)"));
        continue;
      }
      bool known = false;
      for (const auto& c : *channels_) {
        known = known || c.id == channel_id;
      }
      if (!known) {
        replies.push_back(error_status(where + ": no channel " + std::to_string(channel_id)));
      } else if (by_subscription_.count(sub_id) != 0) {
        replies.push_back(error_status(where + ": subscription id " + std::to_string(sub_id) + " is in use"));
      } else if (by_channel_.count(channel_id) != 0) {
        replies.push_back(error_status(where + ": channel " + std::to_string(channel_id) + " is subscribed already"));
      } else if (by_channel_.size() >= kMaxSubscriptions) {
        replies.push_back(error_status(where + ": more than " + std::to_string(kMaxSubscriptions) + " subscriptions"));
      } else {
        by_channel_[channel_id] = sub_id;
        by_subscription_[sub_id] = channel_id;
      }
    }
    return replies;
  }
  if (op == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) {
      return {error_status("unsubscribe: subscriptionIds must be an array")};
    }
    for (const json& v : *ids) {
      const json wrapped = {{"id", v}};
      std::uint32_t id = 0;
      if (!get_id(wrapped, "id", id)) {
        replies.push_back(
            error_status("unsubscribe: subscriptionIds holds " + v.dump() + ", not an integer in [0, 2^32)"));
        continue;
      }
      const auto it = by_subscription_.find(id);
      if (it == by_subscription_.end()) {
        continue;  // unsubscribing twice is harmless
      }
      by_channel_.erase(it->second);
      by_subscription_.erase(it);
    }
    return replies;
  }
  if (op == "advertise") {
    if (!publish_allowed_) {
      return {error_status("advertise: this server does not take client publications (no clientPublish)")};
    }
    const auto chans = j.find("channels");
    if (chans == j.end() || !chans->is_array()) {
      return {error_status("advertise: channels must be an array")};
    }
    for (std::size_t i = 0; i < chans->size(); ++i) {
      const json& c = (*chans)[i];
      const std::string where = "advertise: channels[" + std::to_string(i) + "]";
      std::uint32_t id = 0;
      ClientChannel cc;
      if (!c.is_object() || !get_id(c, "id", id) || !get_string(c, "topic", cc.topic) ||
          !get_string(c, "encoding", cc.encoding)) {
        replies.push_back(error_status(where + " needs integer id, string topic and string encoding"));
        continue;
      }
      if (client_channels_.count(id) == 0 && client_channels_.size() >= kMaxClientChannels) {
        replies.push_back(
            error_status(where + ": more than " + std::to_string(kMaxClientChannels) + " client channels"));
        continue;
      }
      client_channels_[id] = cc;
    }
    return replies;
  }
  if (op == "unadvertise") {
    const auto ids = j.find("channelIds");
    if (ids == j.end() || !ids->is_array()) {
      return {error_status("unadvertise: channelIds must be an array")};
    }
    for (const json& v : *ids) {
      const json wrapped = {{"id", v}};
      std::uint32_t id = 0;
      if (!get_id(wrapped, "id", id)) {
        replies.push_back(error_status("unadvertise: channelIds holds " + v.dump() + ", not an integer in [0, 2^32)"));
        continue;
      }
      client_channels_.erase(id);
    }
    return replies;
  }
  return {error_status("unsupported op '" + op + "'")};
}

std::vector<std::string> ClientSession::on_binary(const std::uint8_t* data, std::size_t size,
                                                  std::optional<ClientPublication>& out) {
  out.reset();
  if (size < 1) {
    return {error_status("empty binary message")};
  }
  if (data[0] != 0x01) {
    return {error_status("unsupported binary opcode " + std::to_string(data[0]))};
  }
  if (!publish_allowed_) {
    return {error_status("client message: this server does not take client publications (no clientPublish)")};
  }
  if (size < 5) {
    return {error_status("client message: " + std::to_string(size) + " bytes, shorter than its 5-byte header")};
  }
  if (size - 5 > kMaxClientMessageBytes) {
    return {error_status("client message: payload of " + std::to_string(size - 5) + " bytes, more than " +
                         std::to_string(kMaxClientMessageBytes))};
  }
  const std::uint32_t id = get_u32_le(data + 1);
  const auto it = client_channels_.find(id);
  if (it == client_channels_.end()) {
    return {error_status("client message: channel " + std::to_string(id) + " was not advertised")};
  }
  out = ClientPublication{id, it->second.topic, it->second.encoding,
                          std::string(reinterpret_cast<const char*>(data + 5), size - 5)};
  return {};
}

std::optional<std::uint32_t> ClientSession::subscription_for(std::uint32_t channel_id) const {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) {
    return std::nullopt;
  }
  return it->second;
}

const char* command_name(OperatorRequest::Command c) {
  switch (c) {
    case OperatorRequest::Command::kArm:
      return "arm";
    case OperatorRequest::Command::kDescend:
      return "descend";
    case OperatorRequest::Command::kAbort:
      return "abort";
    case OperatorRequest::Command::kRetarget:
      return "retarget";
  }
  return "?";
}

std::optional<OperatorRequest> parse_operator_request(std::string_view text, const std::string& token,
                                                      std::string& error) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "command: not a JSON object";
    return std::nullopt;
  }
  std::string given;
  if (!get_string(j, "token", given)) {
    error = "token: missing (the token lunar-monitor printed at start)";
    return std::nullopt;
  }
  // Constant time in the token's length: no early exit on the first differing byte.
  unsigned diff = given.size() == token.size() ? 0U : 1U;
  for (std::size_t i = 0; i < token.size(); ++i) {
    diff |= static_cast<unsigned>(static_cast<unsigned char>(token[i]) ^
                                  static_cast<unsigned char>(i < given.size() ? given[i] : 0));
  }
  if (token.empty() || diff != 0) {
    error = "token: wrong";
    return std::nullopt;
  }
  std::string name;
  if (!get_string(j, "command", name)) {
    error = "command: missing (one of arm, descend, abort, retarget)";
    return std::nullopt;
  }
  OperatorRequest r;
  if (name == "arm") {
    r.command = OperatorRequest::Command::kArm;
  } else if (name == "descend") {
    r.command = OperatorRequest::Command::kDescend;
  } else if (name == "abort") {
    r.command = OperatorRequest::Command::kAbort;
  } else if (name == "retarget") {
    r.command = OperatorRequest::Command::kRetarget;
  } else {
    error = "command: '" + name + "' is not one of arm, descend, abort, retarget";
    return std::nullopt;
  }
  if (r.command != OperatorRequest::Command::kRetarget) {
    return r;
  }
  const auto angle = [&](const char* field, double bound, double& out) {
    const auto it = j.find(field);
    if (it == j.end()) {
      error = std::string(field) + ": missing (retarget needs lat_deg and lon_deg)";
      return false;
    }
    if (!it->is_number()) {
      error = std::string(field) + ": " + it->dump() + " is not a number in [-" + json(bound).dump() + ", " +
              json(bound).dump() + "]";
      return false;
    }
    out = it->get<double>();
    if (!std::isfinite(out) || std::abs(out) > bound) {
      error =
          std::string(field) + ": " + it->dump() + " outside [-" + json(bound).dump() + ", " + json(bound).dump() + "]";
      return false;
    }
    return true;
  };
  if (!angle("lat_deg", 90.0, r.lat_deg) || !angle("lon_deg", 180.0, r.lon_deg)) {
    return std::nullopt;
  }
  return r;
}

}  // namespace lunar::live
