#include "dsl/text_trace_sink.h"

#include <cstdio>
#include <ostream>

#include "dsl/dot_export.h"

namespace sortie::dsl {

namespace {

std::string Arguments(const std::vector<Value>& arguments) {
  if (arguments.empty()) return "";
  std::string text = "(";
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    if (i > 0) text += ", ";
    text += FormatValue(arguments[i]);
  }
  return text + ")";
}

}  // namespace

const char* TraceKindName(TraceRecord::Kind kind) {
  switch (kind) {
    case TraceRecord::Kind::kFired:
      return "fired";
    case TraceRecord::Kind::kRejected:
      return "rejected";
    case TraceRecord::Kind::kInternalAction:
      return "internal";
    case TraceRecord::Kind::kTimeout:
      return "timeout";
    case TraceRecord::Kind::kRetryExhausted:
      return "retry-exhausted";
    case TraceRecord::Kind::kOperatorRefused:
      return "refused";
    case TraceRecord::Kind::kFinal:
      return "final";
    case TraceRecord::Kind::kNote:
      return "note";
  }
  return "?";
}

std::string FormatTraceRecord(const TraceRecord& record) {
  char head[64];
  std::snprintf(head, sizeof head, "#%llu t=%.3f ",
                static_cast<unsigned long long>(record.sequence), record.time);
  std::string line = head;
  line += TraceKindName(record.kind);
  line += ' ';
  const std::string event = record.event + Arguments(record.event_arguments);
  switch (record.kind) {
    case TraceRecord::Kind::kFired:
    case TraceRecord::Kind::kRetryExhausted:
      line += record.from + " --" + event + "--> " + record.to;
      break;
    case TraceRecord::Kind::kRejected:
      line += event + " in " + record.from + ": " + record.reason;
      break;
    case TraceRecord::Kind::kInternalAction:
      line += record.detail + " in " + record.from + " => " + event;
      break;
    case TraceRecord::Kind::kTimeout:
      line += record.detail + " in " + record.from + " => " + event;
      break;
    case TraceRecord::Kind::kOperatorRefused:
      line += event + ": " + record.reason;
      break;
    case TraceRecord::Kind::kFinal:
      line += record.to;
      break;
    case TraceRecord::Kind::kNote:
      line += record.event + " = " + record.detail;
      break;
  }
  if (!record.guards.empty()) {
    line += " [";
    for (std::size_t i = 0; i < record.guards.size(); ++i) {
      if (i > 0) line += ", ";
      line += record.guards[i].call + (record.guards[i].passed ? "=pass" : "=fail");
    }
    line += "]";
  }
  if (record.transition >= 0) line += " (row " + std::to_string(record.transition) + ")";
  if (!record.detail.empty() && (record.kind == TraceRecord::Kind::kFired ||
                                 record.kind == TraceRecord::Kind::kRetryExhausted)) {
    line += " " + record.detail;
  }
  return line;
}

void TextTraceSink::Record(const TraceRecord& record) { out_ << FormatTraceRecord(record) << '\n'; }

}  // namespace sortie::dsl
