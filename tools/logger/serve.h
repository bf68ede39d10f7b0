#pragma once
// herd_logger serve: the run's topics and its scene, live, over the Foxglove WebSocket protocol
// (tools/logger/foxglove/foxglove_server.h), and the viewer page on the same port.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "agents/dds/dds_entities.h"

namespace herding::logger {

struct ServeOptions {
  std::string address = "0.0.0.0";
  std::uint16_t port = 8765;
  double duration = 0;  // s; 0: until SIGINT or SIGTERM
  double max_rate = 0;  // messages a second per client and channel, the newest (0: every message)
  // Secured: a peer of the roster (`id_of` maps a participant name to its id) discovered but not
  // authenticated for this long makes serve renew its participant (agents/dds/handshake_watch.h);
  // 0: never.
  double renew_after = 0;
  std::function<std::optional<std::string>(const std::string&)> id_of;
};

// A participant of the logger's identity that reports discovery to `listener`.
using ParticipantFactory =
    std::function<std::unique_ptr<dds::Participant>(eprosima::fastdds::dds::DomainParticipantListener*)>;

// Reads every topic with a participant from `make_participant` until stopped (and makes a fresh
// one when a handshake is stuck); returns the exit code (2: the port cannot be bound).
int serve(const ParticipantFactory& make_participant, const ServeOptions& options);

}  // namespace herding::logger
