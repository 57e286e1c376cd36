# dsl: the mission language. Standard library only.
file(GLOB SORTIE_DSL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_dsl SOURCES ${SORTIE_DSL_SOURCES} DEPS Threads::Threads)
