#include "mvf/synth/texture.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace mvf {

namespace {

cv::Scalar RandomColor(Rng& rng, double lo = 0, double hi = 255) {
  return cv::Scalar(rng.Uniform(lo, hi), rng.Uniform(lo, hi), rng.Uniform(lo, hi));
}

// Blends `a` and `b` per pixel by the single-channel weight map `t` in [0, 1].
cv::Mat Blend(const cv::Scalar& a, const cv::Scalar& b, const cv::Mat& t) {
  cv::Mat out(t.size(), CV_8UC3);
  for (int r = 0; r < t.rows; ++r) {
    const float* w = t.ptr<float>(r);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < t.cols; ++c) {
      for (int k = 0; k < 3; ++k) {
        o[c][k] = cv::saturate_cast<uchar>(a[k] + (b[k] - a[k]) * w[c]);
      }
    }
  }
  return out;
}

std::string RandomWord(Rng& rng, int min_length, int max_length) {
  static const char kLetters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ";
  std::string word;
  const int length = rng.UniformInt(min_length, max_length);
  for (int i = 0; i < length; ++i) word += kLetters[rng.UniformInt(0, 25)];
  return word;
}

void DrawRandomShapes(cv::Mat& image, int count, Rng& rng) {
  const int size = image.cols;
  for (int i = 0; i < count; ++i) {
    const cv::Point centre(rng.UniformInt(0, size - 1), rng.UniformInt(0, image.rows - 1));
    const int radius = rng.UniformInt(size / 60 + 2, size / 10 + 3);
    const cv::Scalar color = RandomColor(rng);
    switch (rng.UniformInt(0, 3)) {
      case 0:
        cv::circle(image, centre, radius, color, cv::FILLED, cv::LINE_AA);
        break;
      case 1:
        cv::rectangle(image, centre - cv::Point(radius, radius / 2), centre + cv::Point(radius, radius / 2),
                      color, cv::FILLED, cv::LINE_AA);
        break;
      case 2:
        cv::line(image, centre, centre + cv::Point(rng.UniformInt(-3, 3) * radius, rng.UniformInt(-3, 3) * radius),
                 color, std::max(1, radius / 4), cv::LINE_AA);
        break;
      default:
        cv::putText(image, RandomWord(rng, 2, 6), centre, cv::FONT_HERSHEY_SIMPLEX, radius / 12.0 + 0.3,
                    color, std::max(1, radius / 8), cv::LINE_AA);
    }
  }
}

}  // namespace

cv::Mat ValueNoise(int size, int cells, int octaves, Rng& rng) {
  cv::Mat sum = cv::Mat::zeros(size, size, CV_32F);
  double amplitude = 1, total = 0;
  for (int octave = 0; octave < octaves; ++octave) {
    const int n = std::max(2, cells << octave);
    cv::Mat grid(n, n, CV_32F);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) grid.at<float>(r, c) = static_cast<float>(rng.Uniform(0, 1));
    }
    cv::Mat up;
    cv::resize(grid, up, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    sum += amplitude * up;
    total += amplitude;
    amplitude *= 0.5;
  }
  sum /= total;
  cv::Mat clipped;
  cv::min(cv::max(sum, 0.0), 1.0, clipped);
  return clipped;
}

cv::Mat MakeWoodTexture(int size, Rng& rng) {
  const cv::Mat warp = ValueNoise(size, 4, 3, rng);
  const cv::Mat fine = ValueNoise(size, 32, 2, rng);
  const double frequency = rng.Uniform(25, 60);
  const int planks = rng.UniformInt(3, 7);
  std::vector<double> plank_offset(planks);
  for (double& offset : plank_offset) offset = rng.Uniform(0, 10);
  cv::Mat t(size, size, CV_32F);
  for (int r = 0; r < size; ++r) {
    const int plank = r * planks / size;
    for (int c = 0; c < size; ++c) {
      const double y = static_cast<double>(r) / size;
      const double grain = std::sin(2 * M_PI * (frequency * y + 3.0 * warp.at<float>(r, c) + plank_offset[plank]));
      double value = 0.5 + 0.3 * grain + 0.25 * (fine.at<float>(r, c) - 0.5);
      if ((r * planks) % size < planks * 2) value = 0.05;  // dark seam between planks
      t.at<float>(r, c) = static_cast<float>(std::clamp(value, 0.0, 1.0));
    }
  }
  const double hue = rng.Uniform(0.7, 1.3);
  const cv::Scalar dark(20 * hue, 45 * hue, 90 * hue), light(90 * hue, 150 * hue, 205 * hue);
  return Blend(dark, light, t);
}

cv::Mat MakeClothTexture(int size, Rng& rng) {
  const cv::Scalar a = RandomColor(rng, 40, 230), b = RandomColor(rng, 40, 230);
  const int period = rng.UniformInt(size / 24, size / 8);
  const bool checks = rng.Bernoulli(0.5);
  const cv::Mat fabric = ValueNoise(size, 64, 2, rng);
  cv::Mat t(size, size, CV_32F);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      const bool stripe = (c / period) % 2 == 0;
      const bool cell = checks ? (stripe != ((r / period) % 2 == 0)) : stripe;
      t.at<float>(r, c) = static_cast<float>(std::clamp((cell ? 0.85 : 0.15) + 0.3 * (fabric.at<float>(r, c) - 0.5), 0.0, 1.0));
    }
  }
  return Blend(a, b, t);
}

cv::Mat MakeWallTexture(int size, Rng& rng) {
  const cv::Scalar paint = RandomColor(rng, 150, 235);
  cv::Mat wall = Blend(paint * 0.85, paint, ValueNoise(size, 8, 4, rng));
  const int posters = rng.UniformInt(1, 3);
  for (int i = 0; i < posters; ++i) {
    const int w = rng.UniformInt(size / 8, size / 4), h = rng.UniformInt(size / 8, size / 4);
    const cv::Rect frame(rng.UniformInt(0, size - w - 1), rng.UniformInt(size / 4, size - h - 1), w, h);
    cv::Mat poster = MakeObjectTexture(std::max(w, h), rng);
    poster(cv::Rect(0, 0, w, h)).copyTo(wall(frame));
    cv::rectangle(wall, frame, cv::Scalar(30, 30, 30), 3);
  }
  return wall;
}

cv::Mat MakeCabinetTexture(int size, Rng& rng) {
  cv::Mat front;
  if (rng.Bernoulli(0.5)) {
    front = MakeWoodTexture(size, rng);
  } else {
    const cv::Scalar paint = RandomColor(rng, 90, 240);
    front = Blend(paint * 0.9, paint, ValueNoise(size, 16, 3, rng));
  }
  const cv::Scalar edge(25, 25, 25), handle = RandomColor(rng, 20, 200);
  const int inset = size / 14;
  for (int door = 0; door < 2; ++door) {
    const cv::Rect outline(door * size / 2 + 2, 2, size / 2 - 4, size - 4);
    cv::rectangle(front, outline, edge, 3);
    cv::rectangle(front, cv::Rect(outline.x + inset, outline.y + inset, outline.width - 2 * inset, outline.height - 2 * inset),
                  edge * 2, 2, cv::LINE_AA);
    const int x = door == 0 ? size / 2 - inset / 2 - 4 : size / 2 + inset / 2 - 2;
    cv::rectangle(front, cv::Rect(x, size / 2 - size / 10, 6, size / 5), handle, cv::FILLED);
  }
  return front;
}

cv::Mat MakeFloorTexture(int size, Rng& rng) {
  if (rng.Bernoulli(0.5)) {
    const cv::Scalar carpet = RandomColor(rng, 40, 160);
    return Blend(carpet * 0.6, carpet, ValueNoise(size, 64, 3, rng));
  }
  const cv::Scalar tile = RandomColor(rng, 120, 230);
  cv::Mat floor = Blend(tile * 0.8, tile, ValueNoise(size, 16, 3, rng));
  const int tiles = rng.UniformInt(2, 4);
  for (int i = 0; i <= tiles; ++i) {
    const int p = i * size / tiles;
    cv::line(floor, {p, 0}, {p, size}, tile * 0.4, 3);
    cv::line(floor, {0, p}, {size, p}, tile * 0.4, 3);
  }
  return floor;
}

cv::Mat MakeObjectTexture(int size, Rng& rng) {
  cv::Mat image = Blend(RandomColor(rng), RandomColor(rng), ValueNoise(size, 6, 4, rng));
  if (rng.Bernoulli(0.5)) {
    const int period = rng.UniformInt(size / 30 + 2, size / 8 + 3);
    const cv::Scalar color = RandomColor(rng);
    for (int x = 0; x < 2 * size; x += 2 * period) {
      cv::line(image, {x, 0}, {x - size, size}, color, period / 2 + 1, cv::LINE_AA);
    }
  }
  DrawRandomShapes(image, rng.UniformInt(30, 70), rng);
  return image;
}

cv::Mat MakeLabelTexture(int size, bool rotationally_symmetric, Rng& rng) {
  const cv::Scalar background = RandomColor(rng, 60, 255);
  cv::Mat label(size, size, CV_8UC3, background);
  const int bands = rng.UniformInt(3, 8);
  for (int i = 0; i < bands; ++i) {
    const int y = rng.UniformInt(0, size - 1), h = rng.UniformInt(size / 50 + 1, size / 8 + 2);
    cv::rectangle(label, cv::Rect(0, y, size, h), RandomColor(rng), cv::FILLED);
  }
  if (rotationally_symmetric) return label;
  // Brand word, small print and logos: what a textured-model detector latches on to.
  cv::putText(label, RandomWord(rng, 4, 7), {size / 20, size / 2}, cv::FONT_HERSHEY_DUPLEX,
              size / 260.0, RandomColor(rng, 0, 120), std::max(2, size / 120), cv::LINE_AA);
  for (int line = 0; line < 10; ++line) {
    cv::putText(label, RandomWord(rng, 3, 8) + " " + RandomWord(rng, 2, 9),
                {rng.UniformInt(0, size / 2), rng.UniformInt(size / 10, size - 5)},
                cv::FONT_HERSHEY_PLAIN, size / 400.0 + 0.5, RandomColor(rng, 0, 100), 1, cv::LINE_AA);
  }
  DrawRandomShapes(label, rng.UniformInt(8, 20), rng);
  return label;
}

}  // namespace mvf
