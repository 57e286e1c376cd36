#include "dsl/vocabulary.h"

#include <cstdio>
#include <cstdlib>

#include "base/check.h"

namespace sortie::dsl {

int Vocabulary::Add(BehaviourSignature signature) {
  SORTIE_CHECK(by_name_.count(signature.name) == 0,
               "behaviour '" + signature.name + "' declared twice in a vocabulary");
  const int id = static_cast<int>(signatures_.size());
  by_name_.emplace(signature.name, id);
  signatures_.push_back(std::move(signature));
  return id;
}

int Vocabulary::Find(const std::string& name) const {
  const auto it = by_name_.find(name);
  return it == by_name_.end() ? -1 : it->second;
}

}  // namespace sortie::dsl
