#include "app/console/console_monitor.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "dsl/vector_trace_sink.h"
#include "tests/console/console_fixture.h"
#include "tests/console/ws_test_client.h"

namespace sortie::console {
namespace {

using dsl::TraceRecord;
using nlohmann::json;
using std::chrono::milliseconds;
using testing::ReceivedFrame;
using testing::TestClient;

constexpr milliseconds kWait{10000};

class ConsoleMonitorTest : public ::testing::Test {
 protected:
  ConsoleMonitorTest() : model_(testing::ConsoleMissionModel()), engine_(model_, host_, clock_) {
    ConsoleOptions options;
    options.token = "secret";
    options.machine_svg = "<svg/>";
    monitor_ = std::make_unique<ConsoleMonitor>(engine_, options);
    engine_.AddSink(*monitor_);
    engine_.AddSink(sink_);
  }

  void TickAt(double t) {
    clock_.Set(t);
    engine_.Tick();
  }

  std::vector<TraceRecord> Refusals() const {
    std::vector<TraceRecord> out;
    for (const TraceRecord& r : sink_.records()) {
      if (r.kind == TraceRecord::Kind::kOperatorRefused) out.push_back(r);
    }
    return out;
  }

  dsl::MissionModel model_;
  dsl::ScriptedHost host_;
  dsl::ManualClock clock_;
  dsl::Interpreter engine_;
  dsl::VectorTraceSink sink_;
  std::unique_ptr<ConsoleMonitor> monitor_;
};

TEST_F(ConsoleMonitorTest, AnOperatorEventWithTheTokenIsPostedAndFiresOnTheNextTick) {
  engine_.Start();
  EXPECT_EQ(monitor_->HandleOperatorEvent(R"({"event":"Takeoff","token":"secret"})"), "");
  EXPECT_EQ(engine_.state_name(), "Landed");  // queued, not yet processed
  TickAt(0.05);
  EXPECT_EQ(engine_.state_name(), "TakingOff");
  EXPECT_TRUE(Refusals().empty());
}

TEST_F(ConsoleMonitorTest, ArgumentsAreLiteralsWithUnitsCheckedAsScriptedEventsAre) {
  engine_.Start();
  monitor_->HandleOperatorEvent(R"({"event":"Takeoff","token":"secret"})");
  TickAt(0.05);
  TickAt(2.1);  // TakingOff times out into Hovering
  ASSERT_EQ(engine_.state_name(), "Hovering");
  EXPECT_EQ(
      monitor_->HandleOperatorEvent(
          R"({"event":"PositionGoal","arguments":{"x":"90 deg","z":"1 m"},"token":"secret"})"),
      "PositionGoal argument 'x' must be a length, got an angle");
  EXPECT_EQ(monitor_->HandleOperatorEvent(
                R"({"event":"PositionGoal","arguments":{"x":"50 cm"},"token":"secret"})"),
            "PositionGoal is missing argument 'z'");
  EXPECT_EQ(
      monitor_->HandleOperatorEvent(
          R"({"event":"PositionGoal","arguments":{"x":"50 cm","z":"1.5 m"},"token":"secret"})"),
      "");
  TickAt(2.15);
  EXPECT_EQ(engine_.state_name(), "Reaching");
  const TraceRecord& fired = sink_.records().back();
  ASSERT_EQ(fired.event, "PositionGoal");
  ASSERT_EQ(fired.event_arguments.size(), 2u);
  EXPECT_DOUBLE_EQ(fired.event_arguments[0].number, 0.5);
  EXPECT_DOUBLE_EQ(fired.event_arguments[1].number, 1.5);
  ASSERT_EQ(Refusals().size(), 2u);
  EXPECT_EQ(Refusals()[0].event, "PositionGoal");
  EXPECT_EQ(Refusals()[0].reason, "PositionGoal argument 'x' must be a length, got an angle");
}

TEST_F(ConsoleMonitorTest, EventsWithoutTheTokenUndeclaredOrNotOperatorEventsAreRefusedAndTraced) {
  engine_.Start();
  const std::string no_token = "no valid access token (the console prints it at start)";
  EXPECT_EQ(monitor_->HandleOperatorEvent(R"({"event":"Takeoff"})"), no_token);
  EXPECT_EQ(monitor_->HandleOperatorEvent(R"({"event":"Takeoff","token":"guess"})"), no_token);
  EXPECT_EQ(monitor_->HandleOperatorEvent(R"({"event":"Fly","token":"secret"})"),
            "mission console_demo declares no event 'Fly'");
  EXPECT_EQ(monitor_->HandleOperatorEvent(R"({"event":"Done","token":"secret"})"),
            "'Done' is not an operator event of mission console_demo");
  EXPECT_EQ(monitor_->HandleOperatorEvent("[]"), "operator event message is not a JSON object");
  TickAt(0.05);
  EXPECT_EQ(engine_.state_name(), "Landed");
  const std::vector<TraceRecord> refusals = Refusals();
  ASSERT_EQ(refusals.size(), 5u);
  EXPECT_EQ(refusals[0].event, "Takeoff");
  EXPECT_EQ(refusals[0].reason, no_token);
  EXPECT_EQ(refusals[2].event, "Fly");
  EXPECT_EQ(refusals[3].event, "Done");
}

TEST(ConsolePayloads, TheActiveStateCarriesItsCompositeParentsAndSafety) {
  const dsl::MissionModel model = testing::ConsoleMissionModel();
  const json hovering = json::parse(StateJson(model, "Hovering", 3.0, 12));
  EXPECT_EQ(hovering["state"], "Hovering");
  EXPECT_EQ(hovering["parents"], json::array({"flying"}));
  EXPECT_EQ(hovering["safe"], false);
  EXPECT_EQ(hovering["sequence"], 12);
  const json landed = json::parse(StateJson(model, "Landed", 0.0, 0));
  EXPECT_EQ(landed["parents"], json::array());
  EXPECT_EQ(landed["safe"], true);
}

TEST(ConsolePayloads, TheMissionListsOperatorEventsWithParameterUnits) {
  const json mission = json::parse(MissionJson(testing::ConsoleMissionModel()));
  EXPECT_EQ(mission["name"], "console_demo");
  EXPECT_EQ(mission["initial"], "Landed");
  json goal, abort;
  for (const json& event : mission["events"]) {
    if (event["name"] == "PositionGoal") goal = event;
    if (event["name"] == "Abort") abort = event;
  }
  EXPECT_EQ(goal["operator"], true);
  ASSERT_EQ(goal["parameters"].size(), 2u);
  EXPECT_EQ(goal["parameters"][0]["name"], "x");
  EXPECT_EQ(goal["parameters"][0]["unit"], "m");
  EXPECT_EQ(abort["abort"], true);
}

TEST(ConsolePayloads, TheSceneIsAFoxgloveSceneUpdateOfCubesInTheWorldFrame) {
  const LiveFeed feed = testing::FixtureFeed(2.5, "Hovering");
  const json scene = json::parse(SceneUpdateJson(feed));
  ASSERT_EQ(scene["entities"].size(), 3u);
  const json& robot = scene["entities"][0];
  EXPECT_EQ(robot["id"], "robot");
  EXPECT_EQ(robot["frame_id"], "world");
  EXPECT_EQ(robot["timestamp"]["sec"], 2);
  EXPECT_EQ(robot["timestamp"]["nsec"], 500000000);
  ASSERT_EQ(robot["cubes"].size(), 1u);
  EXPECT_DOUBLE_EQ(robot["cubes"][0]["pose"]["position"]["z"].get<double>(), feed.pose.z);
  EXPECT_DOUBLE_EQ(robot["cubes"][0]["pose"]["orientation"]["w"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(robot["cubes"][0]["size"]["x"].get<double>(), 0.4);
  EXPECT_EQ(robot["texts"][0]["text"], "Hovering");
}

TEST(ConsolePayloads, HealthListsBatteryAndEveryComponentWithItsVerdict) {
  LiveFeed feed = testing::FixtureFeed(60.0, "Hovering");
  feed.health.tracker_ok = false;
  feed.health.tracker = "lost";
  const json health = json::parse(HealthJson(feed));
  EXPECT_DOUBLE_EQ(health["battery"]["ratio"].get<double>(), 0.9);
  std::vector<std::string> names;
  for (const json& c : health["components"]) {
    names.push_back(c["name"]);
    if (c["name"] == "tracker") {
      EXPECT_EQ(c["ok"], false);
      EXPECT_EQ(c["detail"], "lost");
    }
  }
  EXPECT_EQ(names, (std::vector<std::string>{"controller", "gripper", "motion_capture", "tracker",
                                             "driver:imu", "driver:motors"}));
}

// Over a real socket: a client subscribes, publishes operator events and sees the transition,
// the refusals (with status messages) and the state change.
TEST_F(ConsoleMonitorTest, AClientOnLoopbackSteersTheMissionAndSeesItsTransitions) {
  ASSERT_EQ(monitor_->Start(), "");
  engine_.Start();
  TestClient client(monitor_->port());
  client.SendText(
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2},{"id":2,"channelId":3},{"id":3,"channelId":4}]})");
  client.SendText(
      R"({"op":"advertise","channels":[{"id":1,"topic":"/sortie/operator_event","encoding":"json","schemaName":"sortie.OperatorEvent"}]})");

  const auto next_message = [&](std::uint32_t subscription) -> json {
    const auto frame = client.NextWhere(
        [&](const ReceivedFrame& f) {
          std::string error;
          const auto data = DecodeMessageData(f.data, &error);
          return f.binary && data && data->subscription_id == subscription;
        },
        kWait);
    if (!frame) return json();
    std::string error;
    return json::parse(DecodeMessageData(frame->data, &error)->payload);
  };
  const auto next_status = [&]() -> json {
    const auto frame = client.NextWhere(
        [](const ReceivedFrame& f) { return !f.binary && json::parse(f.data)["op"] == "status"; },
        kWait);
    return frame ? json::parse(frame->data) : json();
  };

  EXPECT_EQ(next_message(1)["state"], "Landed");  // latched: the state at subscription
  client.SendBinary(EncodeClientMessageData(1, R"({"event":"Takeoff"})"));
  json status = next_status();
  EXPECT_EQ(status["level"], 2);
  EXPECT_EQ(status["message"], "refused: no valid access token (the console prints it at start)");
  client.SendBinary(EncodeClientMessageData(1, R"({"event":"Takeoff","token":"secret"})"));
  status = next_status();
  EXPECT_EQ(status["level"], 0);
  TickAt(0.05);
  const json transition = next_message(2);
  EXPECT_EQ(transition["from"], "Landed");
  EXPECT_EQ(transition["event"], "Takeoff");
  EXPECT_EQ(transition["to"], "TakingOff");
  const json state = next_message(1);
  EXPECT_EQ(state["state"], "TakingOff");
  EXPECT_EQ(state["parents"], json::array({"flying"}));
  const json rejection = next_message(3);
  EXPECT_EQ(rejection["kind"], "refused");
  EXPECT_EQ(rejection["event"], "Takeoff");
  EXPECT_EQ(rejection["reason"], "no valid access token (the console prints it at start)");
}

TEST_F(ConsoleMonitorTest, FeedsArePublishedAtTheFeedPeriodOfMissionTime) {
  ASSERT_EQ(monitor_->Start(), "");
  TestClient client(monitor_->port());
  client.SendText(R"({"op":"subscribe","subscriptions":[{"id":6,"channelId":7}]})");
  // Wait until the subscription is in place before publishing.
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (monitor_->server().clients().empty() ||
         monitor_->server().clients()[0].subscriptions == 0) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline);
    std::this_thread::sleep_for(milliseconds(5));
  }
  for (int tick = 0; tick <= 10; ++tick) {  // 20 Hz for 0.5 s; the period is 0.05 s
    monitor_->PublishFeed(testing::FixtureFeed(tick * 0.025, "Landed"));
  }
  std::vector<double> times;
  while (times.empty() || times.back() < 0.25 - 1e-9) {
    const auto frame = client.Next(kWait);
    ASSERT_TRUE(frame);
    std::string error;
    const auto data = DecodeMessageData(frame->data, &error);
    if (frame->binary && data) times.push_back(json::parse(data->payload)["time"].get<double>());
  }
  ASSERT_EQ(times.size(), 6u);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(times[i], 0.05 * i, 1e-12);
}

}  // namespace
}  // namespace sortie::console
