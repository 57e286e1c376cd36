# The MuJoCo physics peer of world/Simulation (issue 22): the warehouse scene from its world file
# in MuJoCo (Debian libmujoco-dev 2.2.2), a test that it is the same scene as Bullet's, and a
# benchmark stepping both in one run. Test and benchmark code only; skipped without MuJoCo.
# Found by hand: Debian 12's mujocoConfig.cmake names /usr/include/libqhull_r/, which its
# package does not install, and CMake refuses to generate with it.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(NOT MUJOCO_INCLUDE_DIR OR NOT MUJOCO_LIBRARY)
  message(STATUS "MuJoCo not found (libmujoco-dev): skipping peer_mujoco_tests and mujoco_bench")
  return()
endif()
add_library(peer_mujoco_scene STATIC mujoco_scene.cc)
sortie_target_flags(peer_mujoco_scene)
target_include_directories(peer_mujoco_scene SYSTEM PUBLIC "${MUJOCO_INCLUDE_DIR}")
target_link_libraries(peer_mujoco_scene PUBLIC sortie_world "${MUJOCO_LIBRARY}")
sortie_test(peer_mujoco_tests SOURCES mujoco_scene_test.cc DEPS peer_mujoco_scene)
if(SORTIE_BUILD_BENCHMARKS)
  add_executable(mujoco_bench world_mujoco_bench.cc)
  sortie_target_flags(mujoco_bench)
  target_compile_definitions(mujoco_bench PRIVATE SORTIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(mujoco_bench PRIVATE peer_mujoco_scene benchmark::benchmark
                                             benchmark::benchmark_main)
endif()
