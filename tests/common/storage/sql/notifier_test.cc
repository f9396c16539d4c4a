#include "common/storage/sql/notifier.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/strings/str_cat.h"
#include "tests/common/storage/sql/backends.h"

namespace gtbench::sql::testing {
namespace {

using std::chrono::milliseconds;

class NotifierTest : public SqlBackendTest {
 protected:
  std::unique_ptr<Notifier> Open() {
    auto notifier = OpenNotifier(url());
    EXPECT_TRUE(notifier.ok()) << notifier.status();
    return notifier.ok() ? std::move(*notifier) : nullptr;
  }
  // Channels are server-wide on PostgreSQL: one per test.
  std::string Channel(std::string_view name) const { return StrCat(unique_name(), "_", name); }
};

TEST_P(NotifierTest, SubscriberSeesAPublishFromAnotherNotifier) {
  auto listener = Open();
  auto publisher = Open();  // its own connections on PostgreSQL
  ASSERT_NE(listener, nullptr);
  ASSERT_NE(publisher, nullptr);
  auto subscription = listener->Subscribe(Channel("scores"));
  ASSERT_TRUE(subscription.ok()) << subscription.status();
  ASSERT_TRUE(publisher->Publish(Channel("scores"), "submissions/42").ok());
  auto received = (*subscription)->Wait(milliseconds(5000));
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->channel, Channel("scores"));
  EXPECT_EQ(received->payload, "submissions/42");
  EXPECT_FALSE(received->missed);
}

TEST_P(NotifierTest, WaitTimesOutWhenNothingIsPublished) {
  auto notifier = Open();
  ASSERT_NE(notifier, nullptr);
  auto subscription = notifier->Subscribe(Channel("quiet"));
  ASSERT_TRUE(subscription.ok());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE((*subscription)->Wait(milliseconds(100)).has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(100));
}

TEST_P(NotifierTest, DeliversOnlyTheSubscribedChannelInPublishOrder) {
  auto notifier = Open();
  ASSERT_NE(notifier, nullptr);
  auto wanted = notifier->Subscribe(Channel("a"));
  auto other = notifier->Subscribe(Channel("b"));
  ASSERT_TRUE(wanted.ok() && other.ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(notifier->Publish(Channel("a"), StrCat(i)).ok());
  for (int i = 0; i < 3; ++i) {
    auto received = (*wanted)->Wait(milliseconds(5000));
    ASSERT_TRUE(received.has_value()) << i;
    EXPECT_EQ(received->payload, StrCat(i));
  }
  EXPECT_FALSE((*other)->Wait(milliseconds(50)).has_value());
}

TEST_P(NotifierTest, EverySubscriberOfAChannelIsWoken) {
  auto notifier = Open();
  auto publisher = Open();
  ASSERT_NE(notifier, nullptr);
  ASSERT_NE(publisher, nullptr);
  auto one = notifier->Subscribe(Channel("c"));
  auto two = notifier->Subscribe(Channel("c"));
  ASSERT_TRUE(one.ok() && two.ok());
  ASSERT_TRUE(publisher->Publish(Channel("c"), "x").ok());
  EXPECT_TRUE((*one)->Wait(milliseconds(5000)).has_value());
  EXPECT_TRUE((*two)->Wait(milliseconds(5000)).has_value());
}

TEST_P(NotifierTest, WaiterInAnotherThreadIsWokenByThePublish) {
  auto notifier = Open();
  ASSERT_NE(notifier, nullptr);
  auto subscription = notifier->Subscribe(Channel("t"));
  ASSERT_TRUE(subscription.ok());
  std::optional<Notification> received;
  std::thread waiter([&] { received = (*subscription)->Wait(milliseconds(5000)); });
  std::this_thread::sleep_for(milliseconds(50));
  ASSERT_TRUE(notifier->Publish(Channel("t"), "wake").ok());
  waiter.join();
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->payload, "wake");
}

TEST_P(NotifierTest, PublishFromAnotherProcessIsSeen) {
  if (!postgres()) {
    GTEST_SKIP() << "SQLite notifications are in-process by design (one process owns the "
                    "embedded database)";
  }
  // The child is forked before the listener starts its thread: a fork of a
  // threaded process may inherit a lock some other thread held (malloc's,
  // ASan's), and the child would hang on it. It publishes once told that
  // the subscription stands.
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  const std::string target = url();
  const std::string channel = Channel("cross");
  const pid_t child = StartChild([&] {
    char byte = 0;
    if (::read(go[0], &byte, 1) != 1) return false;
    auto notifier = OpenNotifier(target);
    return notifier.ok() && (*notifier)->Publish(channel, "from the child").ok();
  });
  auto listener = Open();
  ASSERT_NE(listener, nullptr);
  auto subscription = listener->Subscribe(channel);
  ASSERT_TRUE(subscription.ok());
  ASSERT_EQ(::write(go[1], "g", 1), 1);
  ::close(go[0]);
  ::close(go[1]);
  EXPECT_EQ(WaitChild(child), 0);
  auto received = (*subscription)->Wait(milliseconds(5000));
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->payload, "from the child");
}

TEST_P(NotifierTest, SubscriptionSurvivesTheListenerConnectionBeingKilled) {
  if (!postgres()) GTEST_SKIP() << "an in-process SQLite notifier has no connection to lose";
  auto listener = Open();
  auto publisher = Open();
  ASSERT_NE(listener, nullptr);
  ASSERT_NE(publisher, nullptr);
  const std::string channel = Channel("survives");
  auto subscription = listener->Subscribe(channel);
  ASSERT_TRUE(subscription.ok());
  auto admin = Connect();
  ASSERT_NE(admin, nullptr);
  // The listener's backend is the one whose last statement was our LISTEN.
  auto killed = admin->Execute(
      "SELECT COUNT(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE query = ?1",
      Params().Text(StrCat("LISTEN \"", channel, "\"")));
  ASSERT_TRUE(killed.ok()) << killed.status();
  ASSERT_EQ(killed->rows[0].Int64(0), 1);
  // After the reconnect (about a second), the subscriber hears that it may
  // have missed something, and later publishes arrive again.
  auto missed = (*subscription)->Wait(milliseconds(10000));
  ASSERT_TRUE(missed.has_value());
  EXPECT_TRUE(missed->missed);
  ASSERT_TRUE(publisher->Publish(channel, "after").ok());
  auto after = (*subscription)->Wait(milliseconds(5000));
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->payload, "after");
}

TEST_P(NotifierTest, RejectsBadChannelsAndOversizedPayloads) {
  auto notifier = Open();
  ASSERT_NE(notifier, nullptr);
  EXPECT_EQ(notifier->Publish("", "x").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(notifier->Publish("has space", "x").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(notifier->Publish(std::string(64, 'a'), "x").code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(notifier->Publish(Channel("p"), std::string(8000, 'x')).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(notifier->Subscribe("drop;table").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(notifier->Publish(Channel("p"), std::string(7999, 'x')).ok());
}

GTB_INSTANTIATE_FOR_BACKENDS(NotifierTest);

}  // namespace
}  // namespace gtbench::sql::testing
