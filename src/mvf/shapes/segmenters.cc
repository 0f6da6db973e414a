#include "mvf/shapes/segmenters.h"

#include "mvf/util/registry_json.h"

namespace mvf {

PrimitiveSegmenterRegistry& PrimitiveSegmenters() {
  static PrimitiveSegmenterRegistry registry = [] {
    PrimitiveSegmenterRegistry segmenters("primitive segmenter");
    // One line per built-in segmenter.
    AddBackend<GeometricSegmenterOptions>(
        &segmenters, "geometric", "regions above the table split at depth jumps, creases and height steps",
        {[](const GeometricSegmenterOptions& o) -> std::unique_ptr<PrimitiveSegmenter> {
          return std::make_unique<GeometricSegmenter>(o);
        }});
    return segmenters;
  }();
  return registry;
}

}  // namespace mvf
