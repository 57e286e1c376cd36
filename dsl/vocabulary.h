// The vocabulary a mission may use: every action, guard and internal action with its typed
// signature. dsl/ knows behaviours only through this; the robot's vocabulary is declared in app/.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dsl/mission_model.h"

namespace sortie::dsl {

enum class BehaviourKind {
  kAction,          // run on entry/exit or as a transition action
  kGuard,           // a condition on a transition row
  kInternalAction,  // polled each tick in a state: `while NAME(...) => Event`
};

struct BehaviourSignature {
  std::string name;
  BehaviourKind kind = BehaviourKind::kAction;
  std::vector<Parameter> parameters;
  std::string summary;  // one line, shown in hints and docs
  // An action that starts something whose outcome a state waits for (take-off, a position goal,
  // a grasp): a state whose entry runs one should have a timeout (lint).
  bool waits_for_outcome = false;
};

// An ordered set of signatures, looked up by name. Indices are stable once added: they are the
// `behaviour` ids stored in BehaviourCall.
class Vocabulary {
 public:
  // Adds a signature and returns its id. Adding a name twice is a programming error (aborts).
  int Add(BehaviourSignature signature);

  // -1 if absent.
  int Find(const std::string& name) const;
  const BehaviourSignature& Get(int id) const { return signatures_.at(static_cast<size_t>(id)); }
  const std::vector<BehaviourSignature>& All() const { return signatures_; }
  std::size_t size() const { return signatures_.size(); }

 private:
  std::vector<BehaviourSignature> signatures_;
  std::map<std::string, int, std::less<>> by_name_;
};

}  // namespace sortie::dsl
