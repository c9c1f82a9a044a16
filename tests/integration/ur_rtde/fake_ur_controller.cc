// FakeUrController (fake_ur_controller.h).
#include "fake_ur_controller.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <regex>
#include <stdexcept>

namespace rockex::testing {
namespace {

// Big-endian by hand (the guide: network byte order, IEEE-754 doubles).
void Be(std::vector<uint8_t>& o, uint64_t x, int n) {
  for (int i = n - 1; i >= 0; --i) o.push_back(static_cast<uint8_t>(x >> (8 * i)));
}
void BeDouble(std::vector<uint8_t>& o, double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  Be(o, u, 8);
}
uint64_t Rd(const std::vector<uint8_t>& b, std::size_t at, int n) {
  uint64_t x = 0;
  for (int i = 0; i < n; ++i) x = (x << 8) | b.at(at + i);
  return x;
}
double RdDouble(const std::vector<uint8_t>& b, std::size_t at) {
  const uint64_t u = Rd(b, at, 8);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) return out;
    start = c + 1;
  }
}

// The output variables this controller knows (names and types from the guide).
std::string OutputType(const std::string& name) {
  if (name == "timestamp") return "DOUBLE";
  if (name == "actual_TCP_pose" || name == "actual_q" || name == "target_q") return "VECTOR6D";
  if (name == "runtime_state") return "UINT32";
  if (name == "safety_status" || name == "safety_mode" || name == "robot_mode") return "INT32";
  if (name.rfind("output_int_register_", 0) == 0) return "INT32";
  if (name.rfind("output_double_register_", 0) == 0) return "DOUBLE";
  return "NOT_FOUND";
}
std::string InputType(const std::string& name) {
  if (name.rfind("input_int_register_", 0) == 0) return "INT32";
  if (name.rfind("input_double_register_", 0) == 0) return "DOUBLE";
  if (name == "speed_slider_mask") return "UINT32";
  if (name == "speed_slider_fraction") return "DOUBLE";
  return "NOT_FOUND";
}
int RegisterIndex(const std::string& name) { return std::stoi(name.substr(name.rfind('_') + 1)); }

int Listen(uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 4) != 0) {
    throw std::runtime_error(std::string("fake UR: bind/listen: ") + std::strerror(errno));
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

}  // namespace

FakeUrController::FakeUrController(Options options) : options_(options) {
  s_.tcp = options_.tcp;
  rtde_listen_ = Listen(rtde_port_);
  script_listen_ = Listen(script_port_);
  thread_ = std::thread([this] { Run(); });
}

FakeUrController::~FakeUrController() {
  stop_ = true;
  thread_.join();
  CloseClient();
  ::close(rtde_listen_);
  ::close(script_listen_);
}

void FakeUrController::SetSafetyStatus(int32_t status) {
  std::lock_guard lock(mu_);
  safety_ = status;
}
void FakeUrController::DropConnection() {
  std::lock_guard lock(mu_);
  drop_ = true;
}
void FakeUrController::SetSilent(bool silent) {
  std::lock_guard lock(mu_);
  silent_ = silent;
}
void FakeUrController::SendMalformed(Malformed kind) {
  std::lock_guard lock(mu_);
  malformed_.push_back(kind);
}
void FakeUrController::SetTcp(const std::array<double, 6>& tcp) {
  std::lock_guard lock(mu_);
  s_.tcp = tcp;
}

FakeUrController::Snapshot FakeUrController::snapshot() const {
  std::lock_guard lock(mu_);
  return s_;
}

bool FakeUrController::WaitFor(const std::function<bool(const Snapshot&)>& pred, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred(snapshot())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // polling a condition with a deadline
  }
  return pred(snapshot());
}

void FakeUrController::Run() {
  auto next = std::chrono::steady_clock::now();
  const auto tick = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.tick_wall_s));
  while (!stop_) {
    Tick();
    next += tick;
    std::this_thread::sleep_until(next);  // the controller's own cycle (pacing, not synchronisation)
  }
}

void FakeUrController::CloseClient() {
  if (client_ >= 0) ::close(client_);
  client_ = -1;
  inbuf_.clear();
  started_ = false;
  in_recipes_.clear();
  out_names_.clear();
}

void FakeUrController::AcceptClients() {
  const int c = ::accept4(rtde_listen_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (c >= 0) {
    CloseClient();  // a new connection replaces the old one
    client_ = c;
    const int one = 1;
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    std::lock_guard lock(mu_);
    ++s_.connections;
  }
  const int sc = ::accept4(script_listen_, nullptr, nullptr, SOCK_CLOEXEC);
  if (sc >= 0) {
    std::string text;
    char buf[4096];
    pollfd p{sc, POLLIN, 0};
    while (::poll(&p, 1, 500) == 1) {
      const ssize_t n = ::recv(sc, buf, sizeof buf, 0);
      if (n <= 0) break;
      text.append(buf, static_cast<std::size_t>(n));
    }
    ::close(sc);
    std::smatch m;
    const bool ok = text.find("def rockex_servo():") != std::string::npos &&
                    !std::regex_search(text, std::regex(R"(\n[^#\n]*\$[A-Z_]+\$)"));
    std::lock_guard lock(mu_);
    if (ok && std::regex_search(text, m, std::regex(R"(WATCHDOG_CYCLES = (\d+))"))) {
      s_.watchdog_cycles = std::stoi(m[1]);
      if (std::regex_search(text, m, std::regex(R"(REG = (\d+))"))) reg_ = std::stoi(m[1]);
      ++s_.programs;
      s_.program_running = true;
      runtime_ = 2;  // PLAYING
      out_int_[reg_] = 1;
      last_counter_ = in_int_[reg_];
      stale_ = 0;
    } else {
      s_.last_error = "program rejected";
    }
  }
}

void FakeUrController::ReadClient() {
  if (client_ < 0) return;
  uint8_t buf[4096];
  while (true) {
    const ssize_t n = ::recv(client_, buf, sizeof buf, 0);
    if (n > 0) {
      inbuf_.insert(inbuf_.end(), buf, buf + n);
      continue;
    }
    if (n == 0) {
      CloseClient();
      return;
    }
    break;  // EAGAIN
  }
  while (inbuf_.size() >= 3) {
    const std::size_t size = Rd(inbuf_, 0, 2);
    if (size < 3) {
      std::lock_guard lock(mu_);
      s_.last_error = "client sent a package of size " + std::to_string(size);
      CloseClient();
      return;
    }
    if (inbuf_.size() < size) break;
    const uint8_t type = inbuf_[2];
    std::vector<uint8_t> payload(inbuf_.begin() + 3, inbuf_.begin() + static_cast<std::ptrdiff_t>(size));
    inbuf_.erase(inbuf_.begin(), inbuf_.begin() + static_cast<std::ptrdiff_t>(size));
    Handle(type, payload);
    if (client_ < 0) return;
  }
}

void FakeUrController::SendRaw(const std::vector<uint8_t>& bytes) {
  if (client_ < 0) return;
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(client_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      CloseClient();
      return;
    }
    sent += static_cast<std::size_t>(n);
  }
}

void FakeUrController::Reply(uint8_t type, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> o;
  Be(o, 3 + payload.size(), 2);
  o.push_back(type);
  o.insert(o.end(), payload.begin(), payload.end());
  SendRaw(o);
}

void FakeUrController::Handle(uint8_t type, const std::vector<uint8_t>& p) {
  std::vector<uint8_t> r;
  switch (type) {
    case 'V':
      r.push_back(p.size() == 2 && Rd(p, 0, 2) == 2 ? 1 : 0);
      Reply('V', r);
      break;
    case 'v':
      for (uint32_t x : {5u, 15u, 2u, 112233u}) Be(r, x, 4);
      Reply('v', r);
      break;
    case 'O': {
      out_names_ = Split(std::string(p.begin() + 8, p.end()));
      out_types_.clear();
      std::string types;
      for (const auto& n : out_names_) {
        out_types_.push_back(OutputType(n));
        types += (types.empty() ? "" : ",") + out_types_.back();
      }
      out_recipe_id_ = 1;
      r.push_back(out_recipe_id_);
      r.insert(r.end(), types.begin(), types.end());
      Reply('O', r);
      break;
    }
    case 'I': {
      InRecipe in;
      in.id = static_cast<uint8_t>(in_recipes_.size() + 1);
      in.names = Split(std::string(p.begin(), p.end()));
      std::string types;
      for (const auto& n : in.names) {
        std::string t = InputType(n);
        for (const auto& other : in_recipes_) {
          for (const auto& used : other.names) {
            if (used == n) t = "IN_USE";
          }
        }
        in.types.push_back(t);
        types += (types.empty() ? "" : ",") + t;
      }
      r.push_back(in.id);
      r.insert(r.end(), types.begin(), types.end());
      in_recipes_.push_back(in);
      Reply('I', r);
      break;
    }
    case 'S':
      started_ = true;
      Reply('S', {1});
      break;
    case 'P':
      started_ = false;
      Reply('P', {1});
      break;
    case 'U': {
      if (p.empty()) return;
      const InRecipe* in = nullptr;
      for (const auto& rcp : in_recipes_) {
        if (rcp.id == p[0]) in = &rcp;
      }
      std::size_t need = 1;
      if (in) {
        for (const auto& t : in->types) need += t == "DOUBLE" ? 8 : 4;
      }
      if (!in || p.size() != need) {
        std::lock_guard lock(mu_);
        s_.last_error = "input package for an unknown recipe or of the wrong size";
        return;
      }
      std::size_t at = 1;
      for (std::size_t i = 0; i < in->names.size(); ++i) {
        const int reg = RegisterIndex(in->names[i]);
        if (in->types[i] == "DOUBLE") {
          in_double_[reg] = RdDouble(p, at);
          at += 8;
        } else {
          in_int_[reg] = static_cast<int32_t>(static_cast<uint32_t>(Rd(p, at, 4)));
          at += 4;
        }
      }
      std::lock_guard lock(mu_);
      s_.mode = in_int_[reg_ + 1];
      if (s_.mode == 1) {
        ++s_.targets_in_mode1;
        std::array<double, 6> t;
        for (int k = 0; k < 6; ++k) t[k] = in_double_[reg_ + k];
        s_.targets.push_back(t);
      }
      break;
    }
    default: {
      std::lock_guard lock(mu_);
      s_.last_error = "unknown package type " + std::to_string(type);
    }
  }
}

// One cycle of ur/rockex_servo.script, as the controller would run it.
void FakeUrController::ServoCycle() {
  std::lock_guard lock(mu_);
  if (safety_ == 3 || safety_ == 5 || safety_ == 6 || safety_ == 7) {
    if (runtime_ == 2) runtime_ = 4;  // the stop pauses the program; the arm stands still
    s_.program_running = false;
    pending_ = false;
    return;
  }
  if (pending_) {  // last cycle's servoj lands now
    s_.tcp = pending_tcp_;
    pending_ = false;
  }
  if (runtime_ != 2) return;
  const int32_t counter = in_int_[reg_];
  const int32_t mode = in_int_[reg_ + 1];
  if (counter != last_counter_) {
    last_counter_ = counter;
    stale_ = 0;
  } else {
    ++stale_;
  }
  int& status = out_int_[reg_];
  if (mode == 0) {
    status = 1;
  } else if (status != 3 && stale_ > s_.watchdog_cycles) {
    status = 3;
  }
  out_int_[reg_ + 1] = last_counter_;
  if (mode == 1 && status != 3) {
    status = 2;
    for (int k = 0; k < 6; ++k) pending_tcp_[k] = in_double_[reg_ + k];
    pending_ = true;
  }
  s_.status = status;
}

void FakeUrController::EmitData() {
  if (client_ < 0 || !started_ || out_names_.empty()) return;
  std::vector<Malformed> inject;
  bool silent;
  std::array<double, 6> tcp;
  int32_t safety;
  {
    std::lock_guard lock(mu_);
    inject.swap(malformed_);
    silent = silent_;
    tcp = s_.tcp;
    safety = safety_;
  }
  for (Malformed m : inject) {
    if (m == Malformed::kBadHeader) {
      SendRaw({0x00, 0x01, 'U', 0x01, 0x02, 0x03});
    } else {
      Reply('U', {out_recipe_id_, 0x00, 0x01});  // a data package far shorter than the recipe
    }
  }
  if (silent) return;
  std::vector<uint8_t> d{out_recipe_id_};
  for (std::size_t i = 0; i < out_names_.size(); ++i) {
    const std::string& n = out_names_[i];
    const std::string& t = out_types_[i];
    if (n == "timestamp") {
      BeDouble(d, clock_s_);
    } else if (n == "actual_TCP_pose") {
      for (double x : tcp) BeDouble(d, x);
    } else if (t == "VECTOR6D") {
      for (int k = 0; k < 6; ++k) BeDouble(d, 0.1 * k);
    } else if (n == "runtime_state") {
      Be(d, runtime_, 4);
    } else if (n == "safety_status" || n == "safety_mode") {
      Be(d, static_cast<uint32_t>(safety), 4);
    } else if (n == "robot_mode") {
      Be(d, 7, 4);  // RUNNING
    } else if (n.rfind("output_int_register_", 0) == 0) {
      Be(d, static_cast<uint32_t>(out_int_[RegisterIndex(n)]), 4);
    } else if (t == "DOUBLE") {
      BeDouble(d, 0.0);
    } else if (t == "INT32" || t == "UINT32") {
      Be(d, 0, 4);
    }
  }
  Reply('U', d);
}

void FakeUrController::Tick() {
  {
    std::lock_guard lock(mu_);
    if (drop_) {
      drop_ = false;
      if (client_ >= 0) {
        ::close(client_);
        client_ = -1;
        inbuf_.clear();
        started_ = false;
        in_recipes_.clear();
        out_names_.clear();
      }
    }
  }
  AcceptClients();
  ReadClient();
  clock_s_ += options_.cycle_s;
  ServoCycle();
  EmitData();
}

}  // namespace rockex::testing
