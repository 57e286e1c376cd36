# app/hardware: the hardware session of `sortie run --hardware` (configuration, connection,
# arming checks) and `sortie vehicle`'s server (issue 18) -> hw/mavlink, hw/sim, world (toml++).
file(GLOB _hardware_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_app_hardware SOURCES ${_hardware_sources}
               DEPS sortie_hw_mavlink sortie_hw_sim sortie_world tomlplusplus::tomlplusplus)
