// A BehaviourHost whose behaviours do what a script says: guards pass or block, internal actions
// fire (always, once, or never) with given event arguments, actions are only logged. It is the
// host of `sortie test` scenarios and of the engine tests.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dsl/behaviour_host.h"

namespace sortie::dsl {

class ScriptedHost final : public BehaviourHost {
 public:
  enum class Firing { kIdle, kAlways, kOnce };

  // Every guard call of this name returns `passes` from now on. Unscripted guards pass.
  void SetGuard(const std::string& name, bool passes) { guards_[name] = passes; }
  // Internal actions of this name fire as told. Unscripted internal actions stay idle.
  void SetInternal(const std::string& name, Firing firing, std::vector<Value> arguments = {}) {
    internals_[name] = Internal{firing, std::move(arguments)};
  }

  // Every behaviour call in order: "action NAME", "guard NAME=pass|fail", "poll NAME=fire|idle".
  const std::vector<std::string>& log() const { return log_; }
  void ClearLog() { log_.clear(); }
  // How many times an action of this name ran.
  int ActionCount(const std::string& name) const {
    const auto it = action_counts_.find(name);
    return it == action_counts_.end() ? 0 : it->second;
  }

  void RunAction(const BehaviourCall& call, EventArguments) override {
    log_.push_back("action " + call.name);
    ++action_counts_[call.name];
  }
  bool EvaluateGuard(const BehaviourCall& call, EventArguments) override {
    const auto it = guards_.find(call.name);
    const bool passes = it == guards_.end() ? true : it->second;
    log_.push_back("guard " + call.name + (passes ? "=pass" : "=fail"));
    return passes;
  }
  bool PollInternalAction(const BehaviourCall& call, double,
                          std::vector<Value>& event_arguments) override {
    auto it = internals_.find(call.name);
    const bool fires = it != internals_.end() && it->second.firing != Firing::kIdle;
    log_.push_back("poll " + call.name + (fires ? "=fire" : "=idle"));
    if (!fires) return false;
    event_arguments = it->second.arguments;
    if (it->second.firing == Firing::kOnce) it->second.firing = Firing::kIdle;
    return true;
  }

 private:
  struct Internal {
    Firing firing = Firing::kIdle;
    std::vector<Value> arguments;
  };
  std::map<std::string, bool, std::less<>> guards_;
  std::map<std::string, Internal, std::less<>> internals_;
  std::map<std::string, int, std::less<>> action_counts_;
  std::vector<std::string> log_;
};

}  // namespace sortie::dsl
