#include "dds/waitset.h"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <mutex>
#include <thread>

#include "dds/endpoint.h"
#include "dds/error.h"

namespace rockex::dds {

GuardCondition::GuardCondition(const Participant& p)
    : guard_(Check(dds_create_guardcondition(p.get()), "guard condition")) {}
void GuardCondition::Trigger() { Check(dds_set_guardcondition(guard_.get(), true), "trigger guard"); }
void GuardCondition::Reset() { Check(dds_set_guardcondition(guard_.get(), false), "reset guard"); }

WaitSet::WaitSet(const Participant& p) : waitset_(Check(dds_create_waitset(p.get()), "waitset")) {}

void WaitSet::Attach(dds_entity_t entity, intptr_t token) {
  Check(dds_waitset_attach(waitset_.get(), entity, token), "waitset attach");
  ++attached_;
}

void WaitSet::Detach(dds_entity_t entity) {
  Check(dds_waitset_detach(waitset_.get(), entity), "waitset detach");
  if (attached_ > 0) --attached_;
}

std::vector<intptr_t> WaitSet::Wait(std::chrono::nanoseconds timeout) {
  std::vector<dds_attach_t> triggered(std::max<std::size_t>(attached_, 1));
  const dds_return_t n = Check(
      dds_waitset_wait(waitset_.get(), triggered.data(), triggered.size(), ToDdsDuration(timeout)),
      "waitset wait");
  triggered.resize(static_cast<std::size_t>(std::min<dds_return_t>(n, static_cast<dds_return_t>(triggered.size()))));
  return {triggered.begin(), triggered.end()};
}

namespace {
struct ShutdownState {
  std::atomic<bool> requested{false};
  std::mutex mutex;
  std::vector<GuardCondition*> guards;
  std::function<void()> on_hangup;
  std::once_flag installed;
};
ShutdownState& State() {
  static ShutdownState s;
  return s;
}
void TriggerAll() {
  auto& s = State();
  s.requested = true;
  std::lock_guard lock(s.mutex);
  for (GuardCondition* g : s.guards) dds_set_guardcondition(g->get(), true);
}
}  // namespace

void Shutdown::Install() {
  std::call_once(State().installed, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      while (sigwait(&set, &sig) == 0) {
        if (sig == SIGINT || sig == SIGTERM) TriggerAll();
        if (sig == SIGHUP) {
          std::function<void()> h;
          {
            std::lock_guard lock(State().mutex);
            h = State().on_hangup;
          }
          if (h) h();
        }
      }
    }).detach();
  });
}

bool Shutdown::Requested() { return State().requested.load(); }
void Shutdown::Request() { TriggerAll(); }

void Shutdown::Register(GuardCondition* guard) {
  std::lock_guard lock(State().mutex);
  State().guards.push_back(guard);
}

void Shutdown::OnHangup(std::function<void()> on_hangup) {
  std::lock_guard lock(State().mutex);
  State().on_hangup = std::move(on_hangup);
}

void Shutdown::Unregister(GuardCondition* guard) {
  std::lock_guard lock(State().mutex);
  auto& g = State().guards;
  g.erase(std::remove(g.begin(), g.end(), guard), g.end());
}

}  // namespace rockex::dds
