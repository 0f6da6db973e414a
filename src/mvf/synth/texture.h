// Procedural textures for the generator (CV_8UC3, BGR). All draw from the given Rng only.
#pragma once

#include <opencv2/core.hpp>

#include "mvf/util/random.h"

namespace mvf {

// Smooth noise in [0, 1]: octaves of bicubically upsampled random grids, `cells` across at the
// coarsest octave.
cv::Mat ValueNoise(int size, int cells, int octaves, Rng& rng);

// Wood grain planks (a table top).
cv::Mat MakeWoodTexture(int size, Rng& rng);
// A patterned table cloth: checks or stripes with fabric noise.
cv::Mat MakeClothTexture(int size, Rng& rng);
// Painted wall with faint noise and a few framed posters.
cv::Mat MakeWallTexture(int size, Rng& rng);
// A cabinet's front, one metre square: two doors with inset panels and handles, painted or wood.
cv::Mat MakeCabinetTexture(int size, Rng& rng);
// Floor tiles or carpet.
cv::Mat MakeFloorTexture(int size, Rng& rng);
// A busy object surface (unknown objects): coloured noise, shapes and stripes, rich in corners.
cv::Mat MakeObjectTexture(int size, Rng& rng);
// A grocery label: background colour, bands, a "brand" word and small text, logos. With
// `rotationally_symmetric`, only horizontal bands (a can that looks the same from every side).
cv::Mat MakeLabelTexture(int size, bool rotationally_symmetric, Rng& rng);

}  // namespace mvf
