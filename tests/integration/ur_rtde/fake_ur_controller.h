// A fake Universal Robots controller for the UR backend's boundary tests,
// written from UR's published RTDE guide and the register contract of
// services/arm_driver/ur/rockex_servo.script, not from rockex's client: its
// framing and encoding are its own (big-endian by hand), so a bug in
// common/rtde is not mirrored here.
//
// What it does, on 127.0.0.1 (ephemeral ports), one thread, one tick per
// `tick_wall_s` of wall time, each tick being one controller cycle of
// `cycle_s` on its own clock (the `timestamp` output):
//  - RTDE server (one client at a time; a new connection replaces the old):
//    V (accepts version 2 only), v, O (frequency + names: types from its
//    variable table, NOT_FOUND otherwise), I (input registers; IN_USE for a
//    register a second recipe asks for), S, P, U (inputs, by recipe id).
//    Once started, one output data package per tick.
//  - Secondary interface (script port): takes a program, "runs" it when it
//    defines rockex_servo() with every placeholder filled in, reading
//    WATCHDOG_CYCLES from its text.
//  - The program's behaviour per cycle (the script's contract): in mode 1 it
//    puts the TCP on the target (ideal servoj, one cycle of delay), counts
//    the cycles the counter did not change and latches status 3 past
//    WATCHDOG_CYCLES; mode 0 holds and unlatches.
//  - Injected faults: a safety status (a protective stop also pauses the
//    program, as the controller does), a dropped connection, silence, a
//    data package of the wrong size, a header with an impossible size.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace rockex::testing {

class FakeUrController {
 public:
  struct Options {
    double tick_wall_s = 0.002;  // wall time per controller cycle (faster than real time)
    double cycle_s = 0.008;      // the controller's clock per cycle
    std::array<double, 6> tcp{0.5, 0.0, 0.3, 0.0, 0.0, 0.0};  // start pose, base frame
  };
  enum class Malformed { kWrongSize, kBadHeader };

  explicit FakeUrController(Options options);
  FakeUrController() : FakeUrController(Options{}) {}
  ~FakeUrController();

  uint16_t rtde_port() const { return rtde_port_; }
  uint16_t script_port() const { return script_port_; }

  // Injections (thread-safe).
  void SetSafetyStatus(int32_t status);
  void DropConnection();
  void SetSilent(bool silent);
  void SendMalformed(Malformed kind);
  void SetTcp(const std::array<double, 6>& tcp);

  // Observations (thread-safe).
  struct Snapshot {
    int connections = 0;
    int programs = 0;                 // programs received and run
    bool program_running = false;
    int watchdog_cycles = 0;          // read from the program text
    int status = 0;                   // output_int_register REG
    int32_t mode = 0;
    uint64_t targets_in_mode1 = 0;    // input packages with mode 1
    std::vector<std::array<double, 6>> targets;  // every target received with mode 1
    std::array<double, 6> tcp{};
    std::string last_error;           // the fake's own view of a protocol error from the client
  };
  Snapshot snapshot() const;
  // Waits (up to `timeout` of wall time) until `pred(snapshot)` holds.
  bool WaitFor(const std::function<bool(const Snapshot&)>& pred, std::chrono::milliseconds timeout) const;

 private:
  void Run();
  void Tick();
  void AcceptClients();
  void ReadClient();
  void Handle(uint8_t type, const std::vector<uint8_t>& payload);
  void SendRaw(const std::vector<uint8_t>& bytes);
  void Reply(uint8_t type, const std::vector<uint8_t>& payload);
  void ServoCycle();
  void EmitData();
  void CloseClient();

  Options options_;
  int rtde_listen_ = -1, script_listen_ = -1, client_ = -1;
  uint16_t rtde_port_ = 0, script_port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  // Guarded by mu_:
  Snapshot s_;
  int32_t safety_ = 1;
  bool silent_ = false;
  bool drop_ = false;
  std::vector<Malformed> malformed_;
  // The thread's own:
  std::vector<uint8_t> inbuf_;
  bool started_ = false;
  uint8_t out_recipe_id_ = 0;
  std::vector<std::string> out_names_, out_types_;
  struct InRecipe {
    uint8_t id;
    std::vector<std::string> names, types;
  };
  std::vector<InRecipe> in_recipes_;
  double clock_s_ = 0.0;
  std::array<double, 6> target_{};
  int32_t counter_ = 0, last_counter_ = 0, stale_ = 0;
  bool have_target_ = false;
  uint32_t runtime_ = 1;  // STOPPED until a program runs
  std::array<double, 6> pending_tcp_{};
  bool pending_ = false;
  int reg_ = 24;  // REG from the program text
  std::map<int, double> in_double_;
  std::map<int, int32_t> in_int_, out_int_;
};

}  // namespace rockex::testing
