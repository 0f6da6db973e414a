# What `cmake --install` puts where, the CMake package that downstream projects find, and the
# three Debian packages that `cpack` makes (docs/install.md). Components: `runtime` (the binary,
# the Python module, the man page, the bash completion, the docs), `dope` (the DOPE plugin, the
# only file that needs libtorch, which with what it pulls in adds 164 Debian packages and 464 MB
# to the runtime's) and `development` (the module libraries, their headers, the CMake package),
# as Debian splits a tool from its plugins and its -dev package. The viewer needs nothing
# installed: its script is embedded in the binary.
include(CMakePackageConfigHelpers)

get_property(MVF_LIBRARIES GLOBAL PROPERTY MVF_LIBRARIES)
# mvfusion::mvfusion: everything a program that runs the pipeline, reads a scene model, imports a
# recording or generates a capture links.
add_library(mvf_everything INTERFACE)
target_link_libraries(mvf_everything INTERFACE mvf_scene mvf_import mvf_synth)
set_target_properties(mvf_everything PROPERTIES EXPORT_NAME mvfusion)
install(TARGETS ${MVF_LIBRARIES} mvf_everything EXPORT mvfusionTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/mvf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mvfusion
  COMPONENT development FILES_MATCHING PATTERN "*.h"
  PATTERN cli EXCLUDE PATTERN python EXCLUDE PATTERN testdata EXCLUDE PATTERN viewer EXCLUDE
  PATTERN testing.h EXCLUDE)
set(MVF_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mvfusion)
install(EXPORT mvfusionTargets NAMESPACE mvfusion:: DESTINATION ${MVF_CMAKE_INSTALL_DIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mvfusionConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mvfusionConfig.cmake INSTALL_DESTINATION ${MVF_CMAKE_INSTALL_DIR})
# 0.x: a new minor version may change the interfaces.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mvfusionConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mvfusionConfig.cmake ${PROJECT_BINARY_DIR}/mvfusionConfigVersion.cmake
  DESTINATION ${MVF_CMAKE_INSTALL_DIR} COMPONENT development)

# The installed programs find the DOPE plugin relative to themselves, so that an install moved by
# `cmake --install --prefix` or DESTDIR still finds its own.
function(mvf_install_rpath target from)
  file(RELATIVE_PATH relative /${from} /${MVF_PLUGIN_INSTALL_DIR})
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/${relative}")
endfunction()
install(TARGETS mvfusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
mvf_install_rpath(mvfusion ${CMAKE_INSTALL_BINDIR})
if(MVF_WITH_DOPE)
  install(TARGETS mvf_dope LIBRARY DESTINATION ${MVF_PLUGIN_INSTALL_DIR} COMPONENT dope)
endif()
if(MVF_PYTHON)
  # Debian's interpreter reads <prefix>/lib/python3.X/dist-packages for /usr and /usr/local alike;
  # another one its site-packages.
  if(Python_EXECUTABLE STREQUAL "/usr/bin/python3" AND EXISTS /etc/debian_version)
    set(python_packages dist-packages)
  else()
    set(python_packages site-packages)
  endif()
  set(MVF_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${python_packages}
    CACHE PATH "Where `cmake --install` puts the Python module, relative to the prefix")
  install(TARGETS mvfusion_python LIBRARY DESTINATION ${MVF_PYTHON_INSTALL_DIR} COMPONENT runtime)
  mvf_install_rpath(mvfusion_python ${MVF_PYTHON_INSTALL_DIR})
endif()
install(FILES ${PROJECT_SOURCE_DIR}/src/mvf/cli/mvfusion-completion.bash
  DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME mvfusion COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
# Debian's place for the licence: /usr/share/doc/PACKAGE/copyright, one per package.
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/mvfusion
  RENAME copyright COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/libmvfusion-dev
  RENAME copyright COMPONENT development)
if(MVF_WITH_DOPE)
  install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/mvfusion-dope
    RENAME copyright COMPONENT dope)
endif()

# The man page, made by help2man from `mvfusion --help` and every command's --help (so that the
# help stays the one reference): mvfusion(1).
find_program(HELP2MAN_PROGRAM help2man)
if(HELP2MAN_PROGRAM AND NOT MVF_SANITIZE AND NOT MVF_FUZZ)
  set(MVF_MAN_PAGE ${PROJECT_BINARY_DIR}/man/mvfusion.1)
  add_custom_command(OUTPUT ${MVF_MAN_PAGE}
    COMMAND ${CMAKE_COMMAND} -DMVFUSION=$<TARGET_FILE:mvfusion> -DHELP2MAN=${HELP2MAN_PROGRAM}
            -DVERSION=${PROJECT_VERSION} -DOUTPUT=${MVF_MAN_PAGE} -P ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
    DEPENDS mvfusion ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
    COMMENT "Making the man page from mvfusion's --help")
  add_custom_target(man_page ALL DEPENDS ${MVF_MAN_PAGE})
  install(FILES ${MVF_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(STATUS "help2man not found: no man page")
endif()

# `cpack` (or `make package`): mvfusion_VERSION_ARCH.deb, mvfusion-dope_VERSION_ARCH.deb and
# libmvfusion-dev_VERSION_ARCH.deb. The library dependencies of the first two come from
# dpkg-shlibdeps, so that they name the Debian packages the binaries were linked against.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME mvfusion)
set(CPACK_PACKAGE_VENDOR mvfusion)
set(CPACK_PACKAGE_CONTACT "mvfusion developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "multi-level tabletop scene understanding from a robot's wrist-camera images")
set(MVF_DESCRIPTION "Refined camera poses and a dense coloured cloud, solid primitives for the unknown
objects and the 6-DoF poses of known ones, from the RGB images of a robot arm's wrist camera and
the arm's kinematic poses, in one scene model that planners load.")
# CPack puts the summary first and indents the rest as Debian's Description field wants.
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "${MVF_DESCRIPTION}

This package has the mvfusion command, its Python module (import mvfusion), the man page, the
bash completion and the documentation.")
set(CPACK_DEBIAN_DOPE_DESCRIPTION "${MVF_DESCRIPTION}

This package has the DOPE plugin: the keypoint detector of Level 3 that runs DOPE networks
(libtorch), which mvfusion loads when a run chooses --detector dope.")
set(CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION "${MVF_DESCRIPTION}

This package has the development files: the module libraries, their headers
(include/mvfusion/mvf/) and the CMake package: find_package(mvfusion), mvfusion::mvfusion.")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
if(MVF_WITH_DOPE)
  list(APPEND CPACK_COMPONENTS_ALL dope)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME mvfusion)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
if(MVF_PYTHON)  # what dpkg-shlibdeps cannot see: the Python module's interpreter (its ABI tag) and numpy
  math(EXPR python_next_minor "${Python_VERSION_MINOR} + 1")
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}~), \
python3 (<< ${Python_VERSION_MAJOR}.${python_next_minor}), python3-numpy")
endif()
# The DOPE plugin and the `--pose-refiner colmap` backend.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "mvfusion-dope, colmap")
set(CPACK_DEBIAN_DOPE_PACKAGE_NAME mvfusion-dope)
set(CPACK_DEBIAN_DOPE_PACKAGE_SECTION science)
set(CPACK_DEBIAN_DOPE_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_DOPE_PACKAGE_DEPENDS "mvfusion (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME libmvfusion-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
# The -dev packages of what mvfusionConfig.cmake finds (cmake/mvfusionConfig.cmake.in).
string(JOIN ", " CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS "mvfusion (= ${PROJECT_VERSION})" cmake pkg-config
  libeigen3-dev libopencv-dev libceres-dev libembree-dev libtbb-dev libtinyobjloader-dev libopen3d-dev
  nlohmann-json3-dev libspdlog-dev liboctomap-dev libtinygltf-dev libyaml-cpp-dev libsqlite3-dev libzstd-dev
  liblz4-dev libbz2-dev zlib1g-dev libfcl-dev libmujoco-dev libqhull-dev)
include(CPack)
cpack_add_component(runtime DISPLAY_NAME "mvfusion")
cpack_add_component(dope DISPLAY_NAME "mvfusion's DOPE plugin" DEPENDS runtime)
cpack_add_component(development DISPLAY_NAME "mvfusion development files" DEPENDS runtime)

# install/install_test: a temporary install used as a user would, and the packages' contents.
if(MVF_BUILD_TESTS AND MVF_PYTHON)
  add_test(NAME install/install_test COMMAND ${PROJECT_SOURCE_DIR}/cmake/install_test/run.sh ${PROJECT_BINARY_DIR}
    ${Python_EXECUTABLE} ${MVF_PYTHON_INSTALL_DIR})
  set_tests_properties(install/install_test PROPERTIES LABELS end_to_end TIMEOUT 600)
endif()
