#include "app/trials/trial_samples.h"

#include <zlib.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "base/check.h"

namespace sortie::app {

namespace {

static_assert(std::endian::native == std::endian::little,
              "sample data is stored little-endian; a big-endian build needs byte swaps here");

std::string ShortestText(double value) {
  std::array<char, 32> buffer;
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return error == std::errc() ? std::string(buffer.data(), end) : std::string("?");
}

// A float32 value in its own shortest form ("0.21", not the double 0.2099999...).
std::string ValueText(double value, SampleChannel::Type type) {
  if (type == SampleChannel::Type::kFloat64) return ShortestText(value);
  std::array<char, 32> buffer;
  const auto [end, error] =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), static_cast<float>(value));
  return error == std::errc() ? std::string(buffer.data(), end) : std::string("?");
}

}  // namespace

double SampleChannel::At(std::size_t field, std::int64_t sample) const {
  SORTIE_CHECK(field < fields.size() && sample >= 0 && sample < count,
               "SampleChannel::At out of range");
  const std::size_t offset =
      (field * static_cast<std::size_t>(count) + static_cast<std::size_t>(sample)) * value_bytes();
  SORTIE_CHECK(offset + value_bytes() <= data.size(), "SampleChannel data shorter than its shape");
  if (type == Type::kFloat64) {
    double value;
    std::memcpy(&value, data.data() + offset, sizeof value);
    return value;
  }
  float value;
  std::memcpy(&value, data.data() + offset, sizeof value);
  return value;
}

std::optional<std::size_t> SampleChannel::FindField(std::string_view field_name) const {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (FieldName(fields[i]) == field_name) return i;
  }
  return std::nullopt;
}

const SampleChannel* TrialSamples::Find(std::string_view name) const {
  for (const SampleChannel& channel : channels) {
    if (channel.name == name) return &channel;
  }
  return nullptr;
}

SampleChannelBuilder::SampleChannelBuilder(std::string name, SampleChannel::Type type,
                                           std::vector<std::string> fields) {
  channel_.name = std::move(name);
  channel_.type = type;
  channel_.fields = std::move(fields);
  columns_.resize(channel_.fields.size());
}

void SampleChannelBuilder::Add(const std::vector<double>& values) {
  SORTIE_CHECK(values.size() == columns_.size(), "SampleChannelBuilder::Add: wrong value count");
  for (std::size_t i = 0; i < values.size(); ++i) columns_[i].push_back(values[i]);
  ++channel_.count;
}

SampleChannel SampleChannelBuilder::Build() const {
  SampleChannel channel = channel_;
  channel.data.reserve(columns_.size() * static_cast<std::size_t>(channel.count) *
                       channel.value_bytes());
  for (const std::vector<double>& column : columns_) {
    for (const double value : column) {
      if (channel.type == SampleChannel::Type::kFloat64) {
        char bytes[sizeof(double)];
        std::memcpy(bytes, &value, sizeof value);
        channel.data.append(bytes, sizeof bytes);
      } else {
        const float narrow = static_cast<float>(value);
        char bytes[sizeof(float)];
        std::memcpy(bytes, &narrow, sizeof narrow);
        channel.data.append(bytes, sizeof bytes);
      }
    }
  }
  return channel;
}

std::string_view FieldName(std::string_view field) { return field.substr(0, field.find(':')); }

std::string_view FieldUnit(std::string_view field) {
  const std::size_t colon = field.find(':');
  return colon == std::string_view::npos ? std::string_view() : field.substr(colon + 1);
}

std::string CompressSampleData(std::string_view data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::string out(size, '\0');
  // Level 1: the samples are written on the trial's thread; speed matters more than bytes.
  const int rc =
      compress2(reinterpret_cast<Bytef*>(out.data()), &size,
                reinterpret_cast<const Bytef*>(data.data()), static_cast<uLong>(data.size()), 1);
  SORTIE_CHECK(rc == Z_OK, "zlib compress2 failed");
  out.resize(size);
  return out;
}

std::string DecompressSampleData(std::string_view compressed, std::size_t expected_size) {
  // Bounded by the shape the row declares: a damaged row cannot make us allocate without limit.
  constexpr std::size_t kMaxChannelBytes = std::size_t{1} << 30;
  if (expected_size > kMaxChannelBytes) {
    throw std::runtime_error("sample channel larger than 1 GiB: damaged row");
  }
  std::string out(expected_size, '\0');
  uLongf size = static_cast<uLongf>(expected_size);
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &size,
                            reinterpret_cast<const Bytef*>(compressed.data()),
                            static_cast<uLong>(compressed.size()));
  if (rc != Z_OK || size != expected_size) {
    throw std::runtime_error("sample data is not the zlib stream of " +
                             std::to_string(expected_size) + " bytes its row declares");
  }
  return out;
}

std::optional<SampleDivergence> FirstSampleDivergence(const TrialSamples& stored,
                                                      const TrialSamples& replayed) {
  const SampleChannel* time = stored.Find("time");
  const auto time_at = [time](std::int64_t sample) {
    return time != nullptr && sample >= 0 && sample < time->count
               ? time->At(0, sample)
               : std::numeric_limits<double>::quiet_NaN();
  };
  const auto shape = [](const SampleChannel* channel) {
    if (channel == nullptr) return std::string("absent");
    std::string text = std::to_string(channel->count) + " samples of";
    for (const std::string& field : channel->fields) text += " " + field;
    return text;
  };
  if (stored.rate_hz != replayed.rate_hz) {
    return SampleDivergence{time_at(0),
                            "(rate)",
                            "",
                            -1,
                            ShortestText(stored.rate_hz) + " Hz",
                            ShortestText(replayed.rate_hz) + " Hz"};
  }
  // Sample by sample over time, so that the first divergence is the earliest one.
  std::int64_t samples = 0;
  for (const SampleChannel& channel : stored.channels) samples = std::max(samples, channel.count);
  for (const SampleChannel& channel : replayed.channels) {
    samples = std::max(samples, channel.count);
    if (stored.Find(channel.name) == nullptr) {
      return SampleDivergence{time_at(0), channel.name, "", -1, "absent", shape(&channel)};
    }
  }
  for (const SampleChannel& a : stored.channels) {
    const SampleChannel* b = replayed.Find(a.name);
    if (b == nullptr || b->fields != a.fields || b->type != a.type) {
      return SampleDivergence{time_at(0), a.name, "", -1, shape(&a), shape(b)};
    }
  }
  for (std::int64_t sample = 0; sample < samples; ++sample) {
    for (const SampleChannel& a : stored.channels) {
      const SampleChannel& b = *replayed.Find(a.name);
      if (sample >= a.count || sample >= b.count) {
        if (a.count != b.count) {
          return SampleDivergence{
              time_at(std::min(a.count, b.count) - 1), a.name, "", sample, shape(&a), shape(&b)};
        }
        continue;
      }
      for (std::size_t field = 0; field < a.fields.size(); ++field) {
        const double x = a.At(field, sample);
        const double y = b.At(field, sample);
        if (std::bit_cast<std::uint64_t>(x) != std::bit_cast<std::uint64_t>(y)) {
          return SampleDivergence{time_at(sample),      a.name,
                                  a.fields[field],      sample,
                                  ValueText(x, a.type), ValueText(y, a.type)};
        }
      }
    }
  }
  return std::nullopt;
}

}  // namespace sortie::app
