// Text inside XML and HTML: the URDF and MoveIt exports (export/planner_exports.cc) and the pages
// (report/) escape names and captions with one function.
#pragma once

#include <string>
#include <string_view>

namespace mvf {

// `text` with &, <, > and " as entities: safe as element text and as a quoted attribute value.
std::string EscapeMarkup(std::string_view text);

}  // namespace mvf
