# Helpers that give every sortie target the same flags. Warnings apply to our own sources only:
# dependencies come in as SYSTEM includes through their imported targets.

# SORTIE_SANITIZE: any -fsanitize= list for every target, e.g. "undefined,float-cast-overflow"
# with clang (scripts/sanitize.sh); SORTIE_ASAN and SORTIE_TSAN are the two usual ones. Every
# sanitizer report is fatal (-fno-sanitize-recover), so a test that trips one fails.
set(SORTIE_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize= list), e.g. address,undefined")
set(SORTIE_SANITIZER_FLAGS "")
if((SORTIE_ASAN AND SORTIE_TSAN) OR ((SORTIE_ASAN OR SORTIE_TSAN) AND SORTIE_SANITIZE))
  message(FATAL_ERROR "choose one of SORTIE_ASAN, SORTIE_TSAN and SORTIE_SANITIZE")
elseif(SORTIE_ASAN)
  set(SORTIE_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
elseif(SORTIE_TSAN)
  set(SORTIE_SANITIZER_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
elseif(SORTIE_SANITIZE)
  set(SORTIE_SANITIZER_FLAGS -fsanitize=${SORTIE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()
if(SORTIE_SANITIZER_FLAGS)
  add_compile_options(${SORTIE_SANITIZER_FLAGS})
  add_link_options(${SORTIE_SANITIZER_FLAGS})
endif()

function(sortie_target_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Werror)
  target_include_directories(${target} PUBLIC "${PROJECT_SOURCE_DIR}")
endfunction()

# sortie_library(NAME DIR [DEPS ...]): a static library of every .cc below DIR (not recursing
# into test data); DEPS are its public link dependencies, which are the design's allowed arrows.
function(sortie_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    # A component with headers only (or none yet) is still a target, so the arrows hold.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(${name} INTERFACE ${ARG_DEPS} sortie_base)
    return()
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  sortie_target_flags(${name})
  # Every library may include base/ (the check header).
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} sortie_base)
endfunction()

# sortie_test(NAME [RUN_SERIAL] SOURCES... DEPS ...): a GoogleTest executable registered with
# ctest. RUN_SERIAL: its tests run alone (ctest -j runs nothing beside them), for tests on the wall
# clock whose peers (a vehicle process at real time) must not be starved of CPU by other tests.
function(sortie_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  sortie_target_flags(${name})
  target_compile_definitions(${name} PRIVATE SORTIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SORTIE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  if(ARG_RUN_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()
