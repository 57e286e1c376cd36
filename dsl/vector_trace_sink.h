// A trace sink that keeps every record in memory, for tests, scenarios and the differential test.
#pragma once

#include <vector>

#include "dsl/trace.h"

namespace sortie::dsl {

class VectorTraceSink final : public TraceSink {
 public:
  void Record(const TraceRecord& record) override { records_.push_back(record); }
  const std::vector<TraceRecord>& records() const { return records_; }
  void Clear() { records_.clear(); }

 private:
  std::vector<TraceRecord> records_;
};

}  // namespace sortie::dsl
