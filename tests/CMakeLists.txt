# One GoogleTest executable per component folder, mirroring the source tree.
foreach(component dsl controllers world hw app)
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cc"
                                       "${CMAKE_CURRENT_SOURCE_DIR}/${component}/*/*_test.cc")
  if(_sources)
    if(component STREQUAL "hw")
      set(_deps sortie_hw sortie_hw_sim)
    else()
      set(_deps sortie_${component})
    endif()
    sortie_test(${component}_tests SOURCES ${_sources} DEPS ${_deps})
  endif()
endforeach()

sortie_test(layering_tests SOURCES layering/layering_test.cc layering/include_rules.cc DEPS)

if(SORTIE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(SORTIE_FUZZ)
  add_subdirectory(fuzz)
endif()
