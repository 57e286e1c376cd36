# tests/console: the live console's C++ tests (console_tests), the fixture server the Node peers
# talk to (console_peer_server), the load program (console_load), and the Node tests of
# tests/peer/console registered in ctest.
find_package(nlohmann_json 3 CONFIG REQUIRED)

sortie_test(console_tests
            SOURCES foxglove_protocol_test.cc console_server_test.cc console_monitor_test.cc
            DEPS sortie_console)

add_executable(console_peer_server console_peer_server.cc)
sortie_target_flags(console_peer_server)
target_link_libraries(console_peer_server PRIVATE sortie_console)

add_executable(console_load console_load.cc)
sortie_target_flags(console_load)
target_link_libraries(console_load PRIVATE sortie_console)

# The Node peers: npm ci in the build tree from the committed lock file; tests run from there.
set(_peer_source "${PROJECT_SOURCE_DIR}/tests/peer/console")
set(_peer_build "${CMAKE_CURRENT_BINARY_DIR}/peer")
file(GLOB _peer_scripts CONFIGURE_DEPENDS "${_peer_source}/*.mjs")
add_custom_command(
  OUTPUT "${_peer_build}/node_modules/.package-lock.json"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${_peer_build}"
  COMMAND "${CMAKE_COMMAND}" -E copy "${_peer_source}/package.json"
          "${_peer_source}/package-lock.json" "${_peer_build}"
  COMMAND "${SORTIE_NPM}" ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY "${_peer_build}"
  DEPENDS "${_peer_source}/package.json" "${_peer_source}/package-lock.json"
  COMMENT "npm ci: the console's Node peers"
  VERBATIM)
add_custom_target(console_peers ALL
                  COMMAND "${CMAKE_COMMAND}" -E copy ${_peer_scripts} "${_peer_build}"
                  DEPENDS "${_peer_build}/node_modules/.package-lock.json" ${_peer_scripts}
                  COMMENT "Node peers of the console")
add_dependencies(console_peers console_peer_server)
find_program(SORTIE_NODE node REQUIRED)
add_test(NAME console_peer_foxglove_client
         COMMAND "${SORTIE_NODE}" "${_peer_build}/protocol_test.mjs"
                 "$<TARGET_FILE:console_peer_server>")
set_tests_properties(console_peer_foxglove_client PROPERTIES TIMEOUT 120)
add_test(NAME console_load_20_clients
         COMMAND console_load --clients 20 --seconds 60 --factor 20)
set_tests_properties(console_load_20_clients PROPERTIES TIMEOUT 120)
# The browser test needs Debian's chromium (scripts/setup.sh); its screenshot is the artifact
# build/tests/console/peer/console_browser.png.
find_program(SORTIE_CHROMIUM chromium)
if(SORTIE_CHROMIUM)
  add_test(NAME console_peer_browser
           COMMAND "${SORTIE_NODE}" "${_peer_build}/browser_test.mjs"
                   "$<TARGET_FILE:console_peer_server>" "${_peer_build}/console_browser.png"
                   "${SORTIE_CHROMIUM}")
  set_tests_properties(console_peer_browser PROPERTIES TIMEOUT 180)
  # The real thing: `sortie run missions/pick_place.mission --monitor 0 --realtime 4`, Takeoff and
  # Abort pressed in the page, checked in the page and the trial database; the screenshot is
  # build/tests/console/peer/sortie_console.png.
  add_test(NAME console_sortie_run_browser
           COMMAND "${SORTIE_NODE}" "${_peer_build}/sortie_browser_test.mjs" "$<TARGET_FILE:sortie>"
                   "${PROJECT_SOURCE_DIR}" "${_peer_build}" "${SORTIE_CHROMIUM}")
  set_tests_properties(console_sortie_run_browser PROPERTIES TIMEOUT 200)
else()
  message(STATUS "chromium not found: skipping the console's browser test")
endif()
