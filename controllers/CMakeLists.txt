# controllers: controllers, references, estimators, filters, MPC. Eigen only.
file(GLOB SORTIE_CONTROLLERS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_controllers SOURCES ${SORTIE_CONTROLLERS_SOURCES} DEPS Eigen3::Eigen)
