# base: what every layer may include (DESIGN.md): the check header and the XML escaper. Header-only, std only.
add_library(sortie_base INTERFACE)
target_include_directories(sortie_base INTERFACE "${PROJECT_SOURCE_DIR}")
