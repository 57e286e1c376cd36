// `sortie run --monitor [ADDR:]PORT`: the live console (app/console) of a simulated trial. Fills
// the console's LiveFeed from the robot system and the simulated hardware after each tick.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "app/console/console_monitor.h"
#include "app/trials/trial_watcher.h"
#include "dsl/vocabulary.h"

namespace sortie::app {

// "8765" or "ADDR:8765"; nullopt with `error` for anything else.
struct MonitorAddress {
  std::string address = "127.0.0.1";
  std::uint16_t port = 0;
};
std::optional<MonitorAddress> ParseMonitorAddress(const std::string& text, std::string* error);

class ConsoleWatcher final : public TrialWatcher {
 public:
  // `out` receives the console's URL (with the token) when it starts serving.
  ConsoleWatcher(MonitorAddress address, const dsl::MissionModel& model,
                 const dsl::Vocabulary& vocabulary, std::ostream& out, std::ostream& err);
  // Throws std::invalid_argument when the console cannot listen (port in use, ...).
  void Attach(dsl::Engine& engine) override;
  void OnTick(const TrialTick& tick) override;
  // "" or why the console could not start (after Attach).
  const std::string& error() const { return error_; }

 private:
  MonitorAddress address_;
  std::string machine_svg_;
  std::ostream& out_;
  std::ostream& err_;
  std::unique_ptr<console::ConsoleMonitor> monitor_;
  std::string error_;
};

}  // namespace sortie::app
