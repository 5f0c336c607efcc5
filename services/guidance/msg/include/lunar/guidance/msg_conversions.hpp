#pragma once
/// The flight computer's DDS messages to and from the guidance core's types, shared by
/// lunar-guidance and by lunar-can-bridge, which stands in for it and must read its inputs exactly
/// as lunar-guidance does.

#include "bench.h"
#include "guidance.h"
#include "handover.h"
#include "lunar/guidance/guidance_core.hpp"
#include "sensors.h"

namespace lunar::guidance {

ImuInput to_core(const msg::ImuSample& m);
Handover to_core(const msg::HandoverState& m);
msg::GuidancePhase to_msg(Phase p);

/// What a BenchControl sample is to the flight computer.
enum class ControlKind {
  kCommand,  ///< an operator command (arm, descend, abort, retarget), written into the OperatorCommand
  kStart,    ///< the bench's START
  kStop,     ///< the bench's STOP
  kUnknown,  ///< a command code the flight computer does not know
};
/// Reads c: its kind, and for kCommand the time-tagged operator command into oc.
ControlKind to_core(const msg::BenchControl& c, OperatorCommand& oc);

}  // namespace lunar::guidance
