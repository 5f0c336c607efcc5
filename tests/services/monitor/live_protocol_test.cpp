// The Foxglove WebSocket protocol core: frames byte by byte, one client's subscriptions and
// publications, and the operator command's checks (token, command, site bounds).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "lunar/live/foxglove.hpp"

namespace lunar::live {
namespace {

using nlohmann::json;

std::vector<LiveChannel> two_channels() {
  return {{1, "TruthState", "cdr", "lunar::msg::TruthState", "module lunar {};", "omgidl"},
          {2, "SimClock", "cdr", "lunar::msg::SimClock", "module lunar {};", "omgidl"}};
}

json one(const std::vector<std::string>& replies) {
  EXPECT_EQ(replies.size(), 1U);
  return replies.empty() ? json() : json::parse(replies[0]);
}

TEST(LiveProtocolTest, MessageDataAndTimeFramesAreLittleEndianWithTheirOpcodes) {
  const auto h = message_data_header(0x04030201U, 0x0c0b0a0908070605ULL);
  const std::array<std::uint8_t, 13> want = {0x01, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06,
                                             0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c};
  EXPECT_EQ(h, want);
  const auto t = time_frame(907'000'000'001ULL);
  EXPECT_EQ(t[0], 0x02);
  std::uint64_t v = 0;
  for (int i = 8; i >= 1; --i) {
    v = (v << 8) | t[static_cast<std::size_t>(i)];
  }
  EXPECT_EQ(v, 907'000'000'001ULL);
}

TEST(LiveProtocolTest, ServerInfoAndAdvertiseCarryTheSpecsFields) {
  const json info = json::parse(
      server_info_json("lunar-monitor", {"time", "clientPublish"}, {"json"}, {{"scenario", "nominal"}}, "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json({"time", "clientPublish"}));
  EXPECT_EQ(info["supportedEncodings"], json({"json"}));
  EXPECT_EQ(info["metadata"]["scenario"], "nominal");
  EXPECT_EQ(info["sessionId"], "42");
  const json adv = json::parse(advertise_json(two_channels()));
  ASSERT_EQ(adv["channels"].size(), 2U);
  EXPECT_EQ(adv["channels"][0]["id"], 1);
  EXPECT_EQ(adv["channels"][0]["topic"], "TruthState");
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "lunar::msg::TruthState");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(adv["channels"][0]["schema"], "module lunar {};");
}

TEST(LiveProtocolTest, StatusOfInvalidUtf8IsStillValidJson) {
  const json s = json::parse(status_json(StatusLevel::kError, std::string("bad \xff byte"), "x"));
  EXPECT_EQ(s["level"], 2);
  EXPECT_EQ(s["id"], "x");
}

TEST(LiveProtocolTest, ASubscriptionMapsTheClientsIdToTheChannelUntilUnsubscribed) {
  const auto channels = two_channels();
  ClientSession c(&channels, true);
  EXPECT_TRUE(
      c.on_text(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":2},{"id":7,"channelId":1}]})").empty());
  EXPECT_EQ(c.subscription_for(2), 0U);
  EXPECT_EQ(c.subscription_for(1), 7U);
  EXPECT_TRUE(c.on_text(R"({"op":"unsubscribe","subscriptionIds":[7]})").empty());
  EXPECT_FALSE(c.subscription_for(1).has_value());
  EXPECT_EQ(c.subscriptions(), 1U);
  // 2^32 is not subscription 0 (no wrap-around): refused, and 0 stays.
  EXPECT_NE(one(c.on_text(R"({"op":"unsubscribe","subscriptionIds":[4294967296]})"))["message"].get<std::string>().find(
                "not an integer in [0, 2^32)"),
            std::string::npos);
  EXPECT_EQ(c.subscription_for(2), 0U);
}

TEST(LiveProtocolTest, BadSubscriptionsAreRefusedOneByOneNamingWhatWasWrong) {
  const auto channels = two_channels();
  ClientSession c(&channels, true);
  const auto r = c.on_text(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":9},{"id":1,"channelId":1},{"id":1,"channelId":2},)"
      R"({"id":2,"channelId":1},{"id":-1,"channelId":2},{"id":3}]})");
  ASSERT_EQ(r.size(), 5U);
  EXPECT_NE(json::parse(r[0])["message"].get<std::string>().find("no channel 9"), std::string::npos);
  EXPECT_NE(json::parse(r[1])["message"].get<std::string>().find("subscription id 1 is in use"), std::string::npos);
  EXPECT_NE(json::parse(r[2])["message"].get<std::string>().find("channel 1 is subscribed already"), std::string::npos);
  EXPECT_NE(json::parse(r[3])["message"].get<std::string>().find("subscriptions[4]"), std::string::npos);
  EXPECT_NE(json::parse(r[4])["message"].get<std::string>().find("subscriptions[5]"), std::string::npos);
  EXPECT_EQ(c.subscription_for(1), 1U);  // the good one in the middle stands
  EXPECT_FALSE(c.subscription_for(2).has_value());
}

TEST(LiveProtocolTest, MalformedTextGetsAnErrorStatusNeverAThrow) {
  const auto channels = two_channels();
  ClientSession c(&channels, true);
  for (const char* bad : {"", "{", "[1,2]", "42", R"({"op":3})", R"({"no":"op"})", R"({"op":"subscribe"})",
                          R"({"op":"subscribe","subscriptions":{}})", R"({"op":"getParameters"})"}) {
    const json s = one(c.on_text(bad));
    EXPECT_EQ(s["op"], "status") << bad;
    EXPECT_EQ(s["level"], 2) << bad;
  }
}

TEST(LiveProtocolTest, AClientPublicationOnAnAdvertisedChannelComesOutWhole) {
  const auto channels = two_channels();
  ClientSession c(&channels, true);
  EXPECT_TRUE(c.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"BenchControl","encoding":"json",)"
                        R"("schemaName":"lunar.OperatorCommand"}]})")
                  .empty());
  const std::string payload = R"({"command":"abort"})";
  std::vector<std::uint8_t> frame = {0x01, 0x01, 0x00, 0x00, 0x00};
  frame.insert(frame.end(), payload.begin(), payload.end());
  std::optional<ClientPublication> pub;
  EXPECT_TRUE(c.on_binary(frame.data(), frame.size(), pub).empty());
  ASSERT_TRUE(pub.has_value());
  EXPECT_EQ(pub->topic, "BenchControl");
  EXPECT_EQ(pub->encoding, "json");
  EXPECT_EQ(pub->payload, payload);
  // Unadvertised, short, unknown opcode: refused with the reason.
  EXPECT_TRUE(c.on_text(R"({"op":"unadvertise","channelIds":[1]})").empty());
  EXPECT_NE(one(c.on_binary(frame.data(), frame.size(), pub))["message"].get<std::string>().find("not advertised"),
            std::string::npos);
  EXPECT_FALSE(pub.has_value());
  EXPECT_NE(one(c.on_binary(frame.data(), 3, pub))["message"].get<std::string>().find("3 bytes"), std::string::npos);
  const std::uint8_t op7[] = {0x07, 0, 0, 0, 0};
  EXPECT_NE(one(c.on_binary(op7, sizeof op7, pub))["message"].get<std::string>().find("opcode 7"), std::string::npos);
}

TEST(LiveProtocolTest, WithoutClientPublishNothingIsTakenFromAClient) {
  const auto channels = two_channels();
  ClientSession c(&channels, false);
  EXPECT_EQ(
      one(c.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"BenchControl","encoding":"json"}]})"))["level"],
      2);
  const std::uint8_t frame[] = {0x01, 0x01, 0x00, 0x00, 0x00, '{', '}'};
  std::optional<ClientPublication> pub;
  EXPECT_EQ(one(c.on_binary(frame, sizeof frame, pub))["level"], 2);
  EXPECT_FALSE(pub.has_value());
  EXPECT_EQ(c.client_channels(), 0U);
}

TEST(LiveProtocolTest, AnOperatorCommandNeedsTheToken) {
  std::string e;
  EXPECT_FALSE(parse_operator_request(R"({"command":"abort"})", "s3cret", e));
  EXPECT_NE(e.find("token: missing"), std::string::npos);
  EXPECT_FALSE(parse_operator_request(R"({"command":"abort","token":"s3creT"})", "s3cret", e));
  EXPECT_EQ(e, "token: wrong");
  EXPECT_FALSE(parse_operator_request(R"({"command":"abort","token":"s3cret0"})", "s3cret", e));
  EXPECT_EQ(e, "token: wrong");
  EXPECT_FALSE(parse_operator_request(R"({"command":"abort","token":""})", "", e));  // no token: no commands
  const auto ok = parse_operator_request(R"({"command":"abort","token":"s3cret"})", "s3cret", e);
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(ok->command, OperatorRequest::Command::kAbort);
}

TEST(LiveProtocolTest, ARetargetNeedsASiteOnTheSphere) {
  std::string e;
  const auto r =
      parse_operator_request(R"({"command":"retarget","token":"t","lat_deg":-12.5,"lon_deg":179.9})", "t", e);
  ASSERT_TRUE(r.has_value()) << e;
  EXPECT_EQ(r->command, OperatorRequest::Command::kRetarget);
  EXPECT_DOUBLE_EQ(r->lat_deg, -12.5);
  EXPECT_DOUBLE_EQ(r->lon_deg, 179.9);
  EXPECT_FALSE(parse_operator_request(R"({"command":"retarget","token":"t","lat_deg":90.5,"lon_deg":0})", "t", e));
  EXPECT_EQ(e, "lat_deg: 90.5 outside [-90.0, 90.0]");
  EXPECT_FALSE(parse_operator_request(R"({"command":"retarget","token":"t","lat_deg":0,"lon_deg":-181})", "t", e));
  EXPECT_EQ(e, "lon_deg: -181 outside [-180.0, 180.0]");
  EXPECT_FALSE(parse_operator_request(R"({"command":"retarget","token":"t","lat_deg":"1","lon_deg":0})", "t", e));
  EXPECT_EQ(e, R"(lat_deg: "1" is not a number in [-90.0, 90.0])");
  EXPECT_FALSE(parse_operator_request(R"({"command":"retarget","token":"t","lon_deg":0})", "t", e));
  EXPECT_NE(e.find("lat_deg: missing"), std::string::npos);
  EXPECT_FALSE(parse_operator_request(R"({"command":"land","token":"t"})", "t", e));
  EXPECT_NE(e.find("'land' is not one of"), std::string::npos);
  EXPECT_FALSE(parse_operator_request("not json", "t", e));
  EXPECT_EQ(e, "command: not a JSON object");
}

}  // namespace
}  // namespace lunar::live
