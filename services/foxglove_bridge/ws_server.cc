#include "services/foxglove_bridge/ws_server.h"

// Boost 1.74's asio/awaitable.hpp uses std::exchange without <utility>
// (GCC 12 no longer brings it in transitively).
#include <utility>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace rockex::foxglove {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// True when the comma-separated Sec-WebSocket-Protocol list offers `want`.
bool OffersProtocol(beast::string_view header, std::string_view want) {
  std::string_view rest(header.data(), header.size());
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (item == want) return true;
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return false;
}

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, BridgeCore& core, const WsServerOptions& options, std::atomic<std::size_t>& live)
      : ws_(std::move(socket)), core_(core), options_(options), live_(live) {
    beast::error_code ec;
    const auto ep = ws_.next_layer().socket().remote_endpoint(ec);
    peer_ = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
    ++live_;
  }
  ~Session() {
    if (client_) {
      if (const auto s = core_.Disconnect(*client_)) {
        const bool lost = s->dropped + s->dropped_status > 0;
        spdlog::log(lost ? spdlog::level::warn : spdlog::level::info,
                    "client {} ({}) gone: {} frames sent, {} messages dropped, {} statuses dropped, {} malformed",
                    s->id, s->peer, s->popped, s->dropped, s->dropped_status, s->malformed);
      }
    }
    --live_;
  }

  void Start() {
    ws_.next_layer().expires_after(std::chrono::seconds(10));
    http::async_read(ws_.next_layer(), buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRequest(ec); });
  }

 private:
  void OnRequest(beast::error_code ec) {
    if (ec) return;
    if (!websocket::is_upgrade(request_)) return Reject(http::status::bad_request, "a WebSocket upgrade is required");
    if (!OffersProtocol(request_[http::field::sec_websocket_protocol], kSubprotocol)) {
      return Reject(http::status::bad_request, std::string("subprotocol ") + kSubprotocol + " required");
    }
    if (live_.load() > options_.max_clients) return Reject(http::status::service_unavailable, "too many clients");
    ws_.next_layer().expires_never();
    // Pings at half the idle timeout keep a quiet viewer connected; a peer
    // that answers nothing for 60 s (gone, or stuck) is closed.
    auto timeout = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeout.idle_timeout = std::chrono::seconds(60);
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "rockex-foxglove_bridge");
    }));
    // No limit in Beast (which would fail the connection); OnRead enforces
    // max_message_bytes itself and answers with a status.
    ws_.read_message_max(0);
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code e) { self->OnAccept(e); });
  }

  void Reject(http::status status, const std::string& why) {
    spdlog::info("client {}: handshake refused: {}", peer_, why);
    auto res = std::make_shared<http::response<http::string_body>>(status, request_.version());
    res->set(http::field::content_type, "text/plain");
    res->body() = why + "\n";
    res->keep_alive(false);
    res->prepare_payload();
    http::async_write(ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->ws_.next_layer().socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  void OnAccept(beast::error_code ec) {
    if (ec) {
      spdlog::info("client {}: handshake failed: {}", peer_, ec.message());
      return;
    }
    std::weak_ptr<Session> weak = weak_from_this();
    auto executor = ws_.get_executor();
    client_ = core_.Connect(peer_, [weak, executor] {
      net::post(executor, [weak] {
        if (auto self = weak.lock()) self->MaybeWrite();
      });
    });
    spdlog::info("client {} connected ({})", *client_, peer_);
    buffer_.consume(buffer_.size());
    DoRead();
    ArmStallCheck();
  }

  // One message in pieces of at most kReadChunk bytes, so that a message
  // over the limit never sits in memory whole.
  static constexpr std::size_t kReadChunk = 64 * 1024;

  void DoRead() {
    ws_.async_read_some(buffer_.prepare(kReadChunk),
                        [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->OnRead(ec, n); });
  }

  void OnRead(beast::error_code ec, std::size_t n) {
    if (ec) {
      if (ec != websocket::error::closed) spdlog::info("client {} ({}): {}", *client_, peer_, ec.message());
      else spdlog::info("client {} ({}) closed", *client_, peer_);
      closed_ = true;
      stall_timer_.cancel();
      return;  // the last handler holding `self` ends: the session goes, the core forgets it
    }
    message_bytes_ += n;
    if (oversized_) {
      buffer_.clear();
    } else {
      buffer_.commit(n);
      if (buffer_.size() > options_.max_message_bytes) {
        oversized_ = true;
        buffer_.clear();
      }
    }
    if (!ws_.is_message_done()) return DoRead();
    if (oversized_) {
      spdlog::info("client {} ({}): message of {} bytes over the limit of {} bytes, ignored", *client_, peer_,
                   message_bytes_, options_.max_message_bytes);
      core_.OnOversized(*client_, message_bytes_, options_.max_message_bytes);
    } else {
      const auto data = buffer_.cdata();
      if (ws_.got_text()) {
        core_.OnText(*client_, std::string_view(static_cast<const char*>(data.data()), data.size()));
      } else {
        core_.OnBinary(*client_, std::span<const uint8_t>(static_cast<const uint8_t*>(data.data()), data.size()));
      }
    }
    buffer_.clear();
    message_bytes_ = 0;
    oversized_ = false;
    DoRead();
  }

  // Polls the core for a stuck writer; holds the session only weakly.
  void ArmStallCheck() {
    stall_timer_.expires_after(options_.stall_check_interval);
    stall_timer_.async_wait([weak = weak_from_this()](beast::error_code ec) {
      auto self = weak.lock();
      if (ec || !self || self->closed_) return;
      if (const auto s = self->core_.CheckStalled(*self->client_)) {
        spdlog::warn("client {} ({}) stalled: no frame written for {:.1f} s (queue {}, {} messages dropped); closing",
                     s->id, s->peer, std::chrono::duration<double>(s->writer_waiting).count(), s->queue_depth,
                     s->dropped);
        self->closed_ = true;
        beast::get_lowest_layer(self->ws_).close();  // the pending write and read end with operation_aborted
        return;
      }
      self->ArmStallCheck();
    });
  }

  void MaybeWrite() {
    if (writing_ || closed_ || !client_) return;
    current_ = core_.Pop(*client_);
    if (!current_) return;
    writing_ = true;
    ws_.text(!current_->binary);
    ws_.binary(current_->binary);
    ws_.async_write(net::buffer(current_->data), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) {
        self->closed_ = true;
        return;
      }
      self->MaybeWrite();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  BridgeCore& core_;
  const WsServerOptions& options_;
  std::atomic<std::size_t>& live_;
  std::string peer_;
  std::optional<BridgeCore::ClientId> client_;
  std::optional<Frame> current_;
  net::steady_timer stall_timer_{ws_.get_executor()};
  std::size_t message_bytes_ = 0;  // of the message being read
  bool oversized_ = false;         // the message being read is over the limit: discarding it
  bool writing_ = false;
  bool closed_ = false;
};

}  // namespace

struct WsServer::Impl {
  Impl(BridgeCore& c, WsServerOptions o) : core(c), options(std::move(o)), acceptor(ioc) {}
  ~Impl() {
    beast::error_code ignored;
    acceptor.close(ignored);
  }

  void Accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec == net::error::operation_aborted) return;
        spdlog::warn("accept: {}", ec.message());
      } else {
        std::make_shared<Session>(std::move(socket), core, options, live)->Start();
      }
      Accept();
    });
  }

  // Sessions left in the io_context refer to core, options and live when it
  // destroys them: those are declared (so destroyed) before (after) it.
  BridgeCore& core;
  WsServerOptions options;
  std::atomic<std::size_t> live{0};
  net::io_context ioc{1};
  tcp::acceptor acceptor;
};

WsServer::WsServer(BridgeCore& core, WsServerOptions options) : impl_(std::make_unique<Impl>(core, std::move(options))) {
  if (impl_->options.max_message_bytes == 0) throw std::invalid_argument("max_message_bytes must be at least 1");
  if (impl_->options.stall_check_interval <= std::chrono::milliseconds::zero()) {
    throw std::invalid_argument("stall_check_interval must be positive");
  }
  beast::error_code ec;
  const auto address = net::ip::make_address(impl_->options.address, ec);
  if (ec) throw std::invalid_argument("bad --address '" + impl_->options.address + "': " + ec.message());
  const tcp::endpoint endpoint(address, impl_->options.port);
  auto& a = impl_->acceptor;
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl_->options.address + ":" +
                             std::to_string(impl_->options.port) + ": " + ec.message());
  }
  impl_->Accept();
}

WsServer::~WsServer() = default;

uint16_t WsServer::port() const {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

void WsServer::Run() {
  for (;;) {
    try {
      impl_->ioc.run();
      return;
    } catch (const std::exception& e) {
      // A handler that threw (a bug, or memory): log and keep serving.
      spdlog::error("network handler failed: {}", e.what());
    }
  }
}

void WsServer::Stop() {
  net::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
  });
  impl_->ioc.stop();
}

}  // namespace rockex::foxglove
