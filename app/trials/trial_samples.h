// TrialSamples: a trial's recorded time series (issue 21), as `sortie run --samples RATE` keeps
// them and the trial database stores them (docs/database.md, table `trial_samples`).
//
// A trial has one sample every 1/rate s of simulated time, from its first control period to its
// end. Its samples are grouped in channels ("pose", "command", ...); a channel has named fields
// ("x:m", unit after the colon, "" for a plain number or a 0/1 flag) and one value per field and
// sample. Values are float32 (float64 for the time channel), so a channel is compact: it is kept
// column by column (all samples of the first field, then the second, ...), little-endian, and
// the database stores that byte string compressed with zlib (one BLOB per trial and channel).
//
// Equality is bitwise (a NaN equals the same NaN): replay compares samples bit for bit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sortie::app {

// The default of `sortie run --samples` (Hz of simulated time).
inline constexpr double kDefaultSampleRateHz = 50.0;

struct SampleChannel {
  enum class Type { kFloat32, kFloat64 };
  std::string name;  // "time", "pose", "reference", ...
  Type type = Type::kFloat32;
  std::vector<std::string> fields;  // "name:unit", e.g. "x:m", "yaw:rad", "contact:"
  std::int64_t count = 0;           // samples
  std::string data;                 // column-major little-endian values, uncompressed

  std::size_t value_bytes() const { return type == Type::kFloat64 ? 8 : 4; }
  // The value of `field` in sample `sample` (both in range; checked).
  double At(std::size_t field, std::int64_t sample) const;
  // Index of the field whose name (before the colon) is `name`; nullopt if none.
  std::optional<std::size_t> FindField(std::string_view field_name) const;

  friend bool operator==(const SampleChannel&, const SampleChannel&) = default;
};

struct TrialSamples {
  double rate_hz = 0.0;                 // 0: none were recorded
  std::vector<SampleChannel> channels;  // "time" first (float64, field "t:s")

  bool empty() const { return channels.empty(); }
  const SampleChannel* Find(std::string_view name) const;
  std::int64_t count() const { return channels.empty() ? 0 : channels.front().count; }

  friend bool operator==(const TrialSamples&, const TrialSamples&) = default;
};

// Builds a channel sample by sample (row by row), then lays it out column-major.
class SampleChannelBuilder {
 public:
  SampleChannelBuilder(std::string name, SampleChannel::Type type, std::vector<std::string> fields);
  // One sample: exactly fields.size() values (checked).
  void Add(const std::vector<double>& values);
  SampleChannel Build() const;

 private:
  SampleChannel channel_;
  std::vector<std::vector<double>> columns_;
};

// "x:m" -> "x"; "x:m" -> "m" ("" when there is no colon).
std::string_view FieldName(std::string_view field);
std::string_view FieldUnit(std::string_view field);

// zlib compression of a channel's data for the database, and back. Decompress throws
// std::runtime_error for data that is not zlib or does not have `expected_size` bytes.
std::string CompressSampleData(std::string_view data);
std::string DecompressSampleData(std::string_view compressed, std::size_t expected_size);

// The first place where two recordings differ, for replay's report; nullopt when identical.
struct SampleDivergence {
  double time = 0.0;  // s, from the stored time channel (NaN if not known)
  std::string channel;
  std::string field;  // "" when the channels differ in shape (fields, count, presence)
  std::int64_t sample = -1;
  std::string stored, replayed;  // the two values (or shapes) as text
};
std::optional<SampleDivergence> FirstSampleDivergence(const TrialSamples& stored,
                                                      const TrialSamples& replayed);

}  // namespace sortie::app
