#include "lunar/guidance/msg_conversions.hpp"

#include "lunar/common/geometry.hpp"

namespace lunar::guidance {

ImuInput to_core(const msg::ImuSample& m) {
  ImuInput s;
  s.t_ns = m.header().sim_time_ns();
  s.interval_ns = m.interval_ns();
  s.dv_B_mps = vec_from_array(m.dv_B_mps());
  s.dtheta_B_rad = vec_from_array(m.dtheta_B_rad());
  s.status = m.status();
  return s;
}

Handover to_core(const msg::HandoverState& m) {
  Handover h;
  h.t_ns = m.header().sim_time_ns();
  h.r_I_m = vec_from_array(m.r_I_m());
  h.v_I_mps = vec_from_array(m.v_I_mps());
  h.q_IB = quat_from_array(m.q_IB());
  h.cov_rv = m.cov_rv();
  h.attitude_sigma_rad = vec_from_array(m.attitude_sigma_rad());
  return h;
}

msg::GuidancePhase to_msg(Phase p) {
  switch (p) {
    case Phase::kCoast:
      return msg::PHASE_COAST;
    case Phase::kIgnitionWait:
      return msg::PHASE_IGNITION_WAIT;
    case Phase::kBraking:
      return msg::PHASE_BRAKING;
    case Phase::kTerminal:
      return msg::PHASE_TERMINAL;
    case Phase::kTouchdown:
      return msg::PHASE_TOUCHDOWN;
    case Phase::kAbort:
      return msg::PHASE_ABORT;
    case Phase::kFault:
      return msg::PHASE_FAULT;
  }
  return msg::PHASE_FAULT;
}

ControlKind to_core(const msg::BenchControl& c, OperatorCommand& oc) {
  oc.t_ns = c.header().sim_time_ns();
  oc.lat_deg = c.lat_deg();
  oc.lon_deg = c.lon_deg();
  switch (c.command()) {
    case msg::CMD_STOP:
      return ControlKind::kStop;
    case msg::CMD_START:
      return ControlKind::kStart;
    case msg::CMD_ARM:
      oc.type = OperatorCommandType::kArm;
      return ControlKind::kCommand;
    case msg::CMD_DESCEND:
      oc.type = OperatorCommandType::kDescend;
      return ControlKind::kCommand;
    case msg::CMD_ABORT:
      oc.type = OperatorCommandType::kAbort;
      return ControlKind::kCommand;
    case msg::CMD_RETARGET:
      oc.type = OperatorCommandType::kRetarget;
      return ControlKind::kCommand;
    default:
      return ControlKind::kUnknown;
  }
}

}  // namespace lunar::guidance
