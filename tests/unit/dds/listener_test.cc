// DataListener: the callback runs for data on its entity while attached,
// never after Reset or destruction, and a moved owner keeps it attached.
// Real DDS in one process.
#include "dds/listener.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "dds/echo_types.h"
#include "dds/endpoint.h"
#include "dds/types.h"
#include "process.h"

namespace rockex::dds {
namespace {
using namespace std::chrono_literals;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared
std::string Partition(const char* name) { return std::string("listener-test/") + name + "/" + std::to_string(getpid()); }

struct Pair {
  Pair(const Participant& p, const std::string& part)
      : writer(p, part, profile::Command()), reader(p, part, profile::Command()) {
    EXPECT_TRUE(writer.WaitForReaders(1, 10s));
  }
  void Send(int64_t value) {
    Owned<rockex_EchoRequest> rq;
    rq->value = value;
    writer.Write(*rq);
  }
  Writer<rockex_EchoRequest> writer;
  Reader<rockex_EchoRequest> reader;
};

// Waits (bounded) until `n` reaches `want`.
bool WaitFor(const std::atomic<int>& n, int want) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (n.load() < want && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(1ms);
  return n.load() >= want;
}

TEST(DataListenerTest, CallsBackForEachSampleWhileAttached) {
  Participant p(Domain());
  Pair pair(p, Partition("attached"));
  std::atomic<int> taken{0};
  DataListener l(pair.reader.get(), [&] { taken += static_cast<int>(pair.reader.TakeValid().size()); });
  EXPECT_TRUE(static_cast<bool>(l));
  for (int k = 0; k < 3; ++k) pair.Send(k);
  EXPECT_TRUE(WaitFor(taken, 3)) << taken.load();
}

TEST(DataListenerTest, ResetDetachesAndLeavesSamplesToTheReader) {
  Participant p(Domain());
  Pair pair(p, Partition("reset"));
  std::atomic<int> calls{0};
  DataListener l(pair.reader.get(), [&] {
    pair.reader.TakeValid();
    ++calls;
  });
  pair.Send(1);
  ASSERT_TRUE(WaitFor(calls, 1));
  l.Reset();
  EXPECT_FALSE(static_cast<bool>(l));
  const int before = calls.load();
  pair.Send(2);
  // The sample reaches the reader (so it was delivered), and no callback ran.
  ASSERT_TRUE(pair.reader.WaitForData(10s));
  EXPECT_EQ(pair.reader.TakeValid().size(), 1u);
  EXPECT_EQ(calls.load(), before);
}

TEST(DataListenerTest, AMovedOwnerKeepsTheCallbackAndTheDestructorDetaches) {
  Participant p(Domain());
  Pair pair(p, Partition("moved"));
  std::atomic<int> taken{0};
  {
    DataListener a(pair.reader.get(), [&] { taken += static_cast<int>(pair.reader.TakeValid().size()); });
    DataListener b(std::move(a));
    EXPECT_FALSE(static_cast<bool>(a));  // NOLINT(bugprone-use-after-move): the moved-from state is the contract
    pair.Send(1);
    ASSERT_TRUE(WaitFor(taken, 1));
  }
  pair.Send(2);
  ASSERT_TRUE(pair.reader.WaitForData(10s));
  EXPECT_EQ(pair.reader.TakeValid().size(), 1u);
  EXPECT_EQ(taken.load(), 1);
}

}  // namespace
}  // namespace rockex::dds
