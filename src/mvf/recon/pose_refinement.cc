#include "mvf/recon/pose_refinement.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/geometry/pnp.h"
#include "mvf/recon/camera_mask.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

// Triangulates every track with the given poses; returns the kept tracks (inlier observations
// only), their points and the index in `tracks` of each.
void TriangulateAll(const std::vector<Track>& tracks, const std::vector<FrameFeatures>& features,
                    const std::vector<const Camera*>& cameras, const std::vector<Rigid3d>& poses,
                    const TriangulationOptions& options, std::vector<Track>* kept, std::vector<Eigen::Vector3d>* points,
                    std::vector<int>* sources) {
  std::vector<std::optional<TriangulatedPoint>> triangulated(tracks.size());
  tbb::parallel_for(std::size_t{0}, tracks.size(), [&](std::size_t t) {
    std::vector<Eigen::Vector2d> pixels;
    std::vector<const Camera*> track_cameras;
    std::vector<Rigid3d> track_poses;
    for (const Observation& o : tracks[t].observations) {
      pixels.push_back(features[o.frame].keypoints[o.keypoint]);
      track_cameras.push_back(cameras[o.frame]);
      track_poses.push_back(poses[o.frame]);
    }
    triangulated[t] = TriangulateTrack(pixels, track_cameras, track_poses, options);
  });
  kept->clear();
  points->clear();
  sources->clear();
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (!triangulated[t]) continue;
    sources->push_back(static_cast<int>(t));
    Track track;
    for (std::size_t k = 0; k < tracks[t].observations.size(); ++k) {
      if (triangulated[t]->inliers[k]) track.observations.push_back(tracks[t].observations[k]);
    }
    kept->push_back(std::move(track));
    points->push_back(triangulated[t]->point);
  }
}

// Per frame, the observations `tracks` hold of it.
std::vector<int> ObservationsPerFrame(const std::vector<Track>& tracks, std::size_t n) {
  std::vector<int> observations(n, 0);
  for (const Track& track : tracks) {
    for (const Observation& o : track.observations) ++observations[o.frame];
  }
  return observations;
}

// Per frame, whether it is among `candidates` and far fewer tracks reach it than the median of
// them (under a quarter; none included).
std::vector<bool> WeakFrames(const std::vector<Track>& tracks, std::size_t n, const std::vector<int>& candidates) {
  std::vector<bool> weak(n, false);
  if (candidates.empty()) return weak;
  const std::vector<int> observations = ObservationsPerFrame(tracks, n);
  std::vector<int> sorted;
  for (const int f : candidates) sorted.push_back(observations[f]);
  const std::size_t middle = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
  for (const int f : candidates) weak[f] = 4 * observations[f] < sorted[middle] || observations[f] == 0;
  return weak;
}

// The track of each observation.
class TrackIndex {
 public:
  explicit TrackIndex(const std::vector<Track>& tracks) {
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      for (const Observation& o : tracks[t].observations) track_of_[Key(o.frame, o.keypoint)] = static_cast<int>(t);
    }
  }
  // The track that keypoint `keypoint` of frame `frame` belongs to, or -1.
  int Find(int frame, int keypoint) const {
    const auto found = track_of_.find(Key(frame, keypoint));
    return found == track_of_.end() ? -1 : found->second;
  }

 private:
  static std::int64_t Key(int frame, int keypoint) { return (static_cast<std::int64_t>(frame) << 32) | keypoint; }
  std::unordered_map<std::int64_t, int> track_of_;
};

struct Resection {
  Rigid3d world_from_camera;
  int inliers = 0;
  int correspondences = 0;
  int prior_inliers = 0;  // the correspondences that the kinematic pose fits as well
  int partners = 0;      // partner frames with at least 8 inliers
  double spread = 0;     // the smaller of the inliers' standard deviations along x and y over the image size
};

// Correspondences of one frame's keypoints with world points, and the partner frame each came
// through.
struct Correspondences {
  std::vector<cv::Point2f> pixels;
  std::vector<cv::Point3f> points;
  std::vector<int> partners;
  void Add(const Eigen::Vector2d& pixel, const Eigen::Vector3d& point, int partner) {
    pixels.emplace_back(pixel.x(), pixel.y());
    points.emplace_back(point.x(), point.y(), point.z());
    partners.push_back(partner);
  }
};

// PnP-RANSAC at `threshold_px` and its evidence, `prior` the frame's kinematic pose; nullopt under
// `min_inliers`.
std::optional<Resection> Resect(const Correspondences& c, const Camera& camera, const Rigid3d& prior,
                                double threshold_px, int min_inliers) {
  PnpRansacOptions pnp;
  pnp.min_inliers = min_inliers;
  pnp.threshold_px = threshold_px;
  const std::optional<PnpRansacResult> resected = SolvePnpRansac(c.points, c.pixels, camera, pnp);
  if (!resected) return std::nullopt;
  Resection resection;
  resection.world_from_camera = resected->camera_from_points.Inverse();
  resection.inliers = static_cast<int>(resected->inliers.size());
  resection.correspondences = static_cast<int>(c.pixels.size());
  const Rigid3d camera_from_world = prior.Inverse();
  for (std::size_t k = 0; k < c.pixels.size(); ++k) {
    const Eigen::Vector3d p = camera_from_world * Eigen::Vector3d(c.points[k].x, c.points[k].y, c.points[k].z);
    if (p.z() <= 0) continue;
    resection.prior_inliers += (camera.Project(p) - Eigen::Vector2d(c.pixels[k].x, c.pixels[k].y)).norm() <= threshold_px;
  }
  std::map<int, int> per_partner;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum_squares = Eigen::Vector2d::Zero();
  for (const int k : resected->inliers) {
    ++per_partner[c.partners[k]];
    const Eigen::Vector2d pixel(c.pixels[k].x, c.pixels[k].y);
    sum += pixel;
    sum_squares += pixel.cwiseProduct(pixel);
  }
  for (const auto& [partner, count] : per_partner) resection.partners += count >= 8;
  const Eigen::Vector2d mean = sum / resection.inliers;
  const Eigen::Vector2d deviation = (sum_squares / resection.inliers - mean.cwiseProduct(mean)).cwiseMax(0).cwiseSqrt();
  resection.spread = std::min(deviation.x() / camera.width, deviation.y() / camera.height);
  return resection;
}

// Frame `f` resected from its matches without the epipolar band to the points of its partners'
// tracks.
std::optional<Resection> ResectWithoutBand(int f, const std::vector<int>& partners,
                                           const std::vector<FrameFeatures>& features, const std::vector<Camera>& cameras,
                                           const std::vector<Rigid3d>& poses, const TrackIndex& track_of,
                                           const std::vector<Eigen::Vector3d>& points, const MatchingOptions& matching,
                                           double threshold_px) {
  Correspondences c;
  for (const int partner : partners) {
    for (const auto& [kf, kp] : MatchGuided(features[f], features[partner], cameras[f], cameras[partner], poses[f],
                                            poses[partner], std::numeric_limits<double>::infinity(), matching)) {
      const int track = track_of.Find(partner, kp);
      if (track >= 0) c.Add(features[f].keypoints[kf], points[track], partner);
    }
  }
  return Resect(c, cameras[f], poses[f], threshold_px, matching.min_inliers);
}

// Frame `f` resected from its own tracks (its guided matches) to their points where at least two
// other frames hold them. The band keeps a prior off along the baseline (it moves the epipolar
// lines little), and these matches are then true ones that put the frame where it really is.
std::optional<Resection> ResectFromTracks(int f, const std::vector<Track>& all_tracks, const std::vector<Track>& kept,
                                          const std::vector<int>& sources, const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<FrameFeatures>& features, const Camera& camera,
                                          const Rigid3d& prior, double threshold_px, int min_inliers) {
  Correspondences c;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    int others = 0, partner = -1;
    for (const Observation& o : kept[k].observations) {
      if (o.frame == f) continue;
      ++others;
      partner = o.frame;
    }
    if (others < 2) continue;
    for (const Observation& o : all_tracks[sources[k]].observations) {
      if (o.frame == f) c.Add(features[f].keypoints[o.keypoint], points[k], partner);
    }
  }
  return Resect(c, camera, prior, threshold_px, min_inliers);
}

// The per-axis spread of the corrections of `frames` (1.4826 x the median absolute component:
// robust to a few frames whose corrections are off).
PoseAccuracy CorrectionSpread(const std::vector<Rigid3d>& deltas, const std::vector<int>& frames) {
  std::vector<double> rotation, translation;
  for (const int f : frames) {
    const Eigen::Vector3d r = deltas[f].RotationVector() * 180 / M_PI;
    for (int k = 0; k < 3; ++k) {
      rotation.push_back(std::abs(r[k]));
      translation.push_back(std::abs(deltas[f].translation[k]));
    }
  }
  const auto median = [](std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  return {1.4826 * median(rotation), 1.4826 * median(translation)};
}

std::string FormatCorrection(double rotation_deg, double translation_m) {
  std::ostringstream text;
  text.precision(3);
  text << rotation_deg << " deg / " << 1000 * translation_m << " mm";
  return text.str();
}

// The 64x48 grey thumbnail (CV_32F, grey levels) that repeated images are found by.
cv::Mat Thumbnail(const cv::Mat& image) {
  cv::Mat grey, small;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, cv::Size(64, 48), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  return small;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(FrameScreeningOptions, min_feature_share, max_duplicate_difference, min_motion_m, min_motion_deg)

bool FrameScreeningOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InClosedOpen("min_feature_share", min_feature_share, 0.0, 1.0)
      .AtLeast("max_duplicate_difference", max_duplicate_difference, 0)
      .AtLeast("min_motion_m", min_motion_m, 0)
      .AtLeast("min_motion_deg", min_motion_deg, 0);
}

MVF_DEFINE_OPTIONS_JSON(ResectionEvidenceOptions, min_inliers, min_partners, min_spread)

bool ResectionEvidenceOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .AtLeast("min_inliers", min_inliers, 6)
      .AtLeast("min_partners", min_partners, 1)
      .InRange("min_spread", min_spread, 0.0, 0.5);
}

MVF_DEFINE_OPTIONS_JSON(PoseAccuracy, rotation_deg, translation_m)

MVF_DEFINE_OPTIONS_JSON(PoseRefinementOptions, features, camera_mask, pairs, matching, bundle_adjustment, screening, resection, unstated_accuracy, band_sigmas, min_triangulation_angle_deg, min_frame_observations, max_final_reprojection_px, max_correction_sigmas, max_hand_eye_rotation_deg, max_hand_eye_translation_m, suspect_sigmas, max_placement_ratio)

bool PoseRefinementOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("features", features)
      .Part("camera_mask", camera_mask)
      .Part("pairs", pairs)
      .Part("matching", matching)
      .Part("bundle_adjustment", bundle_adjustment)
      .Part("screening", screening)
      .Part("resection", resection)
      .Greater("unstated_accuracy.rotation_deg", unstated_accuracy.rotation_deg, 0)
      .Greater("unstated_accuracy.translation_m", unstated_accuracy.translation_m, 0)
      .Greater("band_sigmas", band_sigmas, 0)
      .InOpenClosed("min_triangulation_angle_deg", min_triangulation_angle_deg, 0.0, 45.0)
      .AtLeast("min_frame_observations", min_frame_observations, 1)
      .Greater("max_final_reprojection_px", max_final_reprojection_px, 0)
      .Greater("max_correction_sigmas", max_correction_sigmas, 0)
      .Greater("max_hand_eye_rotation_deg", max_hand_eye_rotation_deg, 0)
      .Greater("max_hand_eye_translation_m", max_hand_eye_translation_m, 0)
      .Greater("suspect_sigmas", suspect_sigmas, 0)
      .Greater("max_placement_ratio", max_placement_ratio, 0);
}

std::string PoseRefinementResult::BriefReport() const {
  const auto left_out = std::count_if(frames.begin(), frames.end(), [](const FrameRegistration& f) { return !f.registered; });
  const auto replaced = std::count_if(frames.begin(), frames.end(), [](const FrameRegistration& f) { return f.prior_replaced; });
  std::ostringstream text;
  text.precision(3);
  text << num_matched_pairs << "/" << num_pairs << " pairs matched, " << num_tracks << " tracks, " << num_observations
       << " observations, reprojection RMS " << initial_rms_px << " -> " << final_rms_px << " px; "
       << frames.size() - left_out << "/" << frames.size() << " frames registered";
  if (replaced > 0) text << " (" << replaced << " resected far from their kinematic poses)";
  const auto suspect = std::count_if(frames.begin(), frames.end(), [](const FrameRegistration& f) { return !f.suspect.empty(); });
  if (suspect > 0) text << ", " << suspect << " suspect (corrections beyond the arm's accuracy)";
  if (rigid_to_camera_share > 0) text << "; " << 100 * rigid_to_camera_share << "% of the image rigid to the camera, masked";
  if (placement) {
    text << (placement_warning.empty() ? "" : "; PLACEMENT WEAK") << "; placed in the world frame to "
         << FormatCorrection(placement->median.rotation_deg, placement->median.translation_m)
         << " per axis (arm errors correlated " << placement->correlation << " between frames, worth "
         << placement->independent_frames << " independent ones";
    if (placement->hand_eye.translation_m > 0) {
      text << "; hand-eye to " << FormatCorrection(placement->hand_eye.rotation_deg, placement->hand_eye.translation_m);
    }
    text << ")";
  }
  text << "; priors " << FormatCorrection(accuracy.rotation_deg, accuracy.translation_m)
       << (accuracy_stated ? " (stated)" : " (estimated)") << "; features " << features_s << " s, matching "
       << matching_s << " s, adjustment " << adjustment_s << " s";
  return text.str();
}

namespace {

// One capture's refinement. Run() is the method's outline, each step a member function over the
// state the steps share (as COLMAP's IncrementalMapper is): features; frames screened; pairs from
// the kinematic poses and what moves with the camera; guided matching; tracks triangulated from
// the priors; weak frames resected; the adjustment; frames left out or given their resection as
// prior and the whole adjusted again; the corrections judged. Lives for one RefinePoses call.
class Refinement {
 public:
  Refinement(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
             const std::vector<Rigid3d>& kinematic, const std::optional<PoseAccuracy>& stated_accuracy,
             const PoseRefinementOptions& options, const ProgressCallback& progress, const SharedSift& sift,
             const std::vector<int>& frame_numbers)
      : images_(images),
        cameras_(cameras),
        kinematic_(kinematic),
        stated_accuracy_(stated_accuracy),
        options_(options),
        progress_(progress),
        sift_(sift),
        frame_numbers_(frame_numbers),
        n_(static_cast<int>(images.size())),
        first_prior_(stated_accuracy.value_or(options.unstated_accuracy)),
        prior_(first_prior_),
        band_poses_(kinematic) {
    result_.frames.resize(n_);
    result_.accuracy_stated = stated_accuracy.has_value();
    for (const Camera& camera : cameras_) camera_pointers_.push_back(&camera);
  }

  PoseRefinementResult Run(const cv::Mat& given_mask) {
    Timer timer;
    ExtractAllFeatures();
    result_.features_s = timer.ElapsedSeconds();

    timer.Restart();
    ScreenFrames();
    pairs_ = SelectPairs();
    FindCameraMask(given_mask);
    MatchPairs({});
    SetTriangulationTolerance();
    InitProblem();
    BuildProblem(kinematic_, triangulation_);
    ResectFrames();
    result_.num_pairs = static_cast<int>(pairs_.size());
    result_.num_matched_pairs = static_cast<int>(
        std::count_if(matches_.begin(), matches_.end(), [](const PairMatches& m) { return !m.matches.empty(); }));
    result_.matching_s = timer.ElapsedSeconds();

    timer.Restart();
    if (progress_) progress_("adjustment", 0, 2);
    BundleAdjustmentResult adjusted = Adjust();
    if (LeaveOutOrReplaceBeyondPriors(&adjusted)) {
      std::vector<bool> replaced(n_);
      for (int f = 0; f < n_; ++f) replaced[f] = result_.frames[f].prior_replaced;
      prior_ = first_prior_;  // the bands the other pairs were matched with
      Rematch(replaced);
      BuildProblem(band_poses_, triangulation_);
      adjusted = Adjust();
    }
    if (progress_) progress_("adjustment", 2, 2);
    result_.adjustment_s = timer.ElapsedSeconds();
    WriteResult(adjusted);
    FlagRelativeMotions();
    AssessPlacement();
    return Verdict(adjusted);
  }

 private:
  // Frame `f` as the notes name it.
  std::string FrameName(int f) const {
    return "frame " + std::to_string(frame_numbers_.empty() ? f : frame_numbers_[f]);
  }

  bool Registered(int f) const { return result_.frames[f].registered; }

  // The registered frames whose prior is their kinematic pose (not a resection), in order.
  std::vector<int> FramesHeldByPriors() const {
    std::vector<int> frames;
    for (int f = 0; f < n_; ++f) {
      if (Registered(f) && !result_.frames[f].prior_replaced) frames.push_back(f);
    }
    return frames;
  }

  void LeaveOut(int f, const std::string& note) {
    result_.frames[f].registered = false;
    result_.frames[f].prior_replaced = false;
    result_.frames[f].note = note;
  }

  // Expected failures come back as a status with the kinematic poses.
  PoseRefinementResult Fail(PoseRefinementResult::Status status, const std::string& message) {
    result_.status = status;
    result_.status_message = message;
    result_.world_from_camera = kinematic_;
    result_.kinematic_camera_from_camera = Rigid3d();
    return std::move(result_);
  }

  // One more item of `stage` done, from whichever thread.
  void Report(const char* stage, std::size_t total) {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    ++done_;
    if (progress_) progress_(stage, done_, total);
  }

  void ExtractAllFeatures() {
    features_.resize(n_);
    thumbnails_.resize(n_);
    tbb::parallel_for(0, n_, [&](int i) {
      features_[i] = ExtractFeatures(images_[i], sift_.Frame(i), options_.features);
      thumbnails_[i] = Thumbnail(images_[i]);
      Report("features", n_);
    });
    for (const FrameFeatures& f : features_) keypoint_counts_.push_back(static_cast<int>(f.keypoints.size()));
  }

  // Images without features, and an image that repeats its predecessor's although the arm moved.
  void ScreenFrames() {
    std::vector<int> sorted_counts = keypoint_counts_;
    std::nth_element(sorted_counts.begin(), sorted_counts.begin() + n_ / 2, sorted_counts.end());
    const int median_count = sorted_counts[n_ / 2];
    for (int f = 0; f < n_; ++f) {
      if (keypoint_counts_[f] <
          std::max<double>(options_.matching.min_inliers, options_.screening.min_feature_share * median_count)) {
        ++featureless_;
        LeaveOut(f, "only " + std::to_string(keypoint_counts_[f]) + " features (the median frame has " +
                        std::to_string(median_count) + "): a dark, blurred or bare image");
      }
    }
    for (int f = 1; f < n_; ++f) {
      if (!Registered(f) || !Registered(f - 1)) continue;
      const double difference = cv::mean(cv::abs(thumbnails_[f] - thumbnails_[f - 1]))[0];
      const double moved_deg = RotationDistanceDeg(kinematic_[f], kinematic_[f - 1]);
      const double moved_m = (kinematic_[f].translation - kinematic_[f - 1].translation).norm();
      if (difference < options_.screening.max_duplicate_difference &&
          (moved_deg >= options_.screening.min_motion_deg || moved_m >= options_.screening.min_motion_m)) {
        LeaveOut(f, "the same image as " + FrameName(f - 1) + " although the arm moved " +
                        FormatCorrection(moved_deg, moved_m) + " between them: a pose that does not belong to its image");
      }
    }
  }

  // The epipolar band of a pair: band_sigmas times the offset the priors allow at the depth
  // where the pair's optical axes meet (both frames' errors, per axis, hence the sqrt(2)).
  double BandPx(const ImagePair& pair) const {
    const Camera& camera = cameras_[pair.b];
    const double rotation = prior_.rotation_deg * M_PI / 180;
    const double translation = prior_.translation_m / std::max(pair.depth_m, 0.05);
    const double sigma = std::sqrt(camera.fx * camera.fy) * std::sqrt(2 * (rotation * rotation + translation * translation));
    return std::max(options_.band_sigmas * sigma, 2 * ImageScale(camera));
  }

  // Pairs among the registered frames, from the band poses.
  std::vector<ImagePair> SelectPairs() const {
    std::vector<int> usable;
    std::vector<Rigid3d> usable_poses;
    std::vector<Camera> usable_cameras;
    for (int f = 0; f < n_; ++f) {
      if (!Registered(f)) continue;
      usable.push_back(f);
      usable_poses.push_back(band_poses_[f]);
      usable_cameras.push_back(cameras_[f]);
    }
    std::vector<ImagePair> pairs = SelectImagePairs(usable_poses, usable_cameras, options_.pairs);
    for (ImagePair& pair : pairs) pair = {usable[pair.a], usable[pair.b], pair.depth_m};
    return pairs;
  }

  // What moves with the camera (camera_mask.h), with the capture's own mask: no feature there
  // takes part. Found for a capture of one camera.
  void FindCameraMask(const cv::Mat& given_mask) {
    const bool one_camera =
        std::all_of(cameras_.begin(), cameras_.end(), [&](const Camera& c) { return c == cameras_[0]; });
    if (one_camera) {
      CameraMaskResult found = FindRigidToCamera(features_, cameras_[0], kinematic_, pairs_, options_.camera_mask);
      TrimToConstantPixels(images_, cameras_[0], options_.camera_mask, &found.masks);
      AddConstantPixels(images_, options_.camera_mask, &found.masks);
      result_.camera_masks = std::move(found.masks);
      result_.rigid_to_camera_share = result_.camera_masks.MaskedShare();
    }
    if (!given_mask.empty()) {
      THROW_CHECK(given_mask.type() == CV_8U && std::all_of(cameras_.begin(), cameras_.end(), [&](const Camera& c) {
                    return c.width == given_mask.cols && c.height == given_mask.rows;
                  }));
      CameraMasks& masks = result_.camera_masks;
      masks.given = masks.given.empty() ? given_mask.clone() : (masks.given & given_mask);
      masks.capture = masks.capture.empty() ? given_mask.clone() : (masks.capture & given_mask);
    }
    if (!result_.camera_masks.Empty()) {
      tbb::parallel_for(0, n_, [&](int f) { features_[f] = FeaturesInMask(features_[f], result_.camera_masks.Frame(f)); });
      for (int f = 0; f < n_; ++f) keypoint_counts_[f] = static_cast<int>(features_[f].keypoints.size());
    }
  }

  // The pairs in `redo` (all where empty) matched in their bands.
  void MatchPairs(const std::vector<bool>& redo) {
    matches_.resize(pairs_.size());
    done_ = 0;
    tbb::parallel_for(std::size_t{0}, pairs_.size(), [&](std::size_t p) {
      const auto [a, b, depth] = pairs_[p];
      if (redo.empty() || redo[p]) {
        matches_[p] = {a, b, MatchGuided(features_[a], features_[b], cameras_[a], cameras_[b], band_poses_[a],
                                         band_poses_[b], BandPx(pairs_[p]), options_.matching)};
        // Only where something rigid to the camera was found: on a capture without, such matches
        // are scene points near the pair's horopter (dropping them cost the dense cloud 0.009 of
        // F at 2 mm on the benchmark's clean scenes).
        if (result_.rigid_to_camera_share > 0 && cameras_[a] == cameras_[b]) {
          DropStaticMatches(features_[a], features_[b], cameras_[a], kinematic_[a], kinematic_[b], depth,
                            options_.camera_mask, &matches_[p].matches);
        }
      }
      Report("matching", pairs_.size());
    });
  }

  // The pairs chosen again among the registered frames from the band poses (a left-out frame's
  // partners get others); new pairs and those of the frames in `touched` are matched again.
  void Rematch(const std::vector<bool>& touched) {
    std::map<std::pair<int, int>, PairMatches> earlier;
    for (std::size_t p = 0; p < pairs_.size(); ++p) earlier[{pairs_[p].a, pairs_[p].b}] = std::move(matches_[p]);
    pairs_ = SelectPairs();
    matches_.assign(pairs_.size(), PairMatches{});
    std::vector<bool> redo(pairs_.size(), false);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto found = earlier.find({pairs_[p].a, pairs_[p].b});
      redo[p] = found == earlier.end() || touched[pairs_[p].a] || touched[pairs_[p].b];
      if (!redo[p]) matches_[p] = std::move(found->second);
    }
    MatchPairs(redo);
  }

  // Before the adjustment, a track is triangulated within the median pair's band.
  void SetTriangulationTolerance() {
    triangulation_.min_angle_deg = options_.min_triangulation_angle_deg;
    std::vector<double> bands;
    for (const ImagePair& pair : pairs_) bands.push_back(BandPx(pair));
    if (!bands.empty()) {
      std::nth_element(bands.begin(), bands.begin() + bands.size() / 2, bands.end());
      triangulation_.max_reprojection_px = bands[bands.size() / 2];
    }
  }

  void InitProblem() {
    problem_.kinematic_world_from_camera = kinematic_;
    problem_.prior_scale.assign(n_, 1.0);
    problem_.cameras = camera_pointers_;
    for (const FrameFeatures& f : features_) problem_.keypoints.push_back(f.keypoints);
  }

  // Tracks of the registered frames' matches, triangulated from `poses`.
  void BuildProblem(const std::vector<Rigid3d>& poses, const TriangulationOptions& tolerance) {
    std::vector<PairMatches> kept;
    for (const PairMatches& m : matches_) {
      if (Registered(m.frame_a) && Registered(m.frame_b)) kept.push_back(m);
    }
    all_tracks_ = BuildTracks(kept, keypoint_counts_);
    TriangulateAll(all_tracks_, features_, camera_pointers_, poses, tolerance, &problem_.tracks, &problem_.points,
                   &track_sources_);
  }

  // The kinematic pose of `f` replaced by its strong resection: held by its images (the
  // resection is good to a few times the priors at best), not by the arm.
  void ReplacePrior(int f) {
    const Resection& resection = *strong_resections_[f];
    const double off_deg = RotationDistanceDeg(resection.world_from_camera, kinematic_[f]);
    const double off_m = (resection.world_from_camera.translation - kinematic_[f].translation).norm();
    std::ostringstream note;
    note.precision(2);
    note << "its images put it " << FormatCorrection(off_deg, off_m)
         << " from its kinematic pose: the pose was replaced by a resection (" << resection.inliers << " matches with "
         << resection.partners << " frames, spread " << resection.spread << ")";
    problem_.kinematic_world_from_camera[f] = resection.world_from_camera;
    problem_.prior_scale[f] = options_.max_correction_sigmas;
    band_poses_[f] = resection.world_from_camera;
    result_.frames[f].prior_replaced = true;
    result_.frames[f].note = note.str();
  }

  // A frame that far fewer tracks reach than the median frame (weak) has a prior that the
  // epipolar band disagrees with: a few sigmas off moves its true matches out of the band. Such a
  // frame is matched again without the band (with its pairs and its neighbours in capture order)
  // and resected to its partners' track points (triangulated from their priors, so the hand-eye
  // error is common to both); every other frame is resected from its own tracks. Near its prior,
  // a weak frame's resection replaces that prior for the band; far from it (beyond
  // max_correction_sigmas), the resection replaces the prior itself when the evidence is strong
  // (enough inliers, spread over the image, from several partners), and a weak frame is left out
  // when it is not. Those resected are matched again, and the tracks built again.
  void ResectFrames() {
    const double max_sigmas = options_.max_correction_sigmas;
    strong_resections_.assign(n_, std::nullopt);
    std::vector<int> registered_frames;
    for (int f = 0; f < n_; ++f) {
      if (Registered(f)) registered_frames.push_back(f);
    }
    const std::vector<bool> weak = WeakFrames(problem_.tracks, n_, registered_frames);
    std::vector<std::optional<Resection>> resections(n_);
    // The points come from the priors, so they are as far off as the priors allow: the PnP
    // threshold is half the triangulation tolerance (at least 4 px at 640x480).
    const auto pnp_threshold = [&](int f) {
      return std::max(4 * ImageScale(cameras_[f]), triangulation_.max_reprojection_px / 2);
    };
    {
      const TrackIndex track_of(problem_.tracks);
      tbb::parallel_for(std::size_t{0}, registered_frames.size(), [&](std::size_t k) {
        const int f = registered_frames[k];
        if (!weak[f]) {
          resections[f] = ResectFromTracks(f, all_tracks_, problem_.tracks, track_sources_, problem_.points, features_,
                                           cameras_[f], kinematic_[f], pnp_threshold(f), options_.matching.min_inliers);
          return;
        }
        std::set<int> partners;
        for (const ImagePair& pair : pairs_) {
          if (pair.a == f || pair.b == f) partners.insert(pair.a == f ? pair.b : pair.a);
        }
        for (const int g : {f - 2, f - 1, f + 1, f + 2}) {
          if (g >= 0 && g < n_ && Registered(g)) partners.insert(g);
        }
        resections[f] = ResectWithoutBand(f, std::vector<int>(partners.begin(), partners.end()), features_, cameras_,
                                          kinematic_, track_of, problem_.points, options_.matching, pnp_threshold(f));
      });
    }

    std::vector<bool> resected_frame(n_, false);
    for (const int f : registered_frames) {
      const std::optional<Resection>& resected = resections[f];
      if (!resected) continue;  // judged by its observations after the adjustment
      const double off_deg = RotationDistanceDeg(resected->world_from_camera, kinematic_[f]);
      const double off_m = (resected->world_from_camera.translation - kinematic_[f].translation).norm();
      const bool near = off_deg <= max_sigmas * prior_.rotation_deg && off_m <= max_sigmas * prior_.translation_m;
      // Far from the prior is a contradiction only where the resection fits at least twice as many
      // matches as the kinematic pose (where the pose fits them about as well, as a narrow field of
      // view lets a rotation pass for a translation, the images do not tell the two apart). Strong:
      // many inliers from several frames, spread over the image.
      const bool contradicted = !near && 2 * resected->prior_inliers <= resected->inliers;
      const bool strong = resected->inliers >= options_.resection.min_inliers &&
                          resected->partners >= options_.resection.min_partners &&
                          resected->spread >= options_.resection.min_spread;
      // A frame its tracks reach is acted on only when most of its own matches contradict its prior
      // on strong evidence (on less, a neighbour's bad prior can bend the points it is resected to,
      // and RANSAC can find a far pose that a minority of them fit).
      if (!weak[f] && (!contradicted || !strong || 2 * resected->inliers < resected->correspondences)) continue;
      if (!near && !contradicted) continue;  // a weak frame whose prior its images do not contradict
      if (strong) strong_resections_[f] = resected;
      if (near) {
        band_poses_[f] = resected->world_from_camera;
        resected_frame[f] = true;
      } else if (strong) {
        resected_frame[f] = true;
        ReplacePrior(f);
      } else {
        std::ostringstream evidence;
        evidence.precision(2);
        evidence << resected->inliers << " matches with " << resected->partners << " frames, spread " << resected->spread;
        LeaveOut(f, "its images match its neighbours only " + FormatCorrection(off_deg, off_m) +
                        " from its kinematic pose, with too little evidence to correct it (" + evidence.str() + ")");
      }
    }
    if (std::find(resected_frame.begin(), resected_frame.end(), true) != resected_frame.end() ||
        std::any_of(registered_frames.begin(), registered_frames.end(), [&](int f) { return !Registered(f); })) {
      Rematch(resected_frame);
      BuildProblem(band_poses_, triangulation_);
    }
  }

  // The adjustment of the problem as it stands, from the priors: a first round of a few
  // iterations (it only has to bring the outliers out); the tracks triangulated again from its
  // poses, observations that still reproject beyond max_final_reprojection_px dropped; the second
  // round from the first's result; and where the capture states no accuracy, a third on the
  // spread of the second's corrections (the arm's accuracy as the images see it).
  BundleAdjustmentResult Adjust() {
    BundleAdjustmentOptions first_round = options_.bundle_adjustment;
    first_round.max_iterations = std::min(first_round.max_iterations, 10);
    TriangulationOptions strict = triangulation_;
    strict.max_reprojection_px = options_.max_final_reprojection_px * ImageScale(cameras_[0]);
    // Every observation left after the first round is within max_final_reprojection_px: the loss
    // need not cut them off any more, and with all of them in its quadratic part LM converges in a
    // few iterations (at 1 px, Ceres's robust step kept the trust-region ratio at 2 and took 50
    // iterations).
    BundleAdjustmentOptions final_round = options_.bundle_adjustment;
    final_round.loss_scale_px = std::max(final_round.loss_scale_px, strict.max_reprojection_px);

    prior_ = first_prior_;
    problem_.prior = prior_;
    BundleAdjustmentResult first = RunBundleAdjustment(problem_, first_round);
    result_.initial_rms_px = first.initial_rms_px;
    TriangulateAll(all_tracks_, features_, camera_pointers_, first.world_from_camera, strict, &problem_.tracks,
                   &problem_.points, &track_sources_);
    if (progress_) progress_("adjustment", 1, 2);
    BundleAdjustmentResult adjusted = RunBundleAdjustment(problem_, final_round, &first);
    const std::vector<int> counts = ObservationsPerFrame(problem_.tracks, n_);
    std::vector<int> well_observed;
    for (int f = 0; f < n_; ++f) {
      if (Registered(f) && !result_.frames[f].prior_replaced && counts[f] >= 50) well_observed.push_back(f);
    }
    result_.estimated_accuracy.reset();
    if (well_observed.size() >= 5) result_.estimated_accuracy = CorrectionSpread(adjusted.deltas, well_observed);
    if (!stated_accuracy_ && result_.estimated_accuracy) {
      // Bounded below: the images cannot tell corrections much under the reprojection noise.
      prior_ = {std::max(result_.estimated_accuracy->rotation_deg, 0.01),
                std::max(result_.estimated_accuracy->translation_m, 0.0001)};
      problem_.prior = prior_;
      adjusted = RunBundleAdjustment(problem_, final_round, &adjusted);
    }
    return adjusted;
  }

  // Frames the images no longer reach are left out; a frame whose correction is beyond the
  // priors gets its strong resection as its prior, or is left out without one. Whether any was:
  // then the pairs are chosen again among the registered frames (a left-out frame's partners get
  // others), the new ones matched with the bands of the first priors, and the whole adjusted
  // again from the priors, so that the frames left out leave no trace in the first round, the
  // retriangulation or the estimated accuracy of the others (5 bad frames of 60, the others
  // against a run without the 4 that cannot be placed: 0.0131 -> 0.0034 deg, 0.266 -> 0.030 mm
  // with the accuracy estimated; 0.0110 -> 0.0148 deg, 0.117 -> 0.142 mm stated; about a second
  // more; docs/benchmarks.md).
  bool LeaveOutOrReplaceBeyondPriors(BundleAdjustmentResult* adjusted) {
    const double max_sigmas = options_.max_correction_sigmas;
    bool changed = false;
    const std::vector<int> counts = ObservationsPerFrame(problem_.tracks, n_);
    for (int f = 0; f < n_; ++f) {
      if (!Registered(f)) continue;
      const double scale = problem_.prior_scale[f];
      const double rotation_deg = RotationDistanceDeg(adjusted->deltas[f], Rigid3d());
      const double translation_m = adjusted->deltas[f].translation.norm();
      const double area = static_cast<double>(cameras_[f].width) * cameras_[f].height / (640.0 * 480.0);
      const int min_observations =
          std::max(1, static_cast<int>(std::ceil(options_.min_frame_observations * std::min(1.0, area))));
      if (counts[f] < min_observations) {
        // A handful of tracks is more likely chance than a view.
        LeaveOut(f, counts[f] == 0 ? "it matches no other frame: a view of something else, past the table, or without texture"
                                   : "it matches its neighbours too little to be registered (" +
                                         std::to_string(counts[f]) +
                                         " observations): a view of something else, past the table, or without texture");
        changed = true;
      } else if (rotation_deg > max_sigmas * scale * prior_.rotation_deg ||
                 translation_m > max_sigmas * scale * prior_.translation_m) {
        if (strong_resections_[f] && !result_.frames[f].prior_replaced) {
          ReplacePrior(f);
          adjusted->deltas[f] = Rigid3d();
          adjusted->world_from_camera[f] = band_poses_[f];
        } else {
          LeaveOut(f, "its images need a correction of " + FormatCorrection(rotation_deg, translation_m) +
                          ", beyond the priors (" + FormatCorrection(prior_.rotation_deg, prior_.translation_m) +
                          " per axis)");
        }
        changed = true;
      }
    }
    return changed;
  }

  // The poses, each registered frame's correction (against the accuracy its prior had: a replaced
  // prior's is the resection's, held with wider sigmas, its correction from that pose) and
  // suspect flag, the sparse cloud with its visibility, and per-frame depth ranges.
  void WriteResult(const BundleAdjustmentResult& adjusted) {
    result_.accuracy = prior_;
    result_.final_rms_px = adjusted.final_rms_px;
    result_.world_from_camera = adjusted.world_from_camera;
    for (int f = 0; f < n_; ++f) {
      if (!Registered(f)) result_.world_from_camera[f] = kinematic_[f];
    }
    result_.kinematic_camera_from_camera = adjusted.kinematic_camera_from_camera;
    for (int f = 0; f < n_; ++f) {
      if (!Registered(f)) continue;
      const double rotation_deg = RotationDistanceDeg(adjusted.deltas[f], Rigid3d());
      const double translation_m = adjusted.deltas[f].translation.norm();
      const double scale = problem_.prior_scale[f];
      const FrameRegistration::Correction correction{
          rotation_deg, translation_m,
          Sigmas(adjusted.deltas[f], {scale * prior_.rotation_deg, scale * prior_.translation_m})};
      result_.frames[f].correction = correction;
      if (correction.sigmas > options_.suspect_sigmas) {
        std::ostringstream why;
        why.precision(2);
        why << "its images correct its pose by " << FormatCorrection(rotation_deg, translation_m) << ", "
            << correction.sigmas << " sigmas of the priors: more than the arm's accuracy makes likely (something that "
            << "moves with the camera, or a pose that does not belong to its image)";
        result_.frames[f].suspect = why.str();
      }
    }
    result_.num_tracks = static_cast<int>(problem_.tracks.size());
    result_.observations = ObservationsPerFrame(problem_.tracks, n_);
    for (std::size_t t = 0; t < problem_.tracks.size(); ++t) {
      Eigen::Vector3f color = Eigen::Vector3f::Zero();
      std::vector<int> frames;
      for (const Observation& o : problem_.tracks[t].observations) {
        color += features_[o.frame].colors[o.keypoint];
        frames.push_back(o.frame);
        ++result_.num_observations;
      }
      result_.sparse_points.points.push_back(problem_.points[t].cast<float>());
      result_.sparse_points.colors.push_back(color / static_cast<float>(problem_.tracks[t].observations.size()));
      result_.visibility.points.push_back(problem_.points[t].cast<float>());
      result_.visibility.frames.push_back(std::move(frames));
    }
    result_.depth_ranges = DepthRangesFromSparsePoints(result_.world_from_camera, result_.visibility);
  }

  // The arm's relative motions are the part of its poses that a smooth joint error (a real arm's)
  // leaves nearly exact: a frame's correction can stay within the priors while the motion to its
  // neighbours changes far beyond what the others' changes do, as an arc that something moving
  // with the camera pulls along does (1.0-1.4 deg per step where the rest changed 0.04-0.2). Per
  // pair of consecutive registered frames (neither with a replaced prior: its arm motion is the
  // bad one), the refined relative motion against the arm's (with the hand-eye offset), in units
  // of the robust spread of those changes over the scan (CorrectionSpread; at least 0.01 deg /
  // 0.1 mm per axis); a frame whose motions to both neighbours (its one, at an end) are
  // beyond suspect_sigmas is flagged suspect, with the larger.
  void FlagRelativeMotions() {
    const std::vector<int> frames = FramesHeldByPriors();
    if (frames.size() < 6) return;
    const Rigid3d& hand_eye = result_.kinematic_camera_from_camera;
    std::vector<Rigid3d> changes;  // per consecutive pair of `frames`
    for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
      const int f = frames[k], g = frames[k + 1];
      const Rigid3d arm = (kinematic_[f] * hand_eye).Inverse() * (kinematic_[g] * hand_eye);
      changes.push_back(arm.Inverse() * (result_.world_from_camera[f].Inverse() * result_.world_from_camera[g]));
    }
    std::vector<int> all(changes.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    const PoseAccuracy measured = CorrectionSpread(changes, all);
    const PoseAccuracy spread{std::max(measured.rotation_deg, 0.01), std::max(measured.translation_m, 0.0001)};
    std::vector<double> sigmas;
    for (const Rigid3d& change : changes) sigmas.push_back(Sigmas(change, spread));
    const double beyond = options_.suspect_sigmas;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const bool before = k > 0, after = k + 1 < frames.size();
      if ((before && sigmas[k - 1] <= beyond) || (after && sigmas[k] <= beyond)) continue;
      const std::size_t worst = !before ? k : !after ? k - 1 : (sigmas[k - 1] > sigmas[k] ? k - 1 : k);
      std::ostringstream why;
      why.precision(2);
      why << "its motion " << (worst == k ? "to " + FrameName(frames[k + 1]) : "from " + FrameName(frames[k - 1]))
          << " differs from the arm's by " << FormatCorrection(RotationDistanceDeg(changes[worst], Rigid3d()), changes[worst].translation.norm())
          << ", " << sigmas[worst] << " times the spread of the scan's ("
          << FormatCorrection(spread.rotation_deg, spread.translation_m)
          << " per axis): the images and the arm disagree on its path (something that moves with the camera pulled it, "
          << "or the arm's reading is off in time)";
      std::string& suspect = result_.frames[frames[k]].suspect;
      suspect += (suspect.empty() ? "" : "; and ") + why.str();
    }
  }

  // How well the priors place the scan in the world frame (placement_accuracy.h), from the frames
  // they hold.
  void AssessPlacement() {
    PlacementInput input;
    input.kinematic_world_from_camera = &kinematic_;
    input.world_from_camera = &result_.world_from_camera;
    input.kinematic_camera_from_camera = result_.kinematic_camera_from_camera;
    input.frames = FramesHeldByPriors();
    if (input.frames.size() < 8) return;
    input.prior = prior_;
    if (options_.bundle_adjustment.estimate_hand_eye) {
      input.hand_eye_prior = PoseAccuracy{options_.bundle_adjustment.hand_eye_prior_rotation_deg,
                                          options_.bundle_adjustment.hand_eye_prior_translation_m};
    }
    const PlacementAccuracy placement = EstimatePlacementAccuracy(input);
    for (std::size_t k = 0; k < input.frames.size(); ++k) result_.frames[input.frames[k]].placement = placement.frames[k];
    // The refined poses are worth more than the kinematic ones in the world frame only where they
    // are placed better than the arm placed each frame (generated scenes, 4 seeds: independent
    // errors 0.65-0.78 of the arm's sigma, errors smooth over 10 frames 1.3-1.45; docs/benchmarks.md,
    // Level 1).
    const double rotation_ratio = placement.median.rotation_deg / prior_.rotation_deg;
    const double translation_ratio = placement.median.translation_m / prior_.translation_m;
    if (std::max(rotation_ratio, translation_ratio) >= options_.max_placement_ratio) {
      std::ostringstream why;
      why.precision(2);
      const bool hand_eye = input.hand_eye_prior.has_value();
      why << "the priors place the refined scan in the world frame to "
          << FormatCorrection(placement.median.rotation_deg, placement.median.translation_m)
          << " per axis, no better than the arm placed each frame ("
          << FormatCorrection(prior_.rotation_deg, prior_.translation_m)
          << "): the arm's errors are alike from frame to frame (correlation " << placement.correlation
          << ", the evidence of " << placement.independent_frames << " independent frames for the "
          << (hand_eye ? "13 parameters that place the scan and its hand-eye offset" : "7 parameters that place the scan")
          << "), so the images fix the poses relative to each other but not where the whole scan lies; its positions in "
          << "the world frame may be farther from the truth than the kinematic ones (a path over more heights and wrist "
          << "angles places it better"
          << (hand_eye ? ", and so does a hand-eye calibration trusted as it is: "
                         "pose_refiner.mvfusion.bundle_adjustment.estimate_hand_eye = false"
                       : "")
          << ")";
      result_.placement_warning = why.str();
    }
    result_.placement = placement;
  }

  // The result, or a failure where the images contradict the poses as a whole: nothing tracked,
  // most frames left out, or a shared hand-eye offset beyond its bounds.
  PoseRefinementResult Verdict(const BundleAdjustmentResult& adjusted) {
    if (result_.num_tracks == 0 && 2 * featureless_ >= n_) {
      return Fail(PoseRefinementResult::Status::kNoTracks,
                  "no feature tracks (images without texture, or views that do not overlap)");
    }
    const int left_out = static_cast<int>(std::count_if(result_.frames.begin(), result_.frames.end(),
                                                        [](const FrameRegistration& f) { return !f.registered; }));
    const double hand_eye_deg = RotationDistanceDeg(adjusted.kinematic_camera_from_camera, Rigid3d());
    const double hand_eye_m = adjusted.kinematic_camera_from_camera.translation.norm();
    if (2 * left_out > n_ || result_.num_tracks == 0) {
      // The first frame left out, with its reason, as the user's first lead.
      const auto first = std::find_if(result_.frames.begin(), result_.frames.end(),
                                      [](const FrameRegistration& f) { return !f.registered; });
      std::ostringstream message;
      message << "the images contradict the kinematic poses: " << left_out << " of " << n_
              << " frames could not be registered";
      if (first != result_.frames.end()) {
        message << " (frame " << first - result_.frames.begin() << ": " << first->note << ")";
      }
      message << ", with priors of " << FormatCorrection(prior_.rotation_deg, prior_.translation_m) << " per axis ("
              << (stated_accuracy_ ? "scene.json's pose_accuracy" : "estimated") << "); check that images and poses "
              << "belong together (the same frames, the camera's and not another sensor's poses, in time), and that "
              << "pose_accuracy is not smaller than the arm's";
      return Fail(PoseRefinementResult::Status::kContradictsPriors, message.str());
    }
    // A constant offset that the registered frames agree on, beyond the bounds: a camera mount
    // farther from its nominal calibration than allowed, or poses of another frame; the user decides.
    const bool rotation_beyond = hand_eye_deg > options_.max_hand_eye_rotation_deg;
    if (rotation_beyond || hand_eye_m > options_.max_hand_eye_translation_m) {
      const double asked =
          rotation_beyond ? std::ceil(hand_eye_deg * 1.2 * 10) / 10 : std::ceil(hand_eye_m * 1.2 * 100) / 100;
      std::ostringstream message;
      message << n_ - left_out << " of " << n_ << " frames agree on a constant hand-eye offset of "
              << FormatCorrection(hand_eye_deg, hand_eye_m) << " (kinematic camera from camera), beyond the bound "
              << (rotation_beyond ? "max_hand_eye_rotation_deg = " : "max_hand_eye_translation_m = ")
              << (rotation_beyond ? options_.max_hand_eye_rotation_deg : options_.max_hand_eye_translation_m)
              << ": if the camera's mount is that far from its nominal calibration, or the poses are another sensor's "
              << "on the same rig, raise the bound to " << asked << " (or correct the hand-eye calibration); "
              << "otherwise the poses do not belong to these images";
      PoseRefinementResult refused = Fail(PoseRefinementResult::Status::kContradictsPriors, message.str());
      refused.status_option = rotation_beyond ? "max_hand_eye_rotation_deg" : "max_hand_eye_translation_m";
      refused.status_option_value = asked;
      return refused;
    }
    return std::move(result_);
  }

  // Inputs.
  const std::vector<cv::Mat>& images_;
  const std::vector<Camera>& cameras_;
  const std::vector<Rigid3d>& kinematic_;
  const std::optional<PoseAccuracy>& stated_accuracy_;
  const PoseRefinementOptions& options_;
  const ProgressCallback& progress_;
  const SharedSift& sift_;
  const std::vector<int>& frame_numbers_;  // what the notes call the frames (empty: positions)
  const int n_;
  std::vector<const Camera*> camera_pointers_;

  PoseRefinementResult result_;
  // The priors of the first pass, and those in use (the estimated accuracy after Adjust()).
  const PoseAccuracy first_prior_;
  PoseAccuracy prior_;
  std::vector<FrameFeatures> features_;
  std::vector<int> keypoint_counts_;  // per frame, after the camera mask
  std::vector<cv::Mat> thumbnails_;
  int featureless_ = 0;
  // The poses the bands are drawn from: the kinematic ones, or a weak frame's resection.
  std::vector<Rigid3d> band_poses_;
  std::vector<ImagePair> pairs_;
  std::vector<PairMatches> matches_;  // per pair
  TriangulationOptions triangulation_;
  BundleAdjustmentProblem problem_;
  std::vector<Track> all_tracks_;  // of the registered frames' matches
  std::vector<int> track_sources_;  // per problem track, its index in all_tracks_
  std::vector<std::optional<Resection>> strong_resections_;  // by frame, where the evidence is strong
  std::mutex progress_mutex_;
  std::size_t done_ = 0;
};

}  // namespace

PoseRefinementResult RefinePoses(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                                 const std::vector<Rigid3d>& kinematic, const std::optional<PoseAccuracy>& stated_accuracy,
                                 const PoseRefinementOptions& options, const ProgressCallback& progress,
                                 const SharedSift* sift, const cv::Mat& given_mask,
                                 const std::vector<int>& frame_numbers) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(frame_numbers.empty() || frame_numbers.size() == images.size());
  THROW_CHECK(images.size() == cameras.size() && images.size() == kinematic.size() && !images.empty());
  THROW_CHECK(sift == nullptr || (sift->size() == images.size() && sift->request().Covers(options.features.Sift())));
  THROW_CHECK(!stated_accuracy || (stated_accuracy->rotation_deg > 0 && stated_accuracy->translation_m > 0));
  const SharedSift own_sift(images, options.features.Sift());  // lazy: passes made only where asked for
  return Refinement(images, cameras, kinematic, stated_accuracy, options, progress, sift ? *sift : own_sift,
                    frame_numbers)
      .Run(given_mask);
}

}  // namespace mvf
