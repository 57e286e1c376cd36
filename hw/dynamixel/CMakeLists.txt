# hw/dynamixel: the DYNAMIXEL Protocol 2.0 arm and gripper driver over a serial port (Boost.Asio),
# its hardware configuration (toml++), and the simulated servo bus on a pseudo-terminal.
file(GLOB SORTIE_HW_DYNAMIXEL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_hw_dynamixel SOURCES ${SORTIE_HW_DYNAMIXEL_SOURCES}
               DEPS sortie_hw Boost::headers tomlplusplus::tomlplusplus Threads::Threads)
if(SORTIE_TSAN AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC's TSan cannot see Asio's std::atomic_thread_fence and warns (-Wtsan) in Asio's headers.
  target_compile_options(sortie_hw_dynamixel PRIVATE -Wno-error=tsan)
endif()
