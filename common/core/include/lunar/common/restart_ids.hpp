#pragma once
/// The RTPS participant ids of restarted services, shared by the bench (which gives each
/// restart one) and the services (which take it): never the killed one's, whose shared-memory
/// port is still full of what the writers pushed into it after the kill (a new participant that
/// got the same id, and so the same port, received nothing over shared memory).

namespace lunar {

/// The first participant id of restarted services (+1 for each restart of a run). Ids up to
/// kRestartParticipantIdLast keep the UDP ports inside their domain's 250
/// (7400 + 250 * domain + 10 + 2 * id).
inline constexpr int kRestartParticipantIdBase = 100;
/// The last participant id a restart may take: at most 19 restarts in one run.
inline constexpr int kRestartParticipantIdLast = 119;

}  // namespace lunar
