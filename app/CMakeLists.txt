# app: the sortie executable, behaviour library, robot system, campaigns, database, statistics.
file(GLOB SORTIE_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
list(REMOVE_ITEM SORTIE_APP_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cc")
sortie_library(sortie_app SOURCES ${SORTIE_APP_SOURCES}
               DEPS sortie_dsl sortie_controllers sortie_world sortie_hw sortie_hw_sim
                    Boost::program_options SQLite::SQLite3)
target_compile_definitions(sortie_app PRIVATE SORTIE_VERSION="${PROJECT_VERSION}")

add_executable(sortie main.cc)
sortie_target_flags(sortie)
target_link_libraries(sortie PRIVATE sortie_app)
set_target_properties(sortie PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
