// On the wire: a subscriber with the exact ROS 2 topic ("rt/chatter") and type name
// ("std_msgs::msg::dds_::String_"), spelled out literally here, receives what vla::ros2
// publishes; one with a wrong type name never matches. QoS compatibility follows DDS rules, as
// between ROS 2 nodes: a reliable reader does not match a best-effort (sensor data) writer.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <vector>

#include "ros2_test_util.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "vla/ros2/dds.h"

namespace vla::ros2 {
namespace {

using testing::claim_domain;
using testing::eventually;

// A plain Fast-DDS reader: no vla::ros2 naming helpers, the names given literally.
struct RawListener : fdds::DataReaderListener {
  void on_data_available(fdds::DataReader* reader) override {
    std_msgs::msg::String s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      received.push_back(s.data());
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    matched = status.current_count;
  }
  std::mutex mutex;
  std::vector<std::string> received;
  std::atomic<int> matched{0};
  std::size_t count() {
    std::lock_guard lock(mutex);
    return received.size();
  }
};

struct RawReader {
  RawReader(int domain, const std::string& topic, const std::string& type_name,
            const QosProfile& qos)
      : participant(std::make_shared<Participant>(ParticipantOptions{domain, true, "raw"})) {
    fdds::TypeSupport type(new std_msgs::msg::StringPubSubType());
    reader = participant->create_reader(participant->topic(topic, type, type_name), qos, &listener);
  }
  ~RawReader() { participant->delete_reader(reader); }
  std::shared_ptr<Participant> participant;
  RawListener listener;
  fdds::DataReader* reader = nullptr;
};

std_msgs::msg::String text(const std::string& s) {
  std_msgs::msg::String m;
  m.data(s);
  return m;
}

// Tests side by side must never share a domain: a claimed id is locked against every other
// claim, in this process or another, until the claimant exits.
TEST(Ros2Wire, ClaimedDomainsAreNotHandedOutTwice) {
  const int a = claim_domain();
  const int b = claim_domain();
  EXPECT_NE(a, b);
  for (const int d : {a, b}) {
    EXPECT_GE(d, 110);
    EXPECT_LE(d, 199);
    const std::string path = "/tmp/libvla-test-dds-" + std::to_string(d) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0) << path;
    EXPECT_NE(::flock(fd, LOCK_EX | LOCK_NB), 0) << "domain " << d << " is not held";
    ::close(fd);
  }
}

TEST(Ros2Wire, ExactRos2NamesReceiveAndAWrongTypeNameDoesNot) {
  const int domain = claim_domain();
  RawReader right(domain, "rt/chatter", "std_msgs::msg::dds_::String_", default_qos());
  RawReader wrong(domain, "rt/chatter", "std_msgs::msg::String", default_qos());
  RawReader unprefixed(domain, "chatter", "std_msgs::msg::dds_::String_", default_qos());
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "talker"});
  Writer<std_msgs::msg::StringPubSubType> writer(node, "/chatter", default_qos());
  // Matching is per side: until the reader has matched the writer too, it ignores the writer's
  // samples and later recovers only what the keep-last-10 history still holds (under load, CI
  // once saw fewer than 20 arrive). And a burst longer than the history may overwrite samples
  // not yet acknowledged, so each one is published after the previous arrived.
  ASSERT_TRUE(writer.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(eventually([&] { return right.listener.matched.load() == 1; }, 10.0));
  for (int i = 0; i < 20; ++i) {
    writer.publish(text("hello " + std::to_string(i)));
    ASSERT_TRUE(eventually([&] { return right.listener.count() == std::size_t(i) + 1; }, 10.0))
        << "sample " << i << ", received " << right.listener.count();
  }
  {
    std::lock_guard lock(right.listener.mutex);
    EXPECT_EQ(right.listener.received.front(), "hello 0");
    EXPECT_EQ(right.listener.received.back(), "hello 19");
  }
  // Discovery has long finished (the right reader got everything): the others never matched.
  EXPECT_EQ(writer.matched(), 1);
  EXPECT_EQ(wrong.listener.matched.load(), 0);
  EXPECT_EQ(wrong.listener.count(), 0u);
  EXPECT_EQ(unprefixed.listener.count(), 0u);
}

TEST(Ros2Wire, ReliableReaderDoesNotMatchASensorDataWriter) {
  const int domain = claim_domain();
  RawReader reliable(domain, "rt/scan", "std_msgs::msg::dds_::String_", default_qos());
  RawReader best_effort(domain, "rt/scan", "std_msgs::msg::dds_::String_", sensor_data_qos());
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "sensor"});
  Writer<std_msgs::msg::StringPubSubType> writer(node, "scan", sensor_data_qos());
  ASSERT_TRUE(writer.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(eventually(
      [&] {
        writer.publish(text("x"));
        return best_effort.listener.count() > 0;
      },
      10.0));
  EXPECT_EQ(writer.matched(), 1);
  EXPECT_EQ(reliable.listener.matched.load(), 0);
  EXPECT_EQ(reliable.listener.count(), 0u);
}

TEST(Ros2Wire, KeepLastBoundsWhatALateTakerFinds) {
  // Reliable keep-last 10: a reader that takes nothing while 100 samples arrive then finds at
  // most 10 (the history is bounded, the writer never blocks).
  const int domain = claim_domain();
  auto a = std::make_shared<Participant>(ParticipantOptions{domain, true, "a"});
  auto b = std::make_shared<Participant>(ParticipantOptions{domain, true, "b"});
  fdds::TypeSupport type(new std_msgs::msg::StringPubSubType());
  fdds::DataReader* reader = b->create_reader(
      b->topic("rt/burst", type, "std_msgs::msg::dds_::String_"), default_qos(), nullptr);
  Writer<std_msgs::msg::StringPubSubType> writer(a, "burst", default_qos());
  ASSERT_TRUE(writer.wait_matched(1, std::chrono::seconds(10)));
  for (int i = 0; i < 100; ++i) writer.publish(text(std::to_string(i)));
  ASSERT_TRUE(eventually([&] { return reader->get_unread_count() >= 10; }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LE(reader->get_unread_count(), 10u);
  std_msgs::msg::String last;
  fdds::SampleInfo info;
  std::vector<std::string> taken;
  while (reader->take_next_sample(&last, &info) == ReturnCode_t::RETCODE_OK) {
    taken.push_back(last.data());
  }
  ASSERT_FALSE(taken.empty());
  EXPECT_LE(taken.size(), 10u);
  EXPECT_EQ(taken.back(), "99");
  b->delete_reader(reader);
}

}  // namespace
}  // namespace vla::ros2
