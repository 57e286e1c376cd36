# app/console: the operator's live console (docs/console.md) — a Boost.Beast HTTP + WebSocket
# server speaking the Foxglove WebSocket protocol, the trace sink and live feed that publish on
# it, and the console page, built at build time from npm packages (web/package-lock.json) by
# esbuild and embedded in the executable.
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_program(SORTIE_NPM npm REQUIRED)

set(_web_source "${CMAKE_CURRENT_SOURCE_DIR}/web")
set(_web_build "${CMAKE_CURRENT_BINARY_DIR}/web")
# npm ci in the build tree (never in the source tree), from the committed lock file.
add_custom_command(
  OUTPUT "${_web_build}/node_modules/.package-lock.json"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${_web_build}"
  COMMAND "${CMAKE_COMMAND}" -E copy "${_web_source}/package.json" "${_web_source}/package-lock.json"
          "${_web_build}"
  COMMAND "${SORTIE_NPM}" ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY "${_web_build}"
  DEPENDS "${_web_source}/package.json" "${_web_source}/package-lock.json"
  COMMENT "npm ci: the console page's packages"
  VERBATIM)
add_custom_command(
  OUTPUT "${_web_build}/dist/console.js"
  COMMAND "${CMAKE_COMMAND}" -E copy "${_web_source}/console.js" "${_web_build}/src/console.js"
  COMMAND "${_web_build}/node_modules/.bin/esbuild" "${_web_build}/src/console.js" --bundle
          --minify --format=iife --platform=browser --target=es2020 --log-level=warning
          "--outfile=${_web_build}/dist/console.js"
  DEPENDS "${_web_source}/console.js" "${_web_build}/node_modules/.package-lock.json"
  COMMENT "esbuild: the console page's script"
  VERBATIM)
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/console_page.cc"
  COMMAND "${CMAKE_COMMAND}" "-DHTML=${_web_source}/console.html"
          "-DSCRIPT=${_web_build}/dist/console.js"
          "-DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/console_page.cc" -P
          "${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake"
  DEPENDS "${_web_source}/console.html" "${_web_build}/dist/console.js"
          "${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake"
  COMMENT "Embedding the console page"
  VERBATIM)

sortie_library(sortie_console
               SOURCES foxglove_protocol.cc console_server.cc console_monitor.cc machine_graph.cc
                       "${CMAKE_CURRENT_BINARY_DIR}/console_page.cc"
               DEPS sortie_dsl Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
