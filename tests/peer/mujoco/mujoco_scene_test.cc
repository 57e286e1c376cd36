// The MuJoCo peer scene is the same scene as Bullet's (issue 22): built from the warehouse world
// file, it has the world's bodies, and after two simulated seconds of hovering the packages rest
// where Bullet rests them and the quadrotor holds its altitude in both engines.
#include "tests/peer/mujoco/mujoco_scene.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "world/simulation.h"

namespace sortie::peer {
namespace {

world::WorldDescription Warehouse() {
  world::WorldDescription world = world::LoadWorldFile(std::filesystem::path(SORTIE_SOURCE_DIR) /
                                                       "missions/worlds/warehouse.toml");
  world.start_pose = world::MakePose({-1.0, 0.0, 1.2});
  return world;
}

TEST(MujocoScene, HasTheWorldsBodiesAndJoints) {
  const world::WorldDescription world = Warehouse();
  const MujocoScene scene(world, 0.3, 0.2);
  // world body + packages + quadrotor, upper arm, forearm.
  EXPECT_EQ(scene.model().nbody, 1 + static_cast<int>(world.packages.size()) + 3);
  EXPECT_EQ(scene.model().njnt, static_cast<int>(world.packages.size()) + 1 + 2);
  EXPECT_EQ(scene.model().ngeom,
            static_cast<int>(world.AllStaticObjects().size() + world.packages.size()) + 4);
  EXPECT_NEAR(scene.Shoulder(), 0.3, 1e-12);
  EXPECT_NEAR(scene.Elbow(), 0.2, 1e-12);
}

TEST(MujocoScene, PackagesRestAndTheRobotHoversAsInBullet) {
  // The rigid bodies alone: the MuJoCo scene models none of the plant's imperfections (drag,
  // turbulence, motor lag: world/plant.h), so the Bullet side runs the ideal plant too.
  world::WorldDescription world = Warehouse();
  world.plant = world::PlantDescription{};
  ASSERT_FALSE(world.packages.empty());
  world::Simulation bullet(world, {}, 0.3, 0.2);
  bullet.SetJointTargets(0.3, 0.2);
  MujocoScene mujoco(world, 0.3, 0.2);
  mujoco.SetThrust(mujoco.RobotMass() * world.gravity);
  for (int step = 0; step < 2000; ++step) {
    StepLevelled(bullet, world.robot, bullet.RobotMass() * world.gravity);
    mujoco.Step();
  }
  EXPECT_NEAR(bullet.RobotMass(), mujoco.RobotMass(), 1e-12);
  for (int i = 0; i < static_cast<int>(world.packages.size()); ++i) {
    const Eigen::Vector3d in_bullet = bullet.PackageState(i).pose.translation();
    const Eigen::Vector3d in_mujoco = mujoco.PackagePosition(i);
    EXPECT_LT((in_bullet - in_mujoco).norm(), 0.005) << "package " << i;
    EXPECT_LT((in_mujoco - world.packages[static_cast<std::size_t>(i)].pose.translation()).norm(),
              0.01)
        << "package " << i << " moved in MuJoCo";
  }
  // Weight balanced by thrust, attitude held level by a PD torque: neither engine's quadrotor
  // falls or climbs more than 2 cm (without the levelling torque, Bullet's tips over and falls).
  // The PD's steady tilt against the arm's offset weight drifts both about 0.6 m along x in 2 s;
  // the engines agree on where to within 5 cm (their servo models differ).
  EXPECT_NEAR(bullet.QuadrotorState().pose.translation().z(), 1.2, 0.02);
  EXPECT_NEAR(mujoco.QuadrotorPosition().z(), 1.2, 0.02);
  EXPECT_LT((bullet.QuadrotorState().pose.translation() - mujoco.QuadrotorPosition()).norm(), 0.05)
      << "Bullet " << bullet.QuadrotorState().pose.translation().transpose() << ", MuJoCo "
      << mujoco.QuadrotorPosition().transpose();
}

}  // namespace
}  // namespace sortie::peer
