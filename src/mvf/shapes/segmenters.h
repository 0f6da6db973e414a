// Level 2's per-view primitive segmenters, a registry (util/registry.h) of PrimitiveSegmenter
// (primitive_segmentation.h). Built in: "geometric" (the default). A learned segmenter (PS-CNN's
// classes are kept) joins as a file pair and one line in segmenters.cc.
#pragma once

#include "mvf/shapes/primitive_segmentation.h"
#include "mvf/util/registry.h"

namespace mvf {

using PrimitiveSegmenterRegistry = BackendRegistry<PrimitiveSegmenter>;

// The registry, with the built-in segmenters added on first use.
PrimitiveSegmenterRegistry& PrimitiveSegmenters();

}  // namespace mvf
