# hw: hardware interfaces over controllers' types; hw/sim: simulated drivers over world/.
file(GLOB SORTIE_HW_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_hw SOURCES ${SORTIE_HW_SOURCES} DEPS sortie_controllers)

file(GLOB SORTIE_HW_SIM_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc")
sortie_library(sortie_hw_sim SOURCES ${SORTIE_HW_SIM_SOURCES} DEPS sortie_hw sortie_world)
add_subdirectory(mavlink)
add_subdirectory(dynamixel)
add_subdirectory(camera)
