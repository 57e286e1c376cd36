# One GoogleTest executable per component folder, mirroring the source tree.
foreach(component base dsl controllers world hw app)
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cc"
                                       "${CMAKE_CURRENT_SOURCE_DIR}/${component}/*/*_test.cc")
  list(FILTER _sources EXCLUDE REGEX "/app/hardware/")  # app_hardware_tests, below
  if(_sources)
    if(component STREQUAL "hw")
      list(FILTER _sources EXCLUDE REGEX "/hw/(dynamixel|camera)/")  # their own executables below
      set(_deps sortie_hw sortie_hw_sim sortie_hw_mavlink)
    else()
      set(_deps sortie_${component})
    endif()
    sortie_test(${component}_tests SOURCES ${_sources} DEPS ${_deps})
  endif()
endforeach()

file(GLOB _app_hardware_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/app/hardware/*_test.cc")
# RUN_SERIAL: the hardware runs fly `sortie vehicle` on the wall clock over loopback; beside other
# tests on two cores, the vehicle's 0.5 s offboard timeout could fire from CPU starvation alone.
sortie_test(app_hardware_tests RUN_SERIAL SOURCES ${_app_hardware_tests}
            DEPS sortie_app_hardware sortie_app_robot sortie_console)
if(TARGET sortie_hw_camera)  # [camera] is read only with OpenCV (issue 18's camera path)
  target_compile_definitions(app_hardware_tests PRIVATE SORTIE_TEST_HAVE_CAMERA=1)
endif()

# Issue 19: the DYNAMIXEL driver against the simulated servo bus on a pty, and the ArUco camera.
file(GLOB _dynamixel_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hw/dynamixel/*_test.cc")
sortie_test(hw_dynamixel_tests SOURCES ${_dynamixel_sources} DEPS sortie_hw_dynamixel)
file(GLOB _camera_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hw/camera/*_test.cc")
if(_camera_sources AND TARGET sortie_hw_camera)
  sortie_test(hw_camera_tests SOURCES ${_camera_sources} DEPS sortie_hw_camera)
endif()

# Real signals on the real binary (issue 17): a shell test driving `sortie run` and sqlite3.
add_test(NAME RunSignals.SigintStopsACampaignAndItsResumeEqualsTheUninterruptedOne
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/run_signals_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
set_tests_properties(RunSignals.SigintStopsACampaignAndItsResumeEqualsTheUninterruptedOne
                     PROPERTIES TIMEOUT 900)
add_test(NAME RunResume.TakesTheRecordAndRefusesADifferentWorldFaultsOrEngine
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/run_resume_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
# Issue 22: shards of a real campaign merged equal the campaign run on one machine.
add_test(NAME Merge.ThreeShardsOfFourEqualTwelveTrialsAndRefusals
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/merge_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
set_tests_properties(Merge.ThreeShardsOfFourEqualTwelveTrialsAndRefusals PROPERTIES TIMEOUT 600)
# Issue 15, item 6: --engine msm for a mission not in missions/, compiled on demand with the real
# compiler into a temporary XDG_CACHE_HOME (the suite's one real machine compile, ~30-90 s).
add_test(NAME MsmOnDemand.CompilesOnceCachesMatchesInterpAndRefusesABrokenCompiler
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/msm_on_demand_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
set_tests_properties(MsmOnDemand.CompilesOnceCachesMatchesInterpAndRefusesABrokenCompiler
                     PROPERTIES TIMEOUT 900 LABELS "compile;slow")
add_test(NAME RunExitCodes.BadMissionMaxTimeAndSeedExitTwo
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/run_exit_codes_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
# Issue 17, files outside what was asked: --db paths, foreign files, -o/--plots, campaign claims.
add_test(NAME CliFiles.DbPathsForeignFilesOutputsAndConcurrentResumes
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/file_safety_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}")
add_test(NAME CliUsage.HelpDidYouMeanProgressListsCsvIntervalsManAndCompletion
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_usage_test.sh"
                 "$<TARGET_FILE:sortie>" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/sortie.1")

sortie_test(layering_tests SOURCES layering/layering_test.cc layering/include_rules.cc DEPS)

# The Ipopt direct-multiple-shooting peer of the DDP MPC (issue 10): test and benchmark code only,
# never part of a sortie_* library or the sortie executable. Without Ipopt (pkg-config `ipopt`,
# Debian coinor-libipopt-dev) neither peer_tests nor the Ipopt benchmark is built.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
endif()
if(TARGET PkgConfig::IPOPT)
  add_library(peer_ipopt_support STATIC peer/ipopt_multiple_shooting.cc peer/mpc_peer_problems.cc)
  sortie_target_flags(peer_ipopt_support)
  target_link_libraries(peer_ipopt_support PUBLIC sortie_controllers PkgConfig::IPOPT)
  sortie_test(peer_tests SOURCES peer/ipopt_agreement_test.cc DEPS peer_ipopt_support)
else()
  message(STATUS "Ipopt not found (pkg-config ipopt): skipping peer_tests and the Ipopt benchmark")
endif()

if(SORTIE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(SORTIE_FUZZ)
  add_subdirectory(fuzz)
endif()

# MAVLink conformance against node-mavlink + mavlink-mappings (issue 18): the codec on
# stdin/stdout for the Node script, which npm installs from the committed lock file. Without
# node the test reports itself skipped.
add_executable(mavlink_peer_codec peer/mavlink/mavlink_peer_codec.cc)
sortie_target_flags(mavlink_peer_codec)
target_link_libraries(mavlink_peer_codec PRIVATE sortie_hw_mavlink)
add_test(NAME mavlink_node_conformance
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/peer/mavlink/run_conformance.sh"
                 "$<TARGET_FILE:mavlink_peer_codec>" "${CMAKE_CURRENT_BINARY_DIR}/peer_mavlink")
set_tests_properties(mavlink_node_conformance PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Issue 21: replay from the database alone on the real binary, and the MCAP export read by
# @mcap/core (npm, committed lock file; skipped without node).
add_test(NAME Replay.TwentyTrialsBothEnginesBothTrackersAreIdenticalAndAnEditedImportIsReported
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/app/cli/replay_test.sh" "$<TARGET_FILE:sortie>"
                 "${PROJECT_SOURCE_DIR}")
set_tests_properties(Replay.TwentyTrialsBothEnginesBothTrackersAreIdenticalAndAnEditedImportIsReported
                     PROPERTIES TIMEOUT 1500)
add_test(NAME mcap_export_node_reader
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/peer/mcap/run_mcap_test.sh" "$<TARGET_FILE:sortie>"
                 "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/peer_mcap")
set_tests_properties(mcap_export_node_reader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

add_subdirectory(console)  # the live console's tests and Node peers (issue 20)
add_subdirectory(peer/mujoco)  # issue 22: the MuJoCo physics peer (test and benchmark)
