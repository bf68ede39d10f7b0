#include "tools/logger/foxglove/foxglove_server.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

namespace herding::logger::foxglove {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::uint8_t kOpMessageData = 0x01;
enum StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };
// Status answers queued for one client beyond this are dropped (a client that floods bad
// messages and reads nothing must not grow our memory).
constexpr std::size_t kControlBacklogBytes = std::size_t{256} * 1024;
// Publishes handed to the server's thread and not yet fanned out; beyond this they are dropped.
constexpr std::size_t kMaxPendingPublishes = 10000;
constexpr int kSocketSendBuffer = 64 * 1024;

struct Message {
  std::uint32_t channel;
  std::uint64_t receive_ns;
  std::uint64_t seq;  // arrival order across channels
  std::uint64_t key;  // messages of one key replace one another under max_rate
  std::vector<std::uint8_t> payload;
};
using MessagePtr = std::shared_ptr<const Message>;

struct Channel {
  std::uint32_t id;
  ChannelSpec spec;
  MessagePtr latest;
  std::atomic<int> subscribers{0};
};

std::string sessionId() {
  std::random_device rd;
  return std::to_string((static_cast<std::uint64_t>(rd()) << 32) | rd());
}

}  // namespace

class WsSession;

class Server::Impl {
 public:
  explicit Impl(const ServerOptions& options) : options_(options), acceptor_(io_), session_id_(sessionId()) {
    beast::error_code ec;
    const auto address = net::ip::make_address(options.address, ec);
    if (ec) throw std::runtime_error("bad address '" + options.address + "'");
    const tcp::endpoint endpoint(address, options.port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      throw std::runtime_error("cannot listen on " + options.address + ":" + std::to_string(options.port) + ": " +
                               ec.message());
    }
    port_ = acceptor_.local_endpoint().port();
    accept();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Impl();

  std::uint32_t addChannel(const ChannelSpec& spec);
  void publish(std::uint32_t channel, std::uint64_t receive_ns, const std::uint8_t* data, std::size_t size,
               std::uint64_t key);
  bool hasSubscribers(std::uint32_t channel) const {
    std::lock_guard<std::mutex> lock(channels_mutex_);
    const auto it = channels_.find(channel);
    return it != channels_.end() && it->second->subscribers > 0;
  }

  // On the server's thread only:
  void accept();
  void forget(std::uint64_t client) {
    clients_.erase(client);
    stats_clients_now = clients_.size();
  }
  json serverInfo() const {
    return {{"op", "serverInfo"},
            {"name", options_.name},
            {"capabilities", json::array()},
            {"supportedEncodings", json::array()},
            {"metadata", json::object()},
            {"sessionId", session_id_}};
  }
  json advertiseAll() const {
    json channels = json::array();
    std::lock_guard<std::mutex> lock(channels_mutex_);
    for (const auto& [id, c] : channels_) channels.push_back(describe(*c));
    return {{"op", "advertise"}, {"channels", channels}};
  }
  static json describe(const Channel& c) {
    return {{"id", c.id},
            {"topic", c.spec.topic},
            {"encoding", c.spec.encoding},
            {"schemaName", c.spec.schema_name},
            {"schema", c.spec.schema},
            {"schemaEncoding", c.spec.schema_encoding}};
  }
  std::shared_ptr<Channel> channel(std::uint32_t id) const {
    std::lock_guard<std::mutex> lock(channels_mutex_);
    const auto it = channels_.find(id);
    return it == channels_.end() ? nullptr : it->second;
  }
  const std::string& page() const { return options_.page; }

  ServerOptions options_;
  net::io_context io_;
  tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::string session_id_;
  std::thread thread_;
  mutable std::mutex channels_mutex_;  // channels_ is read by the server's thread, added to by any
  std::map<std::uint32_t, std::shared_ptr<Channel>> channels_;
  std::uint32_t next_channel_ = 1;
  std::uint64_t next_seq_ = 0;                                 // server thread
  std::uint64_t next_client_ = 1;                              // server thread
  std::map<std::uint64_t, std::weak_ptr<WsSession>> clients_;  // server thread
  // Handed over by publish(), fanned out by the server's thread in batches: one wake-up of it
  // per batch, not per message (a wake-up cost more than the fan-out).
  std::mutex pending_mutex_;
  std::vector<std::shared_ptr<Message>> pending_;
  void fanOut();

  std::atomic<std::uint64_t> stats_clients_total{0}, stats_clients_now{0}, stats_sent{0}, stats_dropped{0},
      stats_skipped{0}, stats_publishes_dropped{0}, stats_status{0}, stats_http{0};
};

// One WebSocket client: its subscriptions, its bounded backlog, one write in flight at a time.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Server::Impl& server, std::uint64_t id, beast::tcp_stream&& stream)
      : server_(server), id_(id), ws_(std::move(stream)), rate_timer_(ws_.get_executor()) {
    if (server.options_.max_rate > 0) {
      min_interval_ =
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / server.options_.max_rate));
    }
  }

  // Beast builds the upgrade response from `request` before async_accept returns.
  void run(const http::request<http::string_body>& request) {
    ws_.set_option(websocket::stream_base::timeout{std::chrono::seconds(30), std::chrono::seconds(60), true});
    // Foxglove clients ask for the subprotocol; a generic WebSocket client that asks for none is
    // served too.
    const std::string offered(request[http::field::sec_websocket_protocol]);
    const bool speaks = offered.find(kSubprotocol) != std::string::npos;
    ws_.set_option(websocket::stream_base::decorator([speaks](websocket::response_type& res) {
      res.set(http::field::server, "herd_logger");
      if (speaks) res.set(http::field::sec_websocket_protocol, kSubprotocol);
    }));
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->onAccept(ec); });
  }

  // A message of a channel this client may be subscribed to.
  void offer(const MessagePtr& m) {
    if (closed_) return;
    const auto sub = by_channel_.find(m->channel);
    if (sub == by_channel_.end()) return;
    enqueue(sub->second, m);
    pump();
  }
  void sendText(const json& j, bool droppable = false) {
    if (closed_) return;
    std::string text = j.dump(-1, ' ', false, json::error_handler_t::replace);
    if (droppable && control_bytes_ + text.size() > kControlBacklogBytes) return;
    control_bytes_ += text.size();
    control_.push_back(std::move(text));
    pump();
  }
  void unadvertise(std::uint32_t channel) { sendText({{"op", "unadvertise"}, {"channelIds", {channel}}}); }
  void close() {
    if (closed_) return;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    finish();
  }

 private:
  struct Backlog {
    std::uint32_t channel;
    std::deque<MessagePtr> queue;
    std::size_t bytes = 0;
    // With max_rate: the earliest start of the next turn, and the newest message the turn under
    // way sends (a turn sends what was queued when it began: each key's newest, once).
    Clock::time_point next_turn{};
    std::optional<std::uint64_t> turn_last_seq;
  };

  void onAccept(beast::error_code ec) {
    if (ec) return finish();
    sendText(server_.serverInfo());
    sendText(server_.advertiseAll());
    read();
  }
  void read() {
    ws_.async_read(incoming_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRead(ec); });
  }
  void onRead(beast::error_code ec) {
    if (ec) return finish();  // closed, reset, timed out, or a message over kMaxClientMessageBytes
    if (!ws_.got_text()) {
      status(kError, "binary client messages are not supported (no clientPublish capability)");
    } else {
      handle(beast::buffers_to_string(incoming_.data()));
    }
    incoming_.consume(incoming_.size());
    read();
  }

  void status(int level, const std::string& message) {
    ++server_.stats_status;
    sendText({{"op", "status"}, {"level", level}, {"message", message}}, true);
  }

  static bool asId(const json& j, std::uint32_t& out) {
    if (!j.is_number_integer()) return false;
    if (j.is_number_unsigned()) {
      const auto v = j.get<std::uint64_t>();
      if (v > 0xffffffffu) return false;
      out = static_cast<std::uint32_t>(v);
      return true;
    }
    const auto v = j.get<std::int64_t>();
    if (v < 0 || v > 0xffffffffLL) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }

  // Anything malformed is answered with a status message and otherwise ignored.
  void handle(const std::string& text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return status(kError, "invalid JSON in client message");
    if (!j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      return status(kError, "client message is not a JSON object with a string \"op\"");
    }
    const std::string op = j["op"].get<std::string>();
    if (op == "subscribe") return subscribe(j);
    if (op == "unsubscribe") return unsubscribe(j);
    status(kError, "unsupported operation \"" + op + "\" (this server's capabilities: none beyond subscribe)");
  }
  void subscribe(const json& j) {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      return status(kError, "subscribe: \"subscriptions\" must be an array");
    }
    for (const json& s : j["subscriptions"]) {
      std::uint32_t sub = 0, channel = 0;
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !asId(s["id"], sub) ||
          !asId(s["channelId"], channel)) {
        status(kError, "subscribe: each subscription needs integer \"id\" and \"channelId\" (0..2^32-1)");
        continue;
      }
      const std::shared_ptr<Channel> c = server_.channel(channel);
      if (!c) {
        status(kWarning, "subscribe: unknown channel " + std::to_string(channel) + "; ignored");
        continue;
      }
      if (subs_.count(sub)) {
        status(kWarning, "subscribe: subscription id " + std::to_string(sub) + " is already in use; ignored");
        continue;
      }
      if (by_channel_.count(channel)) {
        status(kWarning, "subscribe: already subscribed to channel " + std::to_string(channel) + "; ignored");
        continue;
      }
      subs_[sub] = Backlog{channel, {}, 0, {}, {}};
      by_channel_[channel] = sub;
      ++c->subscribers;
      if (c->spec.latched && c->latest) offer(c->latest);
    }
  }
  void unsubscribe(const json& j) {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      return status(kError, "unsubscribe: \"subscriptionIds\" must be an array");
    }
    for (const json& s : j["subscriptionIds"]) {
      std::uint32_t sub = 0;
      if (!asId(s, sub)) {
        status(kError, "unsubscribe: subscription ids are integers (0..2^32-1)");
        continue;
      }
      const auto it = subs_.find(sub);
      if (it == subs_.end()) {
        status(kWarning, "unsubscribe: unknown subscription id " + std::to_string(sub) + "; ignored");
        continue;
      }
      drop(it);
    }
  }
  void drop(std::map<std::uint32_t, Backlog>::iterator it) {
    if (const std::shared_ptr<Channel> c = server_.channel(it->second.channel)) --c->subscribers;
    by_channel_.erase(it->second.channel);
    subs_.erase(it);
  }

  // The backlog of one subscription: over its budget, its oldest messages go (never the newest).
  // With max_rate, only the newest of each key waits for its turn.
  void enqueue(std::uint32_t sub, const MessagePtr& m) {
    Backlog& b = subs_.at(sub);
    if (rateLimited()) {
      for (auto it = b.queue.begin(); it != b.queue.end();) {
        if ((*it)->key != m->key) {
          ++it;
          continue;
        }
        b.bytes -= (*it)->payload.size();
        it = b.queue.erase(it);
        ++server_.stats_skipped;
      }
    }
    b.queue.push_back(m);
    b.bytes += m->payload.size();
    while (b.bytes > kChannelBacklogBytes && b.queue.size() > 1) {
      b.bytes -= b.queue.front()->payload.size();
      b.queue.pop_front();
      ++server_.stats_dropped;
    }
  }

  // Starts the next write if none is in flight: control messages first, then data in arrival order.
  void pump() {
    if (writing_ || closed_) return;
    if (!control_.empty()) {
      writing_text_ = std::move(control_.front());
      control_.pop_front();
      control_bytes_ -= writing_text_.size();
      writing_ = true;
      ws_.text(true);
      ws_.async_write(net::buffer(writing_text_),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onWrite(ec, false); });
      return;
    }
    Backlog* next = nullptr;
    std::uint32_t next_sub = 0;
    const Clock::time_point now = rateLimited() ? Clock::now() : Clock::time_point{};
    std::optional<Clock::time_point> wake;  // the earliest turn of a message that must wait
    for (auto& [sub, b] : subs_) {
      if (b.queue.empty()) continue;
      if (rateLimited() && !inTurn(b) && b.next_turn > now) {
        if (!wake || b.next_turn < *wake) wake = b.next_turn;
        continue;
      }
      if (!next || b.queue.front()->seq < next->queue.front()->seq) {
        next = &b;
        next_sub = sub;
      }
    }
    if (!next) {
      if (wake) armRateTimer(*wake);
      return;
    }
    if (rateLimited() && !inTurn(*next)) {  // a new turn: what is queued now
      next->turn_last_seq = next->queue.back()->seq;
      next->next_turn = now + min_interval_;
    }
    writing_message_ = next->queue.front();
    next->queue.pop_front();
    next->bytes -= writing_message_->payload.size();
    header_[0] = kOpMessageData;
    for (int i = 0; i < 4; ++i) header_[1 + i] = static_cast<std::uint8_t>(next_sub >> (8 * i));
    for (int i = 0; i < 8; ++i) header_[5 + i] = static_cast<std::uint8_t>(writing_message_->receive_ns >> (8 * i));
    writing_ = true;
    ws_.binary(true);
    const std::array<net::const_buffer, 2> frame{net::buffer(header_), net::buffer(writing_message_->payload)};
    ws_.async_write(frame, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onWrite(ec, true); });
  }
  bool rateLimited() const { return min_interval_ > Clock::duration::zero(); }
  static bool inTurn(const Backlog& b) { return b.turn_last_seq && b.queue.front()->seq <= *b.turn_last_seq; }
  void armRateTimer(Clock::time_point at) {
    if (timer_armed_) return;
    timer_armed_ = true;
    rate_timer_.expires_at(at);
    rate_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      self->timer_armed_ = false;
      if (!ec) self->pump();
    });
  }
  void onWrite(beast::error_code ec, bool data) {
    writing_ = false;
    writing_message_.reset();
    if (ec) return finish();
    if (data) ++server_.stats_sent;
    pump();
  }

  void finish() {
    if (closed_) return;
    closed_ = true;
    rate_timer_.cancel();
    while (!subs_.empty()) drop(subs_.begin());
    control_.clear();
    server_.forget(id_);
  }

  Server::Impl& server_;
  std::uint64_t id_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer incoming_;
  bool closed_ = false;
  std::map<std::uint32_t, Backlog> subs_;              // by subscription id
  std::map<std::uint32_t, std::uint32_t> by_channel_;  // channel -> subscription id
  std::deque<std::string> control_;
  std::size_t control_bytes_ = 0;
  bool writing_ = false;
  std::string writing_text_;
  MessagePtr writing_message_;
  std::array<std::uint8_t, 13> header_{};
  net::steady_timer rate_timer_;
  bool timer_armed_ = false;
  Clock::duration min_interval_{};  // 1 / max_rate; zero: every message
};

// The first request of a connection: a WebSocket upgrade becomes a WsSession, anything else gets
// an HTTP answer (the page at /) and the connection closes.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(Server::Impl& server, tcp::socket&& socket) : server_(server), stream_(std::move(socket)) {
    parser_.body_limit(std::uint64_t{64} * 1024);
  }
  void run() {
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRead(ec); });
  }

 private:
  void onRead(beast::error_code ec) {
    if (ec) return;  // a malformed request or a closed connection: nothing to answer on
    ++server_.stats_http;
    http::request<http::string_body> req = parser_.release();
    if (websocket::is_upgrade(req)) {
      stream_.expires_never();
      const std::uint64_t id = server_.next_client_++;
      auto ws = std::make_shared<WsSession>(server_, id, std::move(stream_));
      server_.clients_[id] = ws;
      ++server_.stats_clients_total;
      server_.stats_clients_now = server_.clients_.size();
      ws->run(req);
      return;
    }
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(req.version());
    res->set(http::field::server, "herd_logger");
    res->keep_alive(false);
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      res->result(http::status::method_not_allowed);
      res->set(http::field::allow, "GET, HEAD");
      res->set(http::field::content_type, "text/plain");
      res->body() = "only GET\n";
    } else if (path == "/" || path == "/index.html") {
      res->result(http::status::ok);
      res->set(http::field::content_type, "text/html; charset=utf-8");
      res->set(http::field::cache_control, "no-store");
      res->body() = server_.page();
    } else {
      res->result(http::status::not_found);
      res->set(http::field::content_type, "text/plain");
      res->body() = "not found: the viewer is at /, the Foxglove WebSocket at ws://HOST:PORT/\n";
    }
    res->prepare_payload();
    if (req.method() == http::verb::head) res->body().clear();  // Content-Length stays the page's
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  Server::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request_parser<http::string_body> parser_;
};

void Server::Impl::accept() {
  acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      beast::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      // A small kernel send buffer: what a stalled client has not read piles up in our bounded
      // backlog (newest kept), not in megabytes of autotuned socket buffer (15 s of old states).
      socket.set_option(net::socket_base::send_buffer_size(kSocketSendBuffer), ignored);
      std::make_shared<HttpSession>(*this, std::move(socket))->run();
    }
    accept();
  });
}

Server::Impl::~Impl() {
  net::post(io_, [this] {
    beast::error_code ignored;
    acceptor_.close(ignored);
    const auto clients = clients_;
    for (const auto& [id, weak] : clients) {
      if (auto c = weak.lock()) c->close();
    }
    io_.stop();
  });
  if (thread_.joinable()) thread_.join();
}

std::uint32_t Server::Impl::addChannel(const ChannelSpec& spec) {
  std::shared_ptr<Channel> c = std::make_shared<Channel>();
  c->spec = spec;
  {
    std::lock_guard<std::mutex> lock(channels_mutex_);
    c->id = next_channel_++;
    channels_[c->id] = c;
  }
  net::post(io_, [this, c] {
    const json advertise = {{"op", "advertise"}, {"channels", {describe(*c)}}};
    for (const auto& [id, weak] : clients_) {
      if (auto s = weak.lock()) s->sendText(advertise);
    }
  });
  return c->id;
}

void Server::Impl::publish(std::uint32_t channel_id, std::uint64_t receive_ns, const std::uint8_t* data,
                           std::size_t size, std::uint64_t key) {
  {
    const std::shared_ptr<Channel> c = channel(channel_id);
    if (!c || (!c->spec.latched && c->subscribers == 0)) return;  // nobody would get it
  }
  auto made = std::make_shared<Message>();
  made->channel = channel_id;
  made->receive_ns = receive_ns;
  made->key = key;
  made->payload.assign(data, data + size);
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    if (pending_.size() >= kMaxPendingPublishes) {
      ++stats_publishes_dropped;
      return;
    }
    pending_.push_back(std::move(made));
    if (pending_.size() > 1) return;  // the batch's fan-out is posted already
  }
  net::post(io_, [this] { fanOut(); });
}

void Server::Impl::fanOut() {
  std::vector<std::shared_ptr<Message>> batch;
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    batch.swap(pending_);
  }
  for (std::shared_ptr<Message>& fresh : batch) {
    const std::shared_ptr<Channel> c = channel(fresh->channel);
    if (!c) continue;
    fresh->seq = next_seq_++;  // set here, before any client shares it: immutable from now on
    const MessagePtr m = std::move(fresh);
    if (c->spec.latched) c->latest = m;
    if (c->subscribers == 0) continue;
    for (const auto& [id, weak] : clients_) {
      if (auto s = weak.lock()) s->offer(m);
    }
  }
}

Server::Server(const ServerOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Server::~Server() = default;
std::uint32_t Server::addChannel(const ChannelSpec& spec) { return impl_->addChannel(spec); }
void Server::publish(std::uint32_t channel, std::uint64_t receive_ns, const std::uint8_t* data, std::size_t size,
                     std::uint64_t key) {
  impl_->publish(channel, receive_ns, data, size, key);
}
bool Server::hasSubscribers(std::uint32_t channel) const { return impl_->hasSubscribers(channel); }
std::uint16_t Server::port() const { return impl_->port_; }
ServerStats Server::stats() const {
  ServerStats s;
  s.clients_total = impl_->stats_clients_total;
  s.clients_now = impl_->stats_clients_now;
  s.messages_sent = impl_->stats_sent;
  s.messages_dropped = impl_->stats_dropped;
  s.messages_skipped = impl_->stats_skipped;
  s.publishes_dropped = impl_->stats_publishes_dropped;
  s.status_sent = impl_->stats_status;
  s.http_requests = impl_->stats_http;
  return s;
}

}  // namespace herding::logger::foxglove
