// The human-readable trace: one line per record, e.g.
//   #3 t=2.500 fired Landed --Takeoff--> TakingOff [battery_above=pass] (row 0)
//   #4 t=2.520 rejected PositionYaw(x: 1 m, y: 0 m, z: 1 m, yaw: 0 rad) in Landed: no row ...
#pragma once

#include <iosfwd>
#include <string>

#include "dsl/mission_model.h"
#include "dsl/trace.h"

namespace sortie::dsl {

// "fired", "rejected", "internal", "timeout", "retry-exhausted", "refused", "final", "note".
const char* TraceKindName(TraceRecord::Kind kind);

// One line (no newline) describing `record`.
std::string FormatTraceRecord(const TraceRecord& record);

// Writes FormatTraceRecord lines to a stream (not owned; must outlive the sink).
class TextTraceSink final : public TraceSink {
 public:
  explicit TextTraceSink(std::ostream& out) : out_(out) {}
  void Record(const TraceRecord& record) override;

 private:
  std::ostream& out_;
};

}  // namespace sortie::dsl
