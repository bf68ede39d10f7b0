#pragma once
// A Foxglove WebSocket server (subprotocol foxglove.websocket.v1) with plain HTTP on the same
// port: serverInfo, advertise, subscribe/unsubscribe, binary message frames (opcode 0x01), status
// messages. No middleware here: the caller adds channels and publishes payloads.
//
// Every client has a bounded backlog: per subscribed channel at most kChannelBacklogBytes queued
// (always the newest message at least); a message over that drops the channel's oldest queued
// ones. So a slow client gets the newest messages with a bounded lag, never a growing queue, and
// publish() never waits for any socket (it only hands the payload to the server's own thread).
//
// With ServerOptions::max_rate, a client's subscription has at most that many turns a second,
// and a turn sends the newest message of each key (publish()'s `key`: an agent's commands), the
// ones between left out: a live view at its display rate instead of every lockstep step.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace herding::logger::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::size_t kChannelBacklogBytes = std::size_t{32} * 1024;
// Client messages larger than this close the connection (WebSocket status 1009).
inline constexpr std::size_t kMaxClientMessageBytes = 1 << 20;

struct ChannelSpec {
  std::string topic;
  std::string encoding;  // message encoding: cdr, json
  std::string schema_name;
  std::string schema;           // the schema text: IDL, JSON schema
  std::string schema_encoding;  // omgidl, jsonschema
  // A new subscriber gets the channel's newest message at once (what a transient-local topic or a
  // scene needs: a late viewer would otherwise wait for the next sample, or never get one).
  bool latched = false;
};

struct ServerOptions {
  std::string address = "0.0.0.0";
  std::uint16_t port = 8765;  // 0: any free port (see Server::port())
  std::string name = "herd_logger";
  std::string page;     // the HTML answered to GET /
  double max_rate = 0;  // messages a second per client and channel, the newest; 0: every message
};

struct ServerStats {
  std::uint64_t clients_total = 0;  // WebSocket clients accepted so far
  std::uint64_t clients_now = 0;
  std::uint64_t messages_sent = 0;      // binary message frames written to clients
  std::uint64_t messages_dropped = 0;   // replaced by newer ones in a slow client's backlog
  std::uint64_t messages_skipped = 0;   // replaced by newer ones within a max_rate interval
  std::uint64_t publishes_dropped = 0;  // the server's own thread fell too far behind
  std::uint64_t status_sent = 0;        // status messages (answers to bad client messages)
  std::uint64_t http_requests = 0;
};

class Server {
 public:
  // Binds and starts the server's thread. Throws std::runtime_error if the port cannot be bound.
  explicit Server(const ServerOptions& options);
  ~Server();  // closes every connection and joins the thread
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // A channel advertised to current and future clients; returns its id. Thread-safe.
  std::uint32_t addChannel(const ChannelSpec& spec);
  // One message on a channel, to each subscriber. Thread-safe and never blocks on a socket.
  // `receive_ns`: the frame's timestamp (nanoseconds since the epoch). `key`: which messages of
  // the channel replace one another under max_rate (one key: the channel's newest only).
  void publish(std::uint32_t channel, std::uint64_t receive_ns, const std::uint8_t* data, std::size_t size,
               std::uint64_t key = 0);
  void publish(std::uint32_t channel, std::uint64_t receive_ns, const std::string& data) {
    publish(channel, receive_ns, reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  }
  // True while some client is subscribed to the channel (to skip work nobody would see).
  bool hasSubscribers(std::uint32_t channel) const;

  std::uint16_t port() const;  // the bound port
  ServerStats stats() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace herding::logger::foxglove
