#include "mvf/synth/rig_overlay.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "mvf/synth/texture.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

// `noise` (CV_32F in [0, 1], any size) resized to `size`.
cv::Mat NoiseOfSize(int cells, int octaves, const cv::Size& size, Rng& rng) {
  cv::Mat noise = ValueNoise(std::max(size.width, size.height), cells, octaves, rng);
  return noise(cv::Rect(0, 0, size.width, size.height)).clone();
}

// The outline of a finger rising from the bottom edge, tapering; `mirror` for the right one.
std::vector<cv::Point> FingerOutline(const cv::Size& size, bool mirror) {
  const double w = size.width, h = size.height;
  std::vector<cv::Point2d> outline = {{0.05 * w, h}, {0.24 * w, h}, {0.21 * w, 0.71 * h}, {0.11 * w, 0.69 * h}};
  std::vector<cv::Point> points;
  for (const cv::Point2d& p : outline) {
    points.emplace_back(static_cast<int>(std::lround(mirror ? w - 1 - p.x : p.x)), static_cast<int>(std::lround(p.y)));
  }
  return points;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(RigOverlayOptions, gripper, cable, backdrop_share, timestamp)

bool RigOverlayOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(!cable || gripper, "cable", cable, "needs gripper")
      .InRange("backdrop_share", backdrop_share, 0.0, 1.0);
}

RigOverlay::RigOverlay(const RigOverlayOptions& options, const cv::Size& size, int num_frames, Rng& rng)
    : options_(options), num_frames_(num_frames) {
  const double scale = size.width / 640.0;
  if (options.gripper) {
    // Dark anodised metal with ribbed rubber pads, two screws and a printed logo per finger,
    // shaded across its width.
    rig_color_ = cv::Mat(size, CV_32FC3, cv::Scalar::all(0));
    rig_mask_ = cv::Mat(size, CV_8U, cv::Scalar(0));
    const cv::Mat grain = NoiseOfSize(48, 3, size, rng);
    const double tint = rng.Uniform(0.15, 0.25);
    for (const bool mirror : {false, true}) {
      const std::vector<cv::Point> outline = FingerOutline(size, mirror);
      cv::Mat finger(size, CV_8U, cv::Scalar(0));
      cv::fillConvexPoly(finger, outline, cv::Scalar(255), cv::LINE_AA);
      const cv::Rect box = cv::boundingRect(outline) & cv::Rect(cv::Point(0, 0), size);
      for (int r = box.y; r < box.y + box.height; ++r) {
        for (int c = box.x; c < box.x + box.width; ++c) {
          if (!finger.at<std::uint8_t>(r, c)) continue;
          const double across = static_cast<double>(c - box.x) / box.width;
          const double shade = 0.75 + 0.35 * std::sin(M_PI * (mirror ? 1 - across : across));
          const double value = tint * shade + 0.08 * (grain.at<float>(r, c) - 0.5);
          rig_color_.at<cv::Vec3f>(r, c) = cv::Vec3f(value * 1.05, value, value * 0.95);
        }
      }
      // The rubber pad: the inner half of the finger's upper part, with ribs.
      const int pad_left = mirror ? box.x + 2 : box.x + box.width / 2, pad_right = mirror ? box.x + box.width / 2 : box.x + box.width - 2;
      const int rib = std::max(3, static_cast<int>(6 * scale));
      for (int r = box.y + rib; r < box.y + box.height * 2 / 3; r += rib) {
        cv::line(rig_color_, {pad_left, r}, {pad_right, r}, cv::Scalar::all(0.04), std::max(1, rib / 3), cv::LINE_AA);
        cv::line(rig_color_, {pad_left, r + rib / 2}, {pad_right, r + rib / 2}, cv::Scalar::all(0.3), 1, cv::LINE_AA);
      }
      // Two screws near the bottom and the logo between them.
      for (const double at : {0.3, 0.7}) {
        const cv::Point centre(box.x + static_cast<int>(at * box.width), box.y + box.height * 5 / 6);
        const int radius = std::max(3, static_cast<int>(7 * scale));
        cv::circle(rig_color_, centre, radius, cv::Scalar::all(0.6), cv::FILLED, cv::LINE_AA);
        cv::circle(rig_color_, centre, radius, cv::Scalar::all(0.1), 1, cv::LINE_AA);
        cv::line(rig_color_, centre - cv::Point(radius - 1, 0), centre + cv::Point(radius - 1, 0), cv::Scalar::all(0.05),
                 std::max(1, radius / 3), cv::LINE_AA);
      }
      cv::putText(rig_color_, "2F-85", {box.x + box.width / 5, box.y + box.height * 2 / 3 + static_cast<int>(14 * scale)},
                  cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale, cv::Scalar(0.85, 0.85, 0.9), std::max(1, static_cast<int>(scale)),
                  cv::LINE_AA);
      rig_mask_ |= finger;
    }
    if (options.cable) {
      // A black cable with a highlight, curving up from the bottom edge on the right.
      std::vector<cv::Point> curve;
      for (int k = 0; k <= 20; ++k) {
        const double t = k / 20.0;
        const double x = size.width * (0.86 + 0.1 * t * t), y = size.height * (1.0 - 0.45 * t);
        curve.emplace_back(static_cast<int>(x), static_cast<int>(y));
      }
      const int thickness = std::max(4, static_cast<int>(16 * scale));
      cv::polylines(rig_color_, curve, false, cv::Scalar::all(0.03), thickness, cv::LINE_AA);
      for (cv::Point& p : curve) p.x -= thickness / 4;
      cv::polylines(rig_color_, curve, false, cv::Scalar::all(0.35), std::max(1, thickness / 6), cv::LINE_AA);
      for (cv::Point& p : curve) p.x += thickness / 4;
      cv::polylines(rig_mask_, curve, false, cv::Scalar(255), thickness, cv::LINE_AA);
    }
    cv::threshold(rig_mask_, rig_mask_, 127, 255, cv::THRESH_BINARY);
  }
  if (options.backdrop_share > 0) {
    // A black cloth: folds (smooth noise) and a fine weave.
    const cv::Mat folds = NoiseOfSize(10, 3, size, rng), weave = NoiseOfSize(160, 1, size, rng);
    backdrop_ = cv::Mat(size, CV_32FC3);
    for (int r = 0; r < size.height; ++r) {
      for (int c = 0; c < size.width; ++c) {
        const float value = 0.04f + 0.16f * folds.at<float>(r, c) + 0.05f * (weave.at<float>(r, c) - 0.5f);
        backdrop_.at<cv::Vec3f>(r, c) = cv::Vec3f(value, value, value * 1.1f);
      }
    }
  }
}

bool RigOverlay::Any() const { return options_.gripper || options_.backdrop_share > 0 || options_.timestamp; }

void RigOverlay::Apply(int frame, const cv::Mat& background, cv::Mat* color, cv::Mat* depth, cv::Mat* instance) const {
  const int run = static_cast<int>(std::lround(options_.backdrop_share * num_frames_));
  const int first = (num_frames_ - run) / 2;
  if (!backdrop_.empty() && frame >= first && frame < first + run) {
    backdrop_.copyTo(*color, background);
    depth->setTo(0, background);
    instance->setTo(0, background);
  }
  if (!rig_mask_.empty()) {
    rig_color_.copyTo(*color, rig_mask_);
    depth->setTo(0, rig_mask_);
    instance->setTo(0, rig_mask_);
  }
  if (options_.timestamp) {
    // 30 frames a second from 14:05:07.000.
    const int ms = 7000 + frame * 1000 / 30;
    char text[64];
    std::snprintf(text, sizeof(text), "2026-12-23 14:05:%02d.%03d", (ms / 1000) % 60, ms % 1000);
    const double scale = color->cols / 640.0;
    cv::rectangle(*color, cv::Rect(0, 0, static_cast<int>(250 * scale), static_cast<int>(22 * scale)), cv::Scalar::all(0),
                  cv::FILLED);
    cv::putText(*color, text, {static_cast<int>(4 * scale), static_cast<int>(16 * scale)}, cv::FONT_HERSHEY_SIMPLEX,
                0.5 * scale, cv::Scalar::all(1.0), std::max(1, static_cast<int>(scale)), cv::LINE_AA);
  }
}

}  // namespace mvf
