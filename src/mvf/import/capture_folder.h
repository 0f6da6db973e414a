// Every importer writes its capture folder through this: all at once or not at all.
#pragma once

#include <filesystem>
#include <functional>

#include "mvf/io/capture.h"

namespace mvf {

// Makes the capture folder `out`: `fill` writes the images (and meshes) into a staging folder
// beside it and returns the capture with paths relative to that folder; scene.json is written,
// the capture is read back with every image checked, and the staging folder is renamed to `out`.
// On any error the staging folder is removed and `out` is not created. Throws
// std::runtime_error when `out` exists and is not an empty folder.
void WriteCaptureFolder(const std::filesystem::path& out,
                        const std::function<Capture(const std::filesystem::path& staging)>& fill);

}  // namespace mvf
