# Helpers that give every module, test and benchmark the same flags.

set(MVF_WARNINGS -Wall -Wextra -Wno-unknown-pragmas)

# mvf_add_library(NAME SRCS a.cc b.cc DEPS mvf_util ...)
# A module library `mvf_NAME`; its public dependencies are the arrows of docs/architecture.md.
# Installed and exported as `mvfusion::NAME` (cmake/install.cmake), its headers then under
# include/mvfusion/mvf/NAME/.
function(mvf_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_library(mvf_${name} STATIC ${ARG_SRCS})
  target_include_directories(mvf_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mvfusion>)
  target_compile_options(mvf_${name} PRIVATE ${MVF_WARNINGS})
  target_link_libraries(mvf_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(mvf_${name} PROPERTIES UNITY_BUILD ${MVF_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 6
    EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY MVF_LIBRARIES mvf_${name})
endfunction()

# mvf_add_test(MODULE/NAME [END_TO_END] DEPS ...): builds MODULE/NAME.cc into a gtest binary
# registered with ctest as MODULE/NAME, linked with the reseeding test main. END_TO_END marks the
# few tests that run whole levels on generated scenes: ctest label `end_to_end`; every other test
# binary is part of the target `unit_tests` (scripts/sanitize --quick builds and runs only those).
function(mvf_add_test path)
  if(NOT MVF_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "END_TO_END" "" "DEPS" ${ARGN})
  string(REPLACE "/" "_" target ${path})
  add_executable(${target} ${path}.cc)
  target_compile_options(${target} PRIVATE ${MVF_WARNINGS})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} mvf_testing)
  add_test(NAME ${path} COMMAND ${target})
  set_tests_properties(${path} PROPERTIES TIMEOUT 300)
  if(ARG_END_TO_END)
    set_tests_properties(${path} PROPERTIES LABELS end_to_end)
  else()
    if(NOT TARGET unit_tests)
      add_custom_target(unit_tests)
    endif()
    add_dependencies(unit_tests ${target})
  endif()
endfunction()

# mvf_add_benchmark(NAME SRCS ... DEPS ...)
function(mvf_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_compile_options(${name} PRIVATE ${MVF_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()
