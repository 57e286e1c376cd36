#include "app/cli/trial_export.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <memory>
#include <sstream>

#include "app/cli/campaign_content.h"
#include "app/cli/mcap_writer.h"
#include "app/cli/run_support.h"
#include "app/console/console_monitor.h"
#include "dsl/dot_export.h"
#include "dsl/text_trace_sink.h"

namespace sortie::app {

namespace {

using json = nlohmann::json;

std::uint64_t Nanoseconds(double seconds) {
  return seconds <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

// The JSON Schema of a sample channel's messages: "time" and one number per field.
std::string SampleSchema(const SampleChannel& channel) {
  json properties = {{"time", {{"type", "number"}}}};
  json required = json::array({"time"});
  for (const std::string& field : channel.fields) {
    const std::string name(FieldName(field));
    json property = {{"type", {"number", "null"}}};
    if (!FieldUnit(field).empty())
      property["description"] = "unit: " + std::string(FieldUnit(field));
    properties[name] = property;
    required.push_back(name);
  }
  return json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"type", "object"},
              {"properties", properties},
              {"required", required}}
      .dump();
}

// Sample values by channel and field name, for building the console's feed.
class SampleView {
 public:
  explicit SampleView(const TrialSamples& samples) : samples_(samples) {}
  double Get(const char* channel, const char* field, std::int64_t sample) const {
    const SampleChannel* c = samples_.Find(channel);
    if (c == nullptr) return std::nan("");
    const auto f = c->FindField(field);
    return f && sample < c->count ? c->At(*f, sample) : std::nan("");
  }

 private:
  const TrialSamples& samples_;
};

const char* ControllerName(double code) {
  switch (static_cast<int>(code)) {
    case 0:
      return "inactive";
    case 1:
      return "tracking";
    case 2:
      return "converged";
    default:
      return "critical";
  }
}

}  // namespace

TrialExport ExportTrialMcap(const TrialDatabase& database, std::int64_t campaign_id,
                            int trial_index) {
  TrialExport out;
  const CampaignRecord campaign = database.ReadCampaign(campaign_id);
  const std::optional<StoredTrial> stored = database.ReadTrial(campaign_id, trial_index);
  if (!stored) {
    out.error =
        "campaign " + std::to_string(campaign_id) + " has no trial " + std::to_string(trial_index);
    return out;
  }
  if (!campaign.content_recorded) {
    out.error = "campaign " + std::to_string(campaign_id) +
                " did not record its mission by content (database schema " +
                std::to_string(database.schema_version()) + "): nothing to export it with";
    return out;
  }
  std::unique_ptr<MaterializedCampaign> inputs;
  LoadedRun loaded;
  std::ostringstream errors;
  try {
    inputs = std::make_unique<MaterializedCampaign>(database.CampaignFiles(campaign_id));
  } catch (const std::exception& error) {
    out.error = error.what();
    return out;
  }
  dsl::CheckOptions check_options;  // the mission's parameters as the campaign ran them
  ResumedOverrides(database.CampaignParameters(campaign_id), campaign_id, errors, &check_options);
  if (!LoadRun(inputs->PathOf("mission"), inputs->PathOf("world"), inputs->PathOf("faults"), errors,
               &loaded, check_options)) {
    out.error = "the recorded mission no longer loads: " + errors.str();
    return out;
  }
  const dsl::MissionModel& model = *loaded.check.result.model;
  const world::WorldDescription& world = loaded.world;

  McapWriter mcap;
  std::map<std::uint32_t, std::uint16_t> console_channel;  // console id -> MCAP channel id
  std::map<std::uint16_t, std::string> topic_of;
  for (const console::ChannelSpec& spec : console::ConsoleChannels()) {
    const std::uint16_t schema = mcap.AddSchema(spec.schema_name, "jsonschema", spec.schema);
    const std::uint16_t id = mcap.AddChannel(schema, spec.topic, "json");
    console_channel[spec.id] = id;
    topic_of[id] = spec.topic;
  }
  const auto publish = [&](std::uint32_t console_id, double time, const std::string& payload) {
    const std::uint16_t id = console_channel.at(console_id);
    mcap.AddMessage(id, Nanoseconds(time), payload);
    ++out.topic_counts[topic_of[id]];
  };

  publish(console::kMissionChannel, 0.0, console::MissionJson(model));
  std::string state_name;
  for (const dsl::TraceRecord& record : stored->result.trace) {
    publish(console::kTraceChannel, record.time,
            json{{"time", record.time},
                 {"sequence", record.sequence},
                 {"kind", dsl::TraceKindName(record.kind)},
                 {"line", dsl::FormatTraceRecord(record)}}
                .dump());
    json arguments = json::array();
    for (const dsl::Value& value : record.event_arguments) {
      arguments.push_back(dsl::FormatValue(value));
    }
    switch (record.kind) {
      case dsl::TraceRecord::Kind::kFired:
      case dsl::TraceRecord::Kind::kRetryExhausted:
        publish(console::kTransitionChannel, record.time,
                json{{"time", record.time},
                     {"sequence", record.sequence},
                     {"kind", dsl::TraceKindName(record.kind)},
                     {"from", record.from},
                     {"event", record.event},
                     {"arguments", arguments},
                     {"to", record.to},
                     {"row", record.transition}}
                    .dump());
        if (!record.to.empty()) {
          state_name = record.to;
          publish(console::kStateChannel, record.time,
                  console::StateJson(model, record.to, record.time, record.sequence));
        }
        break;
      case dsl::TraceRecord::Kind::kRejected:
      case dsl::TraceRecord::Kind::kOperatorRefused:
        publish(console::kRejectionChannel, record.time,
                json{{"time", record.time},
                     {"sequence", record.sequence},
                     {"kind", dsl::TraceKindName(record.kind)},
                     {"state", record.from.empty() ? state_name : record.from},
                     {"event", record.event},
                     {"reason", record.reason}}
                    .dump());
        break;
      case dsl::TraceRecord::Kind::kNote:
        if (record.event == "started" && !record.to.empty()) {
          state_name = record.to;
          publish(console::kStateChannel, record.time,
                  console::StateJson(model, record.to, record.time, record.sequence));
        }
        break;
      case dsl::TraceRecord::Kind::kFinal:
        if (!record.to.empty()) {
          publish(console::kStateChannel, record.time,
                  console::StateJson(model, record.to, record.time, record.sequence));
        }
        break;
      case dsl::TraceRecord::Kind::kInternalAction:
      case dsl::TraceRecord::Kind::kTimeout:
        break;
    }
  }

  // The samples: their own channels, and the console's feed every feed period.
  const TrialSamples& samples = stored->result.samples;
  const SampleChannel* time = samples.Find("time");
  if (time != nullptr) {
    for (const SampleChannel& channel : samples.channels) {
      if (channel.name == "time") continue;
      const std::uint16_t schema =
          mcap.AddSchema("sortie.Samples." + channel.name, "jsonschema", SampleSchema(channel));
      const std::string topic = "/sortie/samples/" + channel.name;
      const std::uint16_t id = mcap.AddChannel(schema, topic, "json");
      for (std::int64_t k = 0; k < channel.count && k < time->count; ++k) {
        json message = {{"time", time->At(0, k)}};
        for (std::size_t f = 0; f < channel.fields.size(); ++f) {
          const double value = channel.At(f, k);
          message[std::string(FieldName(channel.fields[f]))] =
              std::isfinite(value) ? json(value) : json(nullptr);
        }
        mcap.AddMessage(id, Nanoseconds(time->At(0, k)), message.dump());
        ++out.topic_counts[topic];
      }
    }
    const SampleView v(samples);
    const double feed_period = console::ConsoleOptions{}.feed_period;
    double next_feed = -1e300;
    for (std::int64_t k = 0; k < time->count; ++k) {
      const double t = time->At(0, k);
      if (t + 1e-9 < next_feed) continue;
      next_feed = t + feed_period;
      console::LiveFeed feed;
      feed.time = t;
      feed.pose = {v.Get("pose", "x", k), v.Get("pose", "y", k), v.Get("pose", "z", k),
                   v.Get("pose", "yaw", k)};
      feed.reference = {v.Get("reference", "x", k), v.Get("reference", "y", k),
                        v.Get("reference", "z", k), v.Get("reference", "yaw", k)};
      feed.command = {{"roll", v.Get("command", "roll", k), "rad"},
                      {"pitch", v.Get("command", "pitch", k), "rad"},
                      {"yaw_rate", v.Get("command", "yaw_rate", k), "rad/s"},
                      {"thrust", v.Get("command", "thrust", k), ""},
                      {"thrust_gain", v.Get("estimates", "thrust_gain", k), ""}};
      console::HealthReport& health = feed.health;
      health.battery_ratio = v.Get("health", "battery", k);
      const double controller = v.Get("health", "controller", k);
      health.controller = ControllerName(controller);
      health.controller_ok = static_cast<int>(controller) != 3;
      health.gripper = v.Get("gripper", "contact", k) > 0.5 ? "holding" : "open";
      health.gripper_ok = v.Get("health", "gripper_ok", k) > 0.5;
      health.motion_capture_ok =
          v.Get("health", "mocap_valid", k) > 0.5 && v.Get("health", "mocap_ok", k) > 0.5;
      health.tracker_ok = v.Get("health", "tracker_ok", k) > 0.5;
      health.tracker =
          v.Get("health", "marker_in_view", k) > 0.5 ? "tracking" : "no marker in view";
      for (const char* driver : {"autopilot", "arm", "gripper", "mocap", "tracker"}) {
        const bool ok = v.Get("health", (std::string(driver) + "_ok").c_str(), k) > 0.5;
        health.drivers.push_back(
            {std::string("driver:") + (std::string(driver) == "mocap" ? "motion_capture" : driver),
             ok, ok ? "ok" : "not ok"});
      }
      feed.scene.push_back(
          {console::SceneObject::Kind::kRobot, "robot", feed.pose, 0.6, 0.6, 0.15, ""});
      for (const world::Package& package : world.packages) {
        const std::string p = package.name;
        feed.scene.push_back(
            {console::SceneObject::Kind::kPackage,
             p,
             {v.Get("packages", (p + ".x").c_str(), k), v.Get("packages", (p + ".y").c_str(), k),
              v.Get("packages", (p + ".z").c_str(), k), v.Get("packages", (p + ".yaw").c_str(), k)},
             package.size.x(),
             package.size.y(),
             package.size.z(),
             ""});
      }
      for (const world::Slot& slot : world.slots) {
        const Eigen::Matrix3d r = slot.pose.rotation();
        feed.scene.push_back({console::SceneObject::Kind::kSlot,
                              slot.name,
                              {slot.pose.translation().x(), slot.pose.translation().y(),
                               slot.pose.translation().z(), std::atan2(r(1, 0), r(0, 0))},
                              slot.footprint.x(),
                              slot.footprint.y(),
                              0.02,
                              ""});
      }
      publish(console::kHealthChannel, t, console::HealthJson(feed));
      publish(console::kPoseChannel, t, console::PoseJson(feed));
      publish(console::kSceneChannel, t, console::SceneUpdateJson(feed));
    }
  }
  out.mcap = mcap.Finish();
  return out;
}

}  // namespace sortie::app
