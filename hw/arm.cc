#include "hw/arm.h"

namespace sortie::hw {

std::string_view ToString(ArmFoldPose pose) {
  switch (pose) {
    case ArmFoldPose::kFolded:
      return "folded";
    case ArmFoldPose::kFoldedRight:
      return "folded_right";
    case ArmFoldPose::kExtended:
      return "extended";
  }
  return "unknown";
}

}  // namespace sortie::hw
