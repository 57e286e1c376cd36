# world: world files, collision world (FCL + OctoMap), Bullet simulation. Eigen, Bullet, FCL, OctoMap.
file(GLOB SORTIE_WORLD_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_world SOURCES ${SORTIE_WORLD_SOURCES}
               DEPS Eigen3::Eigen sortie::bullet fcl sortie::octomap tomlplusplus::tomlplusplus)
