#pragma once
// herd_logger serve: the run's topics and its scene, live, over the Foxglove WebSocket protocol
// (tools/logger/foxglove_server.h), and the viewer page on the same port.
#include <cstdint>
#include <string>

#include "agents/dds_entities.h"

namespace herding::logger {

struct ServeOptions {
  std::string address = "0.0.0.0";
  std::uint16_t port = 8765;
  double duration = 0;  // s; 0: until SIGINT or SIGTERM
};

// Reads every topic with `participant` until stopped; returns the exit code (2: the port cannot
// be bound).
int serve(dds::Participant& participant, const ServeOptions& options);

}  // namespace herding::logger
