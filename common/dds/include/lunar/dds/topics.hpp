#pragma once
/// Topic names and generated type supports of every bench type.

#include "benchPubSubTypes.h"
#include "clockPubSubTypes.h"
#include "guidancePubSubTypes.h"
#include "handoverPubSubTypes.h"
#include "hilPubSubTypes.h"
#include "sensorsPubSubTypes.h"
#include "truthPubSubTypes.h"

namespace lunar::dds {

/// TopicTraits<T>::kName is the topic of type T; TopicTraits<T>::PubSubType its type support.
template <class T>
struct TopicTraits;

#define LUNAR_DDS_TOPIC(Type, topic_name)                          \
  template <>                                                      \
  struct TopicTraits<lunar::msg::Type> {                           \
    using PubSubType = lunar::msg::Type##PubSubType;               \
    static constexpr const char* kName = topic_name;               \
    static constexpr const char* kTypeName = "lunar::msg::" #Type; \
  };

LUNAR_DDS_TOPIC(SimClock, "lunar/SimClock")
LUNAR_DDS_TOPIC(TruthState, "lunar/TruthState")
LUNAR_DDS_TOPIC(ImuSample, "lunar/ImuSample")
LUNAR_DDS_TOPIC(AltimeterSample, "lunar/AltimeterSample")
LUNAR_DDS_TOPIC(VelocimeterSample, "lunar/VelocimeterSample")
LUNAR_DDS_TOPIC(ThrustCommand, "lunar/ThrustCommand")
LUNAR_DDS_TOPIC(NavState, "lunar/NavState")
LUNAR_DDS_TOPIC(GuidanceStatus, "lunar/GuidanceStatus")
LUNAR_DDS_TOPIC(TouchdownReport, "lunar/TouchdownReport")
LUNAR_DDS_TOPIC(BenchControl, "lunar/BenchControl")
LUNAR_DDS_TOPIC(HandoverState, "lunar/HandoverState")
LUNAR_DDS_TOPIC(Heartbeat, "lunar/Heartbeat")
LUNAR_DDS_TOPIC(CanBridgeStats, "lunar/CanBridgeStats")

#undef LUNAR_DDS_TOPIC

/// The plant's truth for progress displays: at most every 100 ms of wall time and the last
/// state, best effort (TruthState itself goes out every bus step).
inline constexpr const char* kTruthProgressTopic = "lunar/progress/TruthState";
/// The plant's replay for a restarted sensor emulator (lunar-imu --resume): every truth it
/// published after the flight computer's last command, written once each time a new reader
/// matches (reliable; TruthState itself is never written twice).
inline constexpr const char* kTruthReplayTopic = "lunar/replay/TruthState";
/// The flight computer's status for progress displays: at most every 100 ms of wall time and at
/// every phase change, best effort (GuidanceStatus itself goes out every guidance cycle).
inline constexpr const char* kStatusProgressTopic = "lunar/progress/GuidanceStatus";

}  // namespace lunar::dds
