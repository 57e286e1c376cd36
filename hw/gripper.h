// The magnetic gripper (§6.5.3.2): a magnet wheel that attracts a package's mating plate when
// engaged and repels it when released, and a momentary switch that reports whether a plate is
// attached. Times are on the caller's clock.
#pragma once

#include "hw/driver_status.h"

namespace sortie::hw {

struct GripperReading {
  double time_s = 0.0;
  bool engaged = false;  // magnets set to attract (the last command was Grip)
  bool contact = false;  // the contact switch: a plate is attached
};

class Gripper {
 public:
  virtual ~Gripper() = default;

  virtual GripperReading State() const = 0;
  virtual DriverStatus Status() const = 0;

  // Engage the magnets: a plate that comes within tolerance attaches.
  virtual CommandResult Grip() = 0;
  // Turn the wheel to repel: an attached package is let go.
  virtual CommandResult Release() = 0;
};

}  // namespace sortie::hw
