# app/hardware: the hardware session of `sortie run --hardware` (configuration, connection,
# arming checks), the hardware trial (the mission flown on drivers on the wall clock) and
# `sortie vehicle`'s server (issue 18) -> app/trials, hw/mavlink, hw/dynamixel, hw/sim, world.
file(GLOB _hardware_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_app_hardware SOURCES ${_hardware_sources}
               DEPS sortie_app_trials sortie_app_behaviours sortie_app_robot sortie_hw_mavlink
                    sortie_hw_dynamixel sortie_hw_sim sortie_world tomlplusplus::tomlplusplus)
if(TARGET sortie_hw_camera)
  # [camera] is checked by `sortie check --hardware` when OpenCV is there (issue 19).
  target_link_libraries(sortie_app_hardware PUBLIC sortie_hw_camera)
  target_compile_definitions(sortie_app_hardware PRIVATE SORTIE_HAVE_CAMERA=1)
endif()
