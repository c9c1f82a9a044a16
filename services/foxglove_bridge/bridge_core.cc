#include "services/foxglove_bridge/bridge_core.h"

#include <stdexcept>

namespace rockex::foxglove {

BridgeCore::BridgeCore(ServerInfo info, BridgeLimits limits) : info_(std::move(info)), limits_(limits) {
  if (limits_.max_queued_messages == 0 || limits_.max_queued_control == 0) {
    throw std::invalid_argument("bridge: queue limits must be at least 1");
  }
  if (limits_.stall_timeout <= std::chrono::nanoseconds::zero()) {
    throw std::invalid_argument("bridge: the stall timeout must be positive");
  }
  if (!limits_.clock) throw std::invalid_argument("bridge: no clock");
}

void BridgeCore::CallAll(std::vector<Wake>& wakes) {
  for (auto& w : wakes) {
    if (w) w();
  }
}

BridgeCore::Wake BridgeCore::PushLocked(Client& c, Frame frame, bool droppable, bool is_status) {
  if (droppable) {
    if (c.droppable_count >= limits_.max_queued_messages) {
      for (auto it = c.queue.begin(); it != c.queue.end(); ++it) {
        if (it->droppable) {
          c.queue.erase(it);
          --c.droppable_count;
          ++c.stats.dropped;
          break;
        }
      }
    }
    ++c.droppable_count;
  } else if (is_status && c.queue.size() - c.droppable_count >= limits_.max_queued_control) {
    ++c.stats.dropped_status;
    return {};
  }
  c.queue.push_back(Queued{std::move(frame), droppable});
  ++c.stats.queued;
  c.stats.queue_high_water = std::max(c.stats.queue_high_water, c.queue.size());
  if (c.idle) {
    c.idle = false;
    c.writer_since = limits_.clock();
    return c.wake;
  }
  return {};
}

BridgeCore::Wake BridgeCore::StatusLocked(Client& c, StatusLevel level, const std::string& message) {
  return PushLocked(c, Frame{false, StatusJson(level, message)}, false, true);
}

uint32_t BridgeCore::AddChannel(Channel channel) {
  std::vector<Wake> wakes;
  uint32_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_channel_id_++;
    channel.id = id;
    channels_[id] = channel;
    const std::string adv = AdvertiseJson({channel});
    for (auto& [cid, c] : clients_) wakes.push_back(PushLocked(c, Frame{false, adv}, false));
  }
  CallAll(wakes);
  return id;
}

void BridgeCore::RemoveChannel(uint32_t channel_id) {
  std::vector<Wake> wakes;
  {
    std::lock_guard lock(mutex_);
    if (channels_.erase(channel_id) == 0) return;
    const std::string unadv = UnadvertiseJson({channel_id});
    for (auto& [cid, c] : clients_) {
      const auto it = c.channel_to_subscription.find(channel_id);
      if (it != c.channel_to_subscription.end()) {
        c.subscription_to_channel.erase(it->second);
        c.channel_to_subscription.erase(it);
      }
      wakes.push_back(PushLocked(c, Frame{false, unadv}, false));
    }
  }
  CallAll(wakes);
}

std::vector<Channel> BridgeCore::channels() const {
  std::lock_guard lock(mutex_);
  std::vector<Channel> out;
  for (const auto& [id, c] : channels_) out.push_back(c);
  return out;
}

BridgeCore::ClientId BridgeCore::Connect(std::string peer, Wake wake) {
  Wake w;
  ClientId id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_client_id_++;
    Client& c = clients_[id];
    c.peer = std::move(peer);
    c.wake = std::move(wake);
    c.stats.id = id;
    c.stats.peer = c.peer;
    w = PushLocked(c, Frame{false, ServerInfoJson(info_)}, false);
    std::vector<Channel> all;
    for (const auto& [cid, ch] : channels_) all.push_back(ch);
    if (!all.empty()) PushLocked(c, Frame{false, AdvertiseJson(all)}, false);
  }
  if (w) w();
  return id;
}

std::optional<ClientStats> BridgeCore::Disconnect(ClientId client) {
  std::lock_guard lock(mutex_);
  const auto it = clients_.find(client);
  if (it == clients_.end()) return std::nullopt;
  const ClientStats s = StatsLocked(it->second);
  gone_.clients += 1;
  gone_.dropped += s.dropped;
  gone_.dropped_status += s.dropped_status;
  gone_.malformed += s.malformed;
  gone_.stalled += s.stalled ? 1 : 0;
  clients_.erase(it);
  return s;
}

BridgeTotals BridgeCore::Totals() const {
  std::lock_guard lock(mutex_);
  BridgeTotals t = gone_;
  for (const auto& [cid, c] : clients_) {
    t.clients += 1;
    t.dropped += c.stats.dropped;
    t.dropped_status += c.stats.dropped_status;
    t.malformed += c.stats.malformed;
    t.stalled += c.stats.stalled ? 1 : 0;
  }
  return t;
}

void BridgeCore::OnText(ClientId client, std::string_view text) {
  const ParsedClientMessage parsed = ParseClientText(text);
  std::vector<Wake> wakes;
  {
    std::lock_guard lock(mutex_);
    const auto cit = clients_.find(client);
    if (cit == clients_.end()) return;
    Client& c = cit->second;
    if (!parsed.message) {
      ++c.stats.malformed;
      wakes.push_back(StatusLocked(c, StatusLevel::kError, "malformed message: " + parsed.error));
    } else if (const auto* sub = std::get_if<Subscribe>(&*parsed.message)) {
      for (const Subscription& s : sub->subscriptions) {
        if (channels_.count(s.channel_id) == 0) {
          ++c.stats.malformed;
          wakes.push_back(StatusLocked(c, StatusLevel::kError,
                                       "subscribe: unknown channel " + std::to_string(s.channel_id)));
        } else if (c.subscription_to_channel.count(s.id) != 0) {
          ++c.stats.malformed;
          wakes.push_back(
              StatusLocked(c, StatusLevel::kError, "subscribe: subscription id " + std::to_string(s.id) + " in use"));
        } else if (c.channel_to_subscription.count(s.channel_id) != 0) {
          ++c.stats.malformed;
          wakes.push_back(StatusLocked(c, StatusLevel::kError,
                                       "subscribe: already subscribed to channel " + std::to_string(s.channel_id)));
        } else {
          c.subscription_to_channel[s.id] = s.channel_id;
          c.channel_to_subscription[s.channel_id] = s.id;
        }
      }
    } else if (const auto* unsub = std::get_if<Unsubscribe>(&*parsed.message)) {
      for (uint32_t id : unsub->subscription_ids) {
        const auto it = c.subscription_to_channel.find(id);
        if (it == c.subscription_to_channel.end()) {
          wakes.push_back(
              StatusLocked(c, StatusLevel::kWarning, "unsubscribe: no subscription " + std::to_string(id)));
          continue;
        }
        c.channel_to_subscription.erase(it->second);
        c.subscription_to_channel.erase(it);
      }
    } else {
      const auto& op = std::get<UnsupportedOp>(*parsed.message).op;
      ++c.stats.malformed;
      wakes.push_back(StatusLocked(c, StatusLevel::kError, "op '" + op + "' is not supported by this server"));
    }
    c.stats.subscriptions = c.subscription_to_channel.size();
  }
  CallAll(wakes);
}

void BridgeCore::OnBinary(ClientId client, std::span<const uint8_t> data) {
  Wake w;
  {
    std::lock_guard lock(mutex_);
    const auto cit = clients_.find(client);
    if (cit == clients_.end()) return;
    ++cit->second.stats.malformed;
    const int opcode = data.empty() ? -1 : data[0];
    w = StatusLocked(cit->second, StatusLevel::kError,
                     "binary client message (opcode " + std::to_string(opcode) +
                         ") not supported: this server declares no clientPublish or services");
  }
  if (w) w();
}

void BridgeCore::OnOversized(ClientId client, uint64_t size_bytes, uint64_t max_bytes) {
  Wake w;
  {
    std::lock_guard lock(mutex_);
    const auto cit = clients_.find(client);
    if (cit == clients_.end()) return;
    ++cit->second.stats.malformed;
    ++cit->second.stats.oversized;
    w = StatusLocked(cit->second, StatusLevel::kError,
                     "message of " + std::to_string(size_bytes) + " bytes exceeds this server's limit of " +
                         std::to_string(max_bytes) + " bytes: ignored");
  }
  if (w) w();
}

void BridgeCore::Publish(uint32_t channel_id, uint64_t log_time_ns, std::span<const uint8_t> payload) {
  std::vector<Wake> wakes;
  {
    std::lock_guard lock(mutex_);
    for (auto& [cid, c] : clients_) {
      const auto it = c.channel_to_subscription.find(channel_id);
      if (it == c.channel_to_subscription.end()) continue;
      wakes.push_back(PushLocked(c, Frame{true, MessageDataFrame(it->second, log_time_ns, payload)}, true));
    }
  }
  CallAll(wakes);
}

void BridgeCore::PublishTime(uint64_t time_ns) {
  std::vector<Wake> wakes;
  {
    std::lock_guard lock(mutex_);
    if (!info_.time) return;
    const std::string frame = TimeFrame(time_ns);
    for (auto& [cid, c] : clients_) wakes.push_back(PushLocked(c, Frame{true, frame}, true));
  }
  CallAll(wakes);
}

bool BridgeCore::HasSubscribers(uint32_t channel_id) const {
  std::lock_guard lock(mutex_);
  for (const auto& [cid, c] : clients_) {
    if (c.channel_to_subscription.count(channel_id) != 0) return true;
  }
  return false;
}

std::optional<Frame> BridgeCore::Pop(ClientId client) {
  std::lock_guard lock(mutex_);
  const auto cit = clients_.find(client);
  if (cit == clients_.end()) return std::nullopt;
  Client& c = cit->second;
  c.writer_since = limits_.clock();
  if (c.queue.empty()) {
    c.idle = true;
    return std::nullopt;
  }
  Queued q = std::move(c.queue.front());
  c.queue.pop_front();
  if (q.droppable) --c.droppable_count;
  ++c.stats.popped;
  return std::move(q.frame);
}

std::optional<ClientStats> BridgeCore::CheckStalled(ClientId client) {
  std::lock_guard lock(mutex_);
  const auto cit = clients_.find(client);
  if (cit == clients_.end()) return std::nullopt;
  Client& c = cit->second;
  if (c.stats.stalled || c.idle || limits_.clock() - c.writer_since < limits_.stall_timeout) return std::nullopt;
  c.stats.stalled = true;
  return StatsLocked(c);
}

ClientStats BridgeCore::StatsLocked(const Client& c) const {
  ClientStats s = c.stats;
  s.queue_depth = c.queue.size();
  s.subscriptions = c.subscription_to_channel.size();
  s.writer_waiting = c.idle ? std::chrono::nanoseconds::zero()
                            : std::chrono::duration_cast<std::chrono::nanoseconds>(limits_.clock() - c.writer_since);
  return s;
}

std::vector<ClientStats> BridgeCore::Stats() const {
  std::lock_guard lock(mutex_);
  std::vector<ClientStats> out;
  for (const auto& [cid, c] : clients_) out.push_back(StatsLocked(c));
  return out;
}

std::size_t BridgeCore::client_count() const {
  std::lock_guard lock(mutex_);
  return clients_.size();
}

}  // namespace rockex::foxglove
