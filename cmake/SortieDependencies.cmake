# Every design dependency, found through its CMake config file (Debian 12 packages).
find_package(Boost 1.74 CONFIG REQUIRED COMPONENTS program_options)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(fcl 0.7 CONFIG REQUIRED)
find_package(octomap CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)  # what the trial database reads back (app/trials)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)   # SHA-256 of missions and fault scenarios

# Debian's Bullet config sets plain variables with paths relative to its root; wrap the
# double-precision build in an imported target so that its headers are SYSTEM includes and its
# BT_USE_DOUBLE_PRECISION definition travels with it.
find_package(Bullet CONFIG REQUIRED NAMES Bullet bullet CONFIGS BulletConfig-float64.cmake)
if(NOT TARGET sortie::bullet)
  add_library(sortie::bullet INTERFACE IMPORTED)
  set(_bullet_libs "")
  foreach(_lib BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
    find_library(_path_${_lib} NAMES ${_lib} HINTS "${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS}" REQUIRED)
    list(APPEND _bullet_libs "${_path_${_lib}}")
  endforeach()
  target_include_directories(sortie::bullet SYSTEM INTERFACE "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}")
  target_compile_definitions(sortie::bullet INTERFACE BT_USE_DOUBLE_PRECISION)
  target_link_libraries(sortie::bullet INTERFACE ${_bullet_libs})
endif()

if(NOT TARGET sortie::octomap)
  add_library(sortie::octomap INTERFACE IMPORTED)
  target_include_directories(sortie::octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(sortie::octomap INTERFACE ${OCTOMAP_LIBRARIES})
endif()

if(SORTIE_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
endif()
if(SORTIE_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()
