# hw/mavlink: the MAVLink v2 autopilot driver and vehicle endpoint (issue 18). It depends on
# sortie_hw (the interfaces), Boost.Asio (UDP, serial) and OpenSSL's libcrypto (SHA-256 for
# message signing) — not on world/ or hw/sim/.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
file(GLOB SORTIE_HW_MAVLINK_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_hw_mavlink SOURCES ${SORTIE_HW_MAVLINK_SOURCES}
               DEPS sortie_hw Boost::headers OpenSSL::Crypto Threads::Threads)
