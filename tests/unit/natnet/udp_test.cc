// UdpSender / UdpReceiver on loopback: delivery, timeout, truncation of
// oversized datagrams, multicast (when the sandbox routes it), bad options.
#include <arpa/inet.h>
#include <gtest/gtest.h>

#include <chrono>
#include <numeric>
#include <system_error>
#include <vector>

#include "natnet/udp_receiver.h"
#include "natnet/udp_sender.h"

namespace rockex::natnet {
namespace {

using std::chrono::milliseconds;

UdpReceiverOptions LoopbackReceiver() {
  UdpReceiverOptions o;
  o.bind_address = "127.0.0.1";
  o.port = 0;  // ephemeral: tests never collide with each other or a real Motive
  return o;
}

UdpSender SenderTo(uint16_t port) {
  UdpSenderOptions o;
  o.destination_address = "127.0.0.1";
  o.destination_port = port;
  return UdpSender(o);
}

TEST(Udp, DeliversDatagramsInOrderOnLoopback) {
  UdpReceiver receiver(LoopbackReceiver());
  ASSERT_NE(receiver.local_port(), 0);
  UdpSender sender = SenderTo(receiver.local_port());
  EXPECT_FALSE(sender.is_multicast());
  for (uint8_t i = 0; i < 3; ++i) {
    std::vector<uint8_t> d(10 + i);
    std::iota(d.begin(), d.end(), i);
    sender.Send(d);
  }
  for (uint8_t i = 0; i < 3; ++i) {
    const auto got = receiver.Receive(milliseconds(2000));
    ASSERT_TRUE(got.has_value());
    std::vector<uint8_t> expected(10 + i);
    std::iota(expected.begin(), expected.end(), i);
    EXPECT_EQ(std::vector<uint8_t>(got->bytes.begin(), got->bytes.end()), expected);
    EXPECT_EQ(got->wire_bytes, expected.size());
    EXPECT_FALSE(got->truncated);
    EXPECT_EQ(got->source_ip_be, htonl(INADDR_LOOPBACK));
  }
}

TEST(Udp, ReceiveTimesOutWithNothingSent) {
  UdpReceiver receiver(LoopbackReceiver());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(receiver.Receive(milliseconds(50)).has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(45));
  EXPECT_FALSE(receiver.Receive(milliseconds(0)).has_value());
}

TEST(Udp, OversizedDatagramIsFlaggedTruncatedWithItsWireSize) {
  UdpReceiverOptions o = LoopbackReceiver();
  o.max_datagram_bytes = 100;
  UdpReceiver receiver(o);
  UdpSender sender = SenderTo(receiver.local_port());
  sender.Send(std::vector<uint8_t>(200, 0xAB));
  const auto got = receiver.Receive(milliseconds(2000));
  ASSERT_TRUE(got.has_value());
  EXPECT_TRUE(got->truncated);
  EXPECT_EQ(got->wire_bytes, 200u);
  EXPECT_EQ(got->bytes.size(), 100u);
}

TEST(Udp, MulticastOnLoopbackWhenAvailable) {
  UdpReceiverOptions o;
  o.bind_address = "0.0.0.0";
  o.port = 0;
  o.multicast_group = "239.255.42.99";
  o.multicast_interface_address = "127.0.0.1";
  std::optional<UdpReceiver> receiver;
  try {
    receiver.emplace(o);
  } catch (const std::system_error& e) {
    GTEST_SKIP() << "multicast join not available here: " << e.what();
  }
  UdpSenderOptions s;
  s.destination_address = "239.255.42.99";
  s.destination_port = receiver->local_port();
  s.multicast_interface_address = "127.0.0.1";
  UdpSender sender(s);
  EXPECT_TRUE(sender.is_multicast());
  try {
    sender.Send(std::vector<uint8_t>{1, 2, 3});
  } catch (const std::system_error& e) {
    GTEST_SKIP() << "multicast send not routed here: " << e.what();
  }
  const auto got = receiver->Receive(milliseconds(500));
  if (!got) GTEST_SKIP() << "multicast not looped back in this network namespace";
  EXPECT_EQ(std::vector<uint8_t>(got->bytes.begin(), got->bytes.end()), (std::vector<uint8_t>{1, 2, 3}));
}

TEST(Udp, RejectsBadOptions) {
  UdpSenderOptions s;
  s.destination_address = "not.an.ip";
  EXPECT_THROW(UdpSender{s}, std::invalid_argument);
  s = UdpSenderOptions{};
  s.destination_port = 0;
  EXPECT_THROW(UdpSender{s}, std::invalid_argument);
  s = UdpSenderOptions{};
  s.multicast_ttl = 300;
  EXPECT_THROW(UdpSender{s}, std::invalid_argument);

  UdpReceiverOptions r = LoopbackReceiver();
  r.max_datagram_bytes = 0;
  EXPECT_THROW(UdpReceiver{r}, std::invalid_argument);
  r = LoopbackReceiver();
  r.multicast_group = "10.0.0.1";  // not multicast
  EXPECT_THROW(UdpReceiver{r}, std::invalid_argument);
  r = LoopbackReceiver();
  r.bind_address = "127.0.0.1.5";
  EXPECT_THROW(UdpReceiver{r}, std::invalid_argument);

  UdpReceiver receiver(LoopbackReceiver());
  UdpSender sender = SenderTo(receiver.local_port());
  EXPECT_THROW(sender.Send(std::vector<uint8_t>(kMaxDatagramBytes + 1)), std::invalid_argument);
}

TEST(Udp, BindingAPortTwiceIsASystemError) {
  UdpReceiver first(LoopbackReceiver());
  UdpReceiverOptions o = LoopbackReceiver();
  o.port = first.local_port();
  EXPECT_THROW(UdpReceiver{o}, std::system_error);
}

}  // namespace
}  // namespace rockex::natnet
