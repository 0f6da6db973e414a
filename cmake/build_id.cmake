# cmake -DROOT=dir -DVERSION=x.y.z -DOUTPUT=file.cc -P build_id.cmake
# Writes a C++ source defining mvf::ProgramVersion() (CMakeLists.txt's project version, the one
# place it is defined) and mvf::BuildId() (the first 16 hex digits of a SHA-256 over the path and
# bytes of every file under ROOT/src), for util/version.h. The file is rewritten only when its text
# changes, so an unchanged tree recompiles nothing.
file(GLOB_RECURSE sources RELATIVE "${ROOT}" "${ROOT}/src/*")
list(SORT sources)
set(digests "")
foreach(source IN LISTS sources)
  file(SHA256 "${ROOT}/${source}" digest)
  string(APPEND digests "${source} ${digest}\n")
endforeach()
string(SHA256 id "${digests}")
string(SUBSTRING "${id}" 0 16 id)
set(text "#include \"mvf/util/version.h\"\n\nnamespace mvf {\n\nstd::string_view ProgramVersion() { return \"${VERSION}\"; }\nstd::string_view BuildId() { return \"${id}\"; }\n\n}  // namespace mvf\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
