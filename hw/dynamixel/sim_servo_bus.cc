#include "hw/dynamixel/sim_servo_bus.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {
namespace {

constexpr double kPulsesPerSecondPerVelocityUnit = 0.229 / 60.0 * 4096.0;

[[noreturn]] void ThrowErrno(const char* what) {
  throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace

SimServoBus::~SimServoBus() { Stop(); }

std::uint32_t SimServoBus::Get(const Servo& servo, std::uint16_t address, int size) {
  return FromLittleEndian(
      std::span<const std::uint8_t>(servo.table.data() + address, static_cast<std::size_t>(size)));
}

void SimServoBus::Put(Servo& servo, std::uint16_t address, int size, std::uint32_t value) {
  for (int i = 0; i < size; ++i) {
    servo.table[address + static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(value >> (8 * i));
  }
}

void SimServoBus::SetPresent(Servo& servo, double pulses, double velocity_units) {
  servo.position_pulses = pulses;
  Put(servo, xseries::kPresentPosition.address, 4,
      static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(pulses))));
  Put(servo, xseries::kPresentVelocity.address, 4,
      static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(velocity_units))));
  Put(servo, xseries::kMoving.address, 1, velocity_units != 0.0 ? 1 : 0);
}

void SimServoBus::AddServo(const SimServoSpec& spec) {
  std::lock_guard lock(mutex_);
  Servo servo;
  Put(servo, xseries::kModelNumber.address, 2, spec.model_number);
  Put(servo, xseries::kFirmwareVersion.address, 1, spec.firmware_version);
  Put(servo, xseries::kId.address, 1, spec.id);
  Put(servo, xseries::kOperatingMode.address, 1, xseries::kPositionControlMode);
  Put(servo, xseries::kTemperatureLimit.address, 1, 80);
  Put(servo, xseries::kVelocityLimit.address, 4, 350);  // XM430-W350 factory values
  Put(servo, xseries::kMaxPositionLimit.address, 4, 4095);
  Put(servo, xseries::kMinPositionLimit.address, 4, 0);
  Put(servo, xseries::kExternalPortMode1.address, 1, 3);
  Put(servo, xseries::kShutdown.address, 1, 52);
  Put(servo, xseries::kGoalPosition.address, 4, static_cast<std::uint32_t>(spec.present_pulse));
  Put(servo, xseries::kPresentTemperature.address, 1, 35);
  SetPresent(servo, spec.present_pulse, 0.0);
  servos_[spec.id] = servo;
}

void SimServoBus::Start() {
  if (running_) return;
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0) ThrowErrno("posix_openpt");
  if (::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0) ThrowErrno("grantpt/unlockpt");
  const char* name = ::ptsname(master_fd_);
  if (name == nullptr) ThrowErrno("ptsname");
  slave_path_ = name;
  slave_fd_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
  if (slave_fd_ < 0) ThrowErrno("open pty slave");
  termios raw{};
  ::tcgetattr(slave_fd_, &raw);
  ::cfmakeraw(&raw);
  ::tcsetattr(slave_fd_, TCSANOW, &raw);
  if (::pipe(wake_pipe_.data()) != 0) ThrowErrno("pipe");
  running_ = true;
  thread_ = std::thread([this] { Serve(); });
}

void SimServoBus::Stop() {
  if (!running_) return;
  running_ = false;
  const char byte = 0;
  [[maybe_unused]] const auto written = ::write(wake_pipe_[1], &byte, 1);
  thread_.join();
  for (int* fd : {&master_fd_, &slave_fd_, &wake_pipe_[0], &wake_pipe_[1]}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

void SimServoBus::Serve() {
  PacketReceiver receiver;
  std::array<std::uint8_t, 512> buffer{};
  while (running_) {
    pollfd fds[2] = {{master_fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if ((fds[1].revents & POLLIN) != 0) return;
    if ((fds[0].revents & POLLIN) == 0) continue;
    const ssize_t count = ::read(master_fd_, buffer.data(), buffer.size());
    if (count <= 0) continue;
    receiver.Feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(count)));
    while (true) {
      PacketReceiver::Result next = receiver.Next();
      if (next.event == PacketReceiver::Event::kNone) break;
      Bytes out;
      {
        std::lock_guard lock(mutex_);
        if (next.event == PacketReceiver::Event::kCrcMismatch) {
          // The addressed servo answers with the CRC error number (never for the broadcast ID).
          const auto it = servos_.find(next.packet.id);
          if (it != servos_.end() && it->second.answering) {
            out = Reply(it->second, next.packet.id, StatusError::kCrcError, {});
          }
        } else if (next.event == PacketReceiver::Event::kPacket && !next.packet.is_status()) {
          ++instruction_counts_[next.packet.instruction];
          out = Handle(next.packet);
        }
      }
      std::size_t offset = 0;
      while (offset < out.size()) {
        const ssize_t written = ::write(master_fd_, out.data() + offset, out.size() - offset);
        if (written <= 0) break;
        offset += static_cast<std::size_t>(written);
      }
    }
  }
}

Bytes SimServoBus::Reply(Servo& servo, std::uint8_t id, StatusError error, const Bytes& data) {
  if (!servo.answering) return {};
  std::uint8_t error_byte = static_cast<std::uint8_t>(error);
  if (Get(servo, xseries::kHardwareErrorStatus.address, 1) != 0) error_byte |= kAlertBit;
  Bytes packet = EncodeStatus(id, error_byte, data);
  if (servo.corrupt_replies > 0) {
    --servo.corrupt_replies;
    packet[packet.size() - 2] = static_cast<std::uint8_t>(~packet[packet.size() - 2]);
  }
  return packet;
}

StatusError SimServoBus::WriteItem(Servo& servo, std::uint16_t address, const Bytes& data) {
  if (address + data.size() > kControlTableSize) return StatusError::kAccessError;
  const bool torque = Get(servo, xseries::kTorqueEnable.address, 1) != 0;
  if (address < xseries::kEepromEnd && torque) return StatusError::kAccessError;
  // Read-only items in the range written.
  const auto covers = [&](ControlItem item) {
    return address < item.address + item.size && item.address < address + data.size();
  };
  for (ControlItem item :
       {xseries::kModelNumber, xseries::kFirmwareVersion, xseries::kHardwareErrorStatus,
        xseries::kMoving, xseries::kPresentVelocityAndPosition, xseries::kPresentTemperature}) {
    if (covers(item)) return StatusError::kAccessError;
  }
  // Range checks on the whole items written (position and velocity goals).
  Servo candidate = servo;
  std::copy(data.begin(), data.end(), candidate.table.begin() + address);
  if (covers(xseries::kGoalPosition)) {
    const auto goal = static_cast<std::int32_t>(Get(candidate, xseries::kGoalPosition.address, 4));
    if (goal < static_cast<std::int32_t>(Get(candidate, xseries::kMinPositionLimit.address, 4)) ||
        goal > static_cast<std::int32_t>(Get(candidate, xseries::kMaxPositionLimit.address, 4))) {
      return StatusError::kDataLimitError;
    }
  }
  if (covers(xseries::kGoalVelocity)) {
    const auto goal = static_cast<std::int32_t>(Get(candidate, xseries::kGoalVelocity.address, 4));
    if (std::abs(goal) >
        static_cast<std::int32_t>(Get(candidate, xseries::kVelocityLimit.address, 4))) {
      return StatusError::kDataLimitError;
    }
  }
  if (covers(xseries::kTorqueEnable) && Get(candidate, xseries::kTorqueEnable.address, 1) != 0 &&
      Get(servo, xseries::kHardwareErrorStatus.address, 1) != 0) {
    return StatusError::kResultFail;  // only a REBOOT clears a shutdown
  }
  servo.table = candidate.table;
  if (covers(xseries::kTorqueEnable) && Get(servo, xseries::kTorqueEnable.address, 1) != 0 &&
      Get(servo, xseries::kOperatingMode.address, 1) == xseries::kPositionControlMode && !torque &&
      !covers(xseries::kGoalPosition)) {
    // Torque on in Position Control Mode holds the present position.
    Put(servo, xseries::kGoalPosition.address, 4,
        static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(servo.position_pulses))));
  }
  return StatusError::kNone;
}

Bytes SimServoBus::Handle(const Packet& packet) {
  const Bytes& p = packet.parameters;
  const auto instruction = static_cast<Instruction>(packet.instruction);
  const auto find = [&](std::uint8_t id) -> Servo* {
    const auto it = servos_.find(id);
    return it == servos_.end() ? nullptr : &it->second;
  };
  switch (instruction) {
    case Instruction::kPing: {
      Bytes out;
      for (auto& [id, servo] : servos_) {
        if (packet.id != kBroadcastId && packet.id != id) continue;
        const Bytes data = {servo.table[0], servo.table[1], servo.table[6]};
        const Bytes reply = Reply(servo, id, StatusError::kNone, data);
        out.insert(out.end(), reply.begin(), reply.end());
      }
      return out;
    }
    case Instruction::kRead: {
      Servo* servo = find(packet.id);
      if (servo == nullptr) return {};
      if (p.size() != 4) return Reply(*servo, packet.id, StatusError::kDataLengthError, {});
      const std::uint16_t address = static_cast<std::uint16_t>(FromLittleEndian({p.data(), 2}));
      const std::uint16_t size = static_cast<std::uint16_t>(FromLittleEndian({p.data() + 2, 2}));
      if (address + size > kControlTableSize) {
        return Reply(*servo, packet.id, StatusError::kAccessError, {});
      }
      return Reply(*servo, packet.id, StatusError::kNone,
                   Bytes(servo->table.begin() + address, servo->table.begin() + address + size));
    }
    case Instruction::kWrite: {
      if (packet.id == kBroadcastId) {
        if (p.size() < 3) return {};
        const std::uint16_t address = static_cast<std::uint16_t>(FromLittleEndian({p.data(), 2}));
        for (auto& [id, servo] : servos_) WriteItem(servo, address, Bytes(p.begin() + 2, p.end()));
        return {};
      }
      Servo* servo = find(packet.id);
      if (servo == nullptr) return {};
      if (p.size() < 3) return Reply(*servo, packet.id, StatusError::kDataLengthError, {});
      const std::uint16_t address = static_cast<std::uint16_t>(FromLittleEndian({p.data(), 2}));
      const StatusError error = WriteItem(*servo, address, Bytes(p.begin() + 2, p.end()));
      return Reply(*servo, packet.id, error, {});
    }
    case Instruction::kSyncRead: {
      if (packet.id != kBroadcastId || p.size() < 5) return {};
      const std::uint16_t address = static_cast<std::uint16_t>(FromLittleEndian({p.data(), 2}));
      const std::uint16_t size = static_cast<std::uint16_t>(FromLittleEndian({p.data() + 2, 2}));
      if (address + size > kControlTableSize) return {};
      Bytes out;
      for (std::size_t i = 4; i < p.size(); ++i) {
        Servo* servo = find(p[i]);
        if (servo == nullptr) continue;
        const Bytes reply =
            Reply(*servo, p[i], StatusError::kNone,
                  Bytes(servo->table.begin() + address, servo->table.begin() + address + size));
        out.insert(out.end(), reply.begin(), reply.end());
      }
      return out;
    }
    case Instruction::kSyncWrite: {
      if (packet.id != kBroadcastId || p.size() < 4) return {};
      const std::uint16_t address = static_cast<std::uint16_t>(FromLittleEndian({p.data(), 2}));
      const std::uint16_t size = static_cast<std::uint16_t>(FromLittleEndian({p.data() + 2, 2}));
      if (size == 0) return {};
      for (std::size_t i = 4; i + 1 + size <= p.size(); i += 1u + size) {
        if (Servo* servo = find(p[i])) {
          WriteItem(*servo, address,
                    Bytes(p.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                          p.begin() + static_cast<std::ptrdiff_t>(i) + 1 + size));
        }
      }
      return {};
    }
    case Instruction::kReboot: {
      Servo* servo = find(packet.id);
      if (servo == nullptr) return {};
      Put(*servo, xseries::kHardwareErrorStatus.address, 1, 0);
      Put(*servo, xseries::kTorqueEnable.address, 1, 0);
      return Reply(*servo, packet.id, StatusError::kNone, {});
    }
    default: {
      Servo* servo = find(packet.id);
      if (servo == nullptr) return {};
      return Reply(*servo, packet.id, StatusError::kInstructionError, {});
    }
  }
}

void SimServoBus::Advance(double dt_s) {
  std::lock_guard lock(mutex_);
  for (auto& [id, servo] : servos_) {
    const bool torque = Get(servo, xseries::kTorqueEnable.address, 1) != 0;
    if (!torque) {
      SetPresent(servo, servo.position_pulses, 0.0);
      continue;
    }
    const auto limit = static_cast<double>(Get(servo, xseries::kVelocityLimit.address, 4));
    if (Get(servo, xseries::kOperatingMode.address, 1) == xseries::kVelocityControlMode) {
      const double units = std::clamp(static_cast<double>(static_cast<std::int32_t>(
                                          Get(servo, xseries::kGoalVelocity.address, 4))),
                                      -limit, limit);
      SetPresent(servo, servo.position_pulses + units * kPulsesPerSecondPerVelocityUnit * dt_s,
                 units);
      continue;
    }
    double profile = static_cast<double>(Get(servo, xseries::kProfileVelocity.address, 4));
    if (profile == 0.0 || profile > limit) profile = limit;  // 0: as fast as the limit allows
    const double goal = static_cast<std::int32_t>(Get(servo, xseries::kGoalPosition.address, 4));
    const double error = goal - servo.position_pulses;
    const double step = profile * kPulsesPerSecondPerVelocityUnit * dt_s;
    if (std::abs(error) <= step) {
      SetPresent(servo, goal, dt_s > 0.0 ? error / dt_s / kPulsesPerSecondPerVelocityUnit : 0.0);
    } else {
      SetPresent(servo, servo.position_pulses + std::copysign(step, error),
                 std::copysign(profile, error));
    }
  }
}

std::int32_t SimServoBus::PresentPulse(std::uint8_t id) const {
  std::lock_guard lock(mutex_);
  return static_cast<std::int32_t>(std::lround(servos_.at(id).position_pulses));
}

void SimServoBus::SetPresentPulse(std::uint8_t id, std::int32_t pulse) {
  std::lock_guard lock(mutex_);
  SetPresent(servos_.at(id), pulse, 0.0);
}

std::uint32_t SimServoBus::Register(std::uint8_t id, std::uint16_t address, int size) const {
  std::lock_guard lock(mutex_);
  return Get(servos_.at(id), address, size);
}

void SimServoBus::SetRegister(std::uint8_t id, std::uint16_t address, int size,
                              std::uint32_t value) {
  std::lock_guard lock(mutex_);
  Put(servos_.at(id), address, size, value);
}

bool SimServoBus::TorqueEnabled(std::uint8_t id) const {
  return Register(id, xseries::kTorqueEnable.address, 1) != 0;
}

void SimServoBus::SetAnswering(std::uint8_t id, bool answering) {
  std::lock_guard lock(mutex_);
  servos_.at(id).answering = answering;
}

void SimServoBus::InjectHardwareError(std::uint8_t id, std::uint8_t bits) {
  std::lock_guard lock(mutex_);
  Servo& servo = servos_.at(id);
  const std::uint32_t status = Get(servo, xseries::kHardwareErrorStatus.address, 1) | bits;
  Put(servo, xseries::kHardwareErrorStatus.address, 1, status);
  if ((status & Get(servo, xseries::kShutdown.address, 1)) != 0) {
    Put(servo, xseries::kTorqueEnable.address, 1, 0);
  }
}

void SimServoBus::CorruptNextReplies(std::uint8_t id, int count) {
  std::lock_guard lock(mutex_);
  servos_.at(id).corrupt_replies = count;
}

void SimServoBus::SetExternalPortInput(std::uint8_t id, int port, bool level) {
  SetRegister(id, static_cast<std::uint16_t>(xseries::kExternalPortData1.address + 2 * (port - 1)),
              2, level ? 1 : 0);
}

std::uint64_t SimServoBus::InstructionCount(Instruction instruction) const {
  std::lock_guard lock(mutex_);
  const auto it = instruction_counts_.find(static_cast<std::uint8_t>(instruction));
  return it == instruction_counts_.end() ? 0 : it->second;
}

}  // namespace sortie::hw::dynamixel
