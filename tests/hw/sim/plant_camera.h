// The plant's camera for the planar PnP test and benchmark: the pinhole intrinsics of
// hw/sim/camera_model.h's default CameraConfig (1280 × 1024 px, 1.2 rad horizontal field of view,
// square pixels, principal point at the image centre), as CameraModel::Intrinsics derives them.
#pragma once

#include "hw/sim/camera_model.h"
#include "hw/sim/planar_pnp.h"

namespace sortie::hw::sim::testing {

inline PinholeIntrinsics PlantCameraIntrinsics() {
  return CameraModel(CameraConfig{}, /*seed=*/0).Intrinsics();
}

}  // namespace sortie::hw::sim::testing
