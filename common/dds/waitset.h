// Waitsets, guard conditions, and clean shutdown on SIGINT/SIGTERM: the
// signal only triggers a guard condition, and the main loop ends on it.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <vector>

#include "dds/entity.h"
#include "dds/participant.h"

namespace rockex::dds {

class GuardCondition {
 public:
  explicit GuardCondition(const Participant& p);
  void Trigger();
  void Reset();
  dds_entity_t get() const { return guard_.get(); }

 private:
  Entity guard_;
};

class WaitSet {
 public:
  explicit WaitSet(const Participant& p);
  // `token` is returned by Wait when `entity` (a read condition, guard
  // condition or entity with a status mask) triggers.
  void Attach(dds_entity_t entity, intptr_t token);
  void Detach(dds_entity_t entity);
  // Returns the tokens that triggered; empty on timeout.
  std::vector<intptr_t> Wait(std::chrono::nanoseconds timeout);

 private:
  Entity waitset_;
  std::size_t attached_ = 0;
};

// Process-wide: blocks SIGINT/SIGTERM in every thread and turns them into a
// flag plus a trigger of every registered guard condition (from a dedicated
// thread, so nothing runs in signal context). Call Install() first thing in
// main, before any thread (Cyclone's included) starts.
class Shutdown {
 public:
  static void Install();
  static bool Requested();
  // Requests shutdown from code (tests, fatal errors).
  static void Request();
  // Registers a guard condition to trigger on shutdown; it must outlive the
  // process's main loop (call Unregister before destroying it).
  static void Register(GuardCondition* guard);
  static void Unregister(GuardCondition* guard);
  // SIGHUP (blocked too): runs `on_hangup` on the signal thread; without a
  // handler SIGHUP is ignored (a service does not die on a terminal hangup).
  static void OnHangup(std::function<void()> on_hangup);
};

// A guard condition registered with Shutdown for its lifetime.
class ShutdownGuard {
 public:
  explicit ShutdownGuard(const Participant& p) : guard_(p) {
    Shutdown::Register(&guard_);
    if (Shutdown::Requested()) guard_.Trigger();
  }
  ~ShutdownGuard() { Shutdown::Unregister(&guard_); }
  ShutdownGuard(const ShutdownGuard&) = delete;
  ShutdownGuard& operator=(const ShutdownGuard&) = delete;
  dds_entity_t get() const { return guard_.get(); }

 private:
  GuardCondition guard_;
};

}  // namespace rockex::dds
