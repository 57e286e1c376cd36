#include "app/console/console_monitor.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "app/console/console_page.h"
#include "dsl/dot_export.h"
#include "dsl/event_script.h"
#include "dsl/text_trace_sink.h"

namespace sortie::console {

namespace {

using dsl::TraceRecord;
using nlohmann::json;

std::uint64_t Nanoseconds(double seconds) {
  return seconds <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

const char* UnitOf(dsl::Dimension dimension) {
  switch (dimension) {
    case dsl::Dimension::kNone:
      return "";
    case dsl::Dimension::kLength:
      return "m";
    case dsl::Dimension::kTime:
      return "s";
    case dsl::Dimension::kFrequency:
      return "Hz";
    case dsl::Dimension::kRatio:
      return "%";
    case dsl::Dimension::kAngle:
      return "deg";
    case dsl::Dimension::kSpeed:
      return "m/s";
    case dsl::Dimension::kAngularSpeed:
      return "rad/s";
  }
  return "";
}

const char* TypeName(dsl::ValueType type) {
  switch (type) {
    case dsl::ValueType::kNumber:
      return "number";
    case dsl::ValueType::kInteger:
      return "integer";
    case dsl::ValueType::kBoolean:
      return "boolean";
    case dsl::ValueType::kString:
      return "string";
  }
  return "?";
}

json ArgumentsJson(const std::vector<dsl::Value>& arguments) {
  json out = json::array();
  for (const dsl::Value& value : arguments) out.push_back(dsl::FormatValue(value));
  return out;
}

// A JSON Schema object with the given required properties (types only; enough for Foxglove's
// panels and for a reader of the advertisement).
std::string ObjectSchema(const json& properties) {
  json required = json::array();
  for (const auto& [name, schema] : properties.items()) required.push_back(name);
  return json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"type", "object"},
              {"properties", properties},
              {"required", required}}
      .dump();
}

json Type(const char* type) { return json{{"type", type}}; }
json ArrayOf(const json& items) { return json{{"type", "array"}, {"items", items}}; }

json Vector3Schema() {
  return json{
      {"type", "object"},
      {"properties", {{"x", Type("number")}, {"y", Type("number")}, {"z", Type("number")}}}};
}

json PoseSchema() {
  return json{{"type", "object"},
              {"properties",
               {{"x", Type("number")},
                {"y", Type("number")},
                {"z", Type("number")},
                {"yaw", Type("number")}}}};
}

json PoseValue(const Pose& pose) {
  return json{{"x", pose.x}, {"y", pose.y}, {"z", pose.z}, {"yaw", pose.yaw}};
}

json FoxglovePose(const Pose& pose) {
  return json{
      {"position", {{"x", pose.x}, {"y", pose.y}, {"z", pose.z}}},
      {"orientation",
       {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(pose.yaw / 2.0)}, {"w", std::cos(pose.yaw / 2.0)}}}};
}

json FoxgloveTime(double seconds) {
  const std::uint64_t ns = Nanoseconds(seconds);
  return json{{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}};
}

}  // namespace

std::string RandomAccessToken() {
  std::random_device device;
  std::string token;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(device()));
    token += part;
  }
  return token;
}

std::vector<ChannelSpec> ConsoleChannels() {
  const json parameter = {
      {"type", "object"},
      {"properties",
       {{"name", Type("string")}, {"type", Type("string")}, {"unit", Type("string")}}}};
  const json time = Type("number");
  return {
      {kMissionChannel, "/sortie/mission", "sortie.Mission",
       ObjectSchema({{"name", Type("string")},
                     {"initial", Type("string")},
                     {"states", ArrayOf({{"type", "object"},
                                         {"properties",
                                          {{"name", Type("string")},
                                           {"groups", ArrayOf(Type("string"))},
                                           {"final", Type("boolean")},
                                           {"safe", Type("boolean")}}}})},
                     {"events", ArrayOf({{"type", "object"},
                                         {"properties",
                                          {{"name", Type("string")},
                                           {"operator", Type("boolean")},
                                           {"abort", Type("boolean")},
                                           {"parameters", ArrayOf(parameter)}}}})},
                     {"operator_topic", Type("string")}}),
       true},
      {kStateChannel, "/sortie/state", "sortie.ActiveState",
       ObjectSchema({{"time", time},
                     {"sequence", Type("integer")},
                     {"state", Type("string")},
                     {"parents", ArrayOf(Type("string"))},
                     {"final", Type("boolean")},
                     {"safe", Type("boolean")}}),
       true},
      {kTransitionChannel, "/sortie/transition", "sortie.Transition",
       ObjectSchema({{"time", time},
                     {"sequence", Type("integer")},
                     {"kind", Type("string")},
                     {"from", Type("string")},
                     {"event", Type("string")},
                     {"arguments", ArrayOf(Type("string"))},
                     {"to", Type("string")},
                     {"row", Type("integer")}}),
       false},
      {kRejectionChannel, "/sortie/rejection", "sortie.Rejection",
       ObjectSchema({{"time", time},
                     {"sequence", Type("integer")},
                     {"kind", Type("string")},
                     {"state", Type("string")},
                     {"event", Type("string")},
                     {"reason", Type("string")}}),
       false},
      {kTraceChannel, "/sortie/trace", "sortie.TraceLine",
       ObjectSchema({{"time", time},
                     {"sequence", Type("integer")},
                     {"kind", Type("string")},
                     {"line", Type("string")}}),
       false},
      {kHealthChannel, "/sortie/health", "sortie.Health",
       ObjectSchema({{"time", time},
                     {"battery",
                      {{"type", "object"},
                       {"properties", {{"ratio", Type("number")}, {"voltage", Type("number")}}}}},
                     {"components", ArrayOf({{"type", "object"},
                                             {"properties",
                                              {{"name", Type("string")},
                                               {"ok", Type("boolean")},
                                               {"detail", Type("string")}}}})}}),
       true},
      {kPoseChannel, "/sortie/pose", "sortie.PoseReferenceCommand",
       ObjectSchema({{"time", time},
                     {"pose", PoseSchema()},
                     {"reference", PoseSchema()},
                     {"command", ArrayOf({{"type", "object"},
                                          {"properties",
                                           {{"name", Type("string")},
                                            {"value", Type("number")},
                                            {"unit", Type("string")}}}})}}),
       false},
      {kSceneChannel, "/sortie/scene", "foxglove.SceneUpdate",
       ObjectSchema(
           {{"deletions", ArrayOf(Type("object"))},
            {"entities",
             ArrayOf({{"type", "object"},
                      {"properties",
                       {{"id", Type("string")},
                        {"frame_id", Type("string")},
                        {"cubes", ArrayOf({{"type", "object"},
                                           {"properties", {{"size", Vector3Schema()}}}})}}}})}}),
       true},
  };
}

std::string MissionJson(const dsl::MissionModel& model) {
  json states = json::array();
  for (const dsl::State& state : model.states) {
    json groups = json::array();
    for (int group : state.groups) groups.push_back(model.groups[group].name);
    states.push_back({{"name", state.name},
                      {"groups", groups},
                      {"final", state.is_final},
                      {"safe", state.is_safe}});
  }
  json events = json::array();
  for (const dsl::Event& event : model.events) {
    json parameters = json::array();
    for (const dsl::Parameter& parameter : event.parameters) {
      parameters.push_back({{"name", parameter.name},
                            {"type", TypeName(parameter.type)},
                            {"unit", UnitOf(parameter.dimension)}});
    }
    events.push_back({{"name", event.name},
                      {"operator", event.operator_event},
                      {"abort", event.abort_event},
                      {"parameters", parameters}});
  }
  const std::string initial =
      model.initial_state >= 0 ? model.states[model.initial_state].name : std::string();
  return json{{"name", model.name},
              {"initial", initial},
              {"states", states},
              {"events", events},
              {"operator_topic", kOperatorEventTopic}}
      .dump();
}

std::string StateJson(const dsl::MissionModel& model, const std::string& state, double time,
                      std::uint64_t sequence) {
  json parents = json::array();
  bool final_state = false, safe = false;
  if (const int index = model.FindState(state); index >= 0) {
    for (int group : model.states[index].groups) parents.push_back(model.groups[group].name);
    final_state = model.states[index].is_final;
    safe = model.states[index].is_safe;
  }
  return json{{"time", time},       {"sequence", sequence}, {"state", state},
              {"parents", parents}, {"final", final_state}, {"safe", safe}}
      .dump();
}

std::string HealthJson(const LiveFeed& feed) {
  const HealthReport& health = feed.health;
  json components = json::array();
  components.push_back(
      {{"name", "controller"}, {"ok", health.controller_ok}, {"detail", health.controller}});
  components.push_back(
      {{"name", "gripper"}, {"ok", health.gripper_ok}, {"detail", health.gripper}});
  components.push_back({{"name", "motion_capture"},
                        {"ok", health.motion_capture_ok},
                        {"detail", health.motion_capture_ok ? "ok" : "lost"}});
  components.push_back(
      {{"name", "tracker"}, {"ok", health.tracker_ok}, {"detail", health.tracker}});
  for (const ComponentHealth& driver : health.drivers) {
    components.push_back({{"name", driver.name}, {"ok", driver.ok}, {"detail", driver.detail}});
  }
  return json{{"time", feed.time},
              {"battery", {{"ratio", health.battery_ratio}, {"voltage", health.battery_voltage}}},
              {"components", components}}
      .dump();
}

std::string PoseJson(const LiveFeed& feed) {
  json command = json::array();
  for (const CommandComponent& component : feed.command) {
    command.push_back(
        {{"name", component.name}, {"value", component.value}, {"unit", component.unit}});
  }
  return json{{"time", feed.time},
              {"pose", PoseValue(feed.pose)},
              {"reference", PoseValue(feed.reference)},
              {"command", command}}
      .dump();
}

std::string SceneUpdateJson(const LiveFeed& feed) {
  json entities = json::array();
  for (const SceneObject& object : feed.scene) {
    json color;
    switch (object.kind) {
      case SceneObject::Kind::kRobot:
        color = {{"r", 0.1}, {"g", 0.4}, {"b", 0.9}, {"a", 1.0}};
        break;
      case SceneObject::Kind::kPackage:
        color = {{"r", 0.85}, {"g", 0.55}, {"b", 0.2}, {"a", 1.0}};
        break;
      case SceneObject::Kind::kSlot:
        color = {{"r", 0.5}, {"g", 0.5}, {"b", 0.5}, {"a", 0.4}};
        break;
    }
    const json pose = FoxglovePose(object.pose);
    json texts = json::array();
    if (!object.label.empty()) {
      Pose above = object.pose;
      above.z += object.size_z;
      texts.push_back({{"pose", FoxglovePose(above)},
                       {"billboard", true},
                       {"font_size", 12.0},
                       {"scale_invariant", true},
                       {"color", {{"r", 1.0}, {"g", 1.0}, {"b", 1.0}, {"a", 1.0}}},
                       {"text", object.label}});
    }
    entities.push_back(
        {{"timestamp", FoxgloveTime(feed.time)},
         {"frame_id", "world"},
         {"id", object.id},
         {"lifetime", {{"sec", 0}, {"nsec", 0}}},
         {"frame_locked", false},
         {"metadata",
          json::array({{{"key", "kind"},
                        {"value", object.kind == SceneObject::Kind::kRobot     ? "robot"
                                  : object.kind == SceneObject::Kind::kPackage ? "package"
                                                                               : "slot"}}})},
         {"arrows", json::array()},
         {"cubes",
          json::array(
              {{{"pose", pose},
                {"size", {{"x", object.size_x}, {"y", object.size_y}, {"z", object.size_z}}},
                {"color", color}}})},
         {"spheres", json::array()},
         {"cylinders", json::array()},
         {"lines", json::array()},
         {"triangles", json::array()},
         {"texts", texts},
         {"models", json::array()}});
  }
  return json{{"deletions", json::array()}, {"entities", entities}}.dump();
}

ConsoleMonitor::ConsoleMonitor(dsl::Engine& engine, ConsoleOptions options)
    : engine_(engine), options_(std::move(options)) {
  token_ = options_.token.empty() ? RandomAccessToken() : options_.token;
  ServerOptions server = options_.server;
  server.assets.push_back({"/", "text/html; charset=utf-8", std::string(ConsolePageHtml())});
  server.assets.push_back(
      {"/console.js", "text/javascript; charset=utf-8", std::string(ConsolePageScript())});
  server.assets.push_back({"/machine.svg", "image/svg+xml", options_.machine_svg});
  server_ = std::make_unique<ConsoleServer>(
      std::move(server), ConsoleChannels(),
      [this](std::uint64_t client, const ClientChannel& channel, const std::string& payload) {
        std::string refusal;
        if (channel.topic != kOperatorEventTopic) {
          refusal =
              "client channel '" + channel.topic + "' is not " + std::string(kOperatorEventTopic);
        } else {
          refusal = HandleOperatorEvent(payload);
        }
        if (refusal.empty()) {
          server_->SendStatus(client, 0, "operator event accepted");
        } else {
          server_->SendStatus(client, 2, "refused: " + refusal);
        }
      });
  server_->Publish(kMissionChannel, 0, MissionJson(engine_.model()));
}

ConsoleMonitor::~ConsoleMonitor() { Stop(); }

std::string ConsoleMonitor::Start() { return server_->Start(); }
void ConsoleMonitor::Stop() { server_->Stop(); }

std::string ConsoleMonitor::Url() const {
  return "http://" + options_.server.address + ":" + std::to_string(server_->port()) +
         "/?token=" + token_;
}

void ConsoleMonitor::Record(const TraceRecord& record) {
  const std::uint64_t stamp = Nanoseconds(record.time);
  const std::string event = record.event;
  json trace = {{"time", record.time},
                {"sequence", record.sequence},
                {"kind", dsl::TraceKindName(record.kind)},
                {"line", dsl::FormatTraceRecord(record)}};
  server_->Publish(kTraceChannel, stamp, trace.dump());
  const dsl::MissionModel& model = engine_.model();
  switch (record.kind) {
    case TraceRecord::Kind::kFired:
    case TraceRecord::Kind::kRetryExhausted:
      server_->Publish(kTransitionChannel, stamp,
                       json{{"time", record.time},
                            {"sequence", record.sequence},
                            {"kind", dsl::TraceKindName(record.kind)},
                            {"from", record.from},
                            {"event", event},
                            {"arguments", ArgumentsJson(record.event_arguments)},
                            {"to", record.to},
                            {"row", record.transition}}
                           .dump());
      if (!record.to.empty()) {
        server_->Publish(kStateChannel, stamp,
                         StateJson(model, record.to, record.time, record.sequence));
      }
      break;
    case TraceRecord::Kind::kRejected:
    case TraceRecord::Kind::kOperatorRefused:
      server_->Publish(kRejectionChannel, stamp,
                       json{{"time", record.time},
                            {"sequence", record.sequence},
                            {"kind", dsl::TraceKindName(record.kind)},
                            {"state", record.from.empty() ? engine_.state_name() : record.from},
                            {"event", event},
                            {"reason", record.reason}}
                           .dump());
      break;
    case TraceRecord::Kind::kNote:
      if (record.event == "started" && !record.to.empty()) {
        server_->Publish(kStateChannel, stamp,
                         StateJson(model, record.to, record.time, record.sequence));
      }
      break;
    case TraceRecord::Kind::kFinal:
      if (!record.to.empty()) {
        server_->Publish(kStateChannel, stamp,
                         StateJson(model, record.to, record.time, record.sequence));
      }
      break;
    case TraceRecord::Kind::kInternalAction:
    case TraceRecord::Kind::kTimeout:
      break;
  }
}

void ConsoleMonitor::PublishFeed(const LiveFeed& feed) {
  // A nanosecond of slack: ticks of 1/f s must not miss a period of k/f s by rounding.
  if (feed.time + 1e-9 < next_feed_time_) return;
  next_feed_time_ = feed.time + options_.feed_period;
  const std::uint64_t stamp = Nanoseconds(feed.time);
  server_->Publish(kHealthChannel, stamp, HealthJson(feed));
  server_->Publish(kPoseChannel, stamp, PoseJson(feed));
  server_->Publish(kSceneChannel, stamp, SceneUpdateJson(feed));
}

std::string ConsoleMonitor::HandleOperatorEvent(std::string_view payload) {
  const json message = json::parse(payload, nullptr, /*allow_exceptions=*/false);
  std::string name = "?";
  const auto refuse = [&](std::string reason) {
    engine_.RefuseOperatorEvent(name, reason);
    return reason;
  };
  if (message.is_discarded() || !message.is_object()) {
    return refuse("operator event message is not a JSON object");
  }
  if (const auto it = message.find("event"); it != message.end() && it->is_string()) {
    name = it->get<std::string>();
  } else {
    return refuse("operator event message has no string field 'event'");
  }
  const auto token = message.find("token");
  if (token == message.end() || !token->is_string() || token->get<std::string>() != token_) {
    return refuse("no valid access token (the console prints it at start)");
  }
  const int index = engine_.model().FindEvent(name);
  if (index >= 0 && !engine_.model().events[index].operator_event) {
    return refuse("'" + name + "' is not an operator event of mission " + engine_.model().name);
  }
  dsl::EventCall call;
  call.name = name;
  if (const auto arguments = message.find("arguments"); arguments != message.end()) {
    if (!arguments->is_object()) return refuse("'arguments' must be an object of name: value");
    for (const auto& [parameter, value] : arguments->items()) {
      std::string literal;
      if (value.is_string()) {
        literal = value.get<std::string>();
      } else if (value.is_boolean() || value.is_number()) {
        literal = value.dump();
      } else {
        return refuse("argument '" + parameter + "' must be a literal such as \"1.5 m\"");
      }
      std::string error;
      const std::optional<dsl::Value> parsed = dsl::ParseLiteral(literal, &error);
      if (!parsed) return refuse("argument '" + parameter + "': " + error);
      call.arguments.emplace_back(parameter, *parsed);
    }
  }
  int event = -1;
  std::vector<dsl::Value> values;
  if (std::string refusal = dsl::ResolveEventCall(engine_.model(), call, &event, &values);
      !refusal.empty()) {
    return refuse(refusal);
  }
  engine_.Post(event, std::move(values));
  return "";
}

}  // namespace sortie::console
