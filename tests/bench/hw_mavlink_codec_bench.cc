// The MAVLink codec's cost per frame: encoding a SET_ATTITUDE_TARGET (what the driver sends at
// the control rate), parsing a stream of telemetry frames, and signing (SHA-256 per frame).
//   build/tests/bench/hw_bench --benchmark_filter=Mavlink
#include <benchmark/benchmark.h>

#include "hw/mavlink/codec.h"

namespace sortie::hw::mavlink {
namespace {

SetAttitudeTarget Target() {
  SetAttitudeTarget target;
  target.time_boot_ms = 123456;
  target.q = {0.99f, 0.05f, -0.03f, 0.1f};
  target.body_yaw_rate = -0.2f;
  target.thrust = 0.55f;
  target.type_mask = 3;
  return target;
}

void BM_MavlinkEncodeAttitudeTarget(benchmark::State& state) {
  const SetAttitudeTarget target = Target();
  std::uint8_t sequence = 0;
  for (auto _ : state) {
    auto frame = EncodeMessage(target, {sequence++, 245, 191, 0});
    benchmark::DoNotOptimize(frame.data());
  }
}
BENCHMARK(BM_MavlinkEncodeAttitudeTarget);

void BM_MavlinkEncodeSignedAttitudeTarget(benchmark::State& state) {
  const SetAttitudeTarget target = Target();
  SignatureParameters signing;
  signing.key.fill(0x42);
  std::uint8_t sequence = 0;
  for (auto _ : state) {
    ++signing.timestamp;
    auto frame = EncodeMessage(target, {sequence++, 245, 191, 0}, &signing);
    benchmark::DoNotOptimize(frame.data());
  }
}
BENCHMARK(BM_MavlinkEncodeSignedAttitudeTarget);

// One 50 Hz telemetry burst (ATTITUDE, LOCAL_POSITION_NED, HIGHRES_IMU), parsed and decoded.
void BM_MavlinkParseTelemetryBurst(benchmark::State& state) {
  std::vector<std::uint8_t> stream;
  Attitude attitude;
  attitude.roll = 0.1f;
  LocalPositionNed position;
  position.x = 1.0f;
  HighresImu imu;
  imu.zacc = -9.81f;
  for (const AnyMessage& message : {AnyMessage(attitude), AnyMessage(position), AnyMessage(imu)}) {
    const auto frame = EncodeAny(message, {0, 1, 1, 0});
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  FrameParser parser;
  std::int64_t frames = 0;
  for (auto _ : state) {
    parser.Feed(stream, [&](const Frame& frame) {
      benchmark::DoNotOptimize(DecodeMessage(frame));
      ++frames;
    });
  }
  state.SetItemsProcessed(frames);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
}
BENCHMARK(BM_MavlinkParseTelemetryBurst);

}  // namespace
}  // namespace sortie::hw::mavlink
