// Simulated X-series servos served as a DYNAMIXEL Protocol 2.0 bus on a pseudo-terminal, so that
// the real driver (ServoBus over a serial port) is exercised byte for byte without hardware.
//
// Start() opens a pty master (posix_openpt, grantpt, unlockpt) and a thread that answers PING,
// READ, WRITE, SYNC_READ, SYNC_WRITE and REBOOT like the servos' firmware: CRC check (a bad CRC
// is answered with the CRC error number), EEPROM writes refused with Access Error while the
// torque is on, Goal Position outside the position limits and Goal Velocity beyond the velocity
// limit refused with Data Limit Error (ignored in a SYNC_WRITE), the alert bit in every status
// packet while Hardware Error Status is non-zero, and a shutdown (torque off) for the error bits
// set in Shutdown (63). A driver opens slave_path() as its serial port.
//
// Motion is on the caller's clock: Advance(dt) moves every powered servo toward its goal at its
// profile velocity (Position Control Mode) or at its goal velocity (Velocity Control Mode). The
// bus never reads a clock of its own.
//
// Fault injection: a servo that stops answering, a hardware error on demand, and corrupted CRCs in
// the next n status packets of a servo.
//
// Thread-safety: every public method may be called from any thread while the bus serves.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "hw/dynamixel/protocol.h"

namespace sortie::hw::dynamixel {

struct SimServoSpec {
  std::uint8_t id = 1;
  std::uint16_t model_number = 1020;  // XM430-W350
  std::int32_t present_pulse = 2048;
  std::uint8_t firmware_version = 45;
};

class SimServoBus {
 public:
  static constexpr std::size_t kControlTableSize = 662;

  SimServoBus() = default;
  ~SimServoBus();
  SimServoBus(const SimServoBus&) = delete;
  SimServoBus& operator=(const SimServoBus&) = delete;

  // Adds a servo with the factory defaults of its control table (before or after Start()).
  void AddServo(const SimServoSpec& spec);
  // Opens the pseudo-terminal and starts serving. Throws std::system_error when the pty cannot
  // be created.
  void Start();
  void Stop();
  const std::string& slave_path() const { return slave_path_; }

  // Moves the servos by `dt_s` seconds of simulated time.
  void Advance(double dt_s);

  // State and fault hooks (the ID must have been added).
  std::int32_t PresentPulse(std::uint8_t id) const;
  void SetPresentPulse(std::uint8_t id, std::int32_t pulse);
  std::uint32_t Register(std::uint8_t id, std::uint16_t address, int size) const;
  void SetRegister(std::uint8_t id, std::uint16_t address, int size, std::uint32_t value);
  bool TorqueEnabled(std::uint8_t id) const;
  void SetAnswering(std::uint8_t id, bool answering);
  // ORs `bits` into Hardware Error Status; bits also in Shutdown clear Torque Enable.
  void InjectHardwareError(std::uint8_t id, std::uint8_t bits);
  // The next `count` status packets of `id` go out with their CRC's low byte inverted.
  void CorruptNextReplies(std::uint8_t id, int count);
  // An XM540 external port read as input (`level` high or low).
  void SetExternalPortInput(std::uint8_t id, int port, bool level);

  // Instruction packets received with a good CRC, by instruction byte.
  std::uint64_t InstructionCount(Instruction instruction) const;

 private:
  struct Servo {
    std::array<std::uint8_t, kControlTableSize> table{};
    double position_pulses = 2048.0;  // continuous present position
    bool answering = true;
    int corrupt_replies = 0;
  };

  void Serve();
  Bytes Handle(const Packet& packet);
  Bytes Reply(Servo& servo, std::uint8_t id, StatusError error, const Bytes& data);
  StatusError WriteItem(Servo& servo, std::uint16_t address, const Bytes& data);
  static std::uint32_t Get(const Servo& servo, std::uint16_t address, int size);
  static void Put(Servo& servo, std::uint16_t address, int size, std::uint32_t value);
  void SetPresent(Servo& servo, double pulses, double velocity_units);

  mutable std::mutex mutex_;
  std::map<std::uint8_t, Servo> servos_;
  std::map<std::uint8_t, std::uint64_t> instruction_counts_;
  int master_fd_ = -1;
  int slave_fd_ = -1;  // kept open so that the master never reads EIO between driver sessions
  std::array<int, 2> wake_pipe_{-1, -1};
  std::string slave_path_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace sortie::hw::dynamixel
