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

MVF_DEFINE_OPTIONS_JSON(PoseRefinementOptions, features, camera_mask, pairs, matching, bundle_adjustment, screening, resection, unstated_accuracy, band_sigmas, min_triangulation_angle_deg, min_frame_observations, max_final_reprojection_px, max_correction_sigmas, max_hand_eye_rotation_deg, max_hand_eye_translation_m, suspect_sigmas)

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
      .Greater("suspect_sigmas", suspect_sigmas, 0);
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
  text << "; priors " << FormatCorrection(accuracy.rotation_deg, accuracy.translation_m)
       << (accuracy_stated ? " (stated)" : " (estimated)") << "; features " << features_s << " s, matching "
       << matching_s << " s, adjustment " << adjustment_s << " s";
  return text.str();
}

PoseRefinementResult RefinePoses(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                                 const std::vector<Rigid3d>& kinematic, const std::optional<PoseAccuracy>& stated_accuracy,
                                 const PoseRefinementOptions& options, const ProgressCallback& progress,
                                 const SharedSift* sift, const cv::Mat& given_mask) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  THROW_CHECK(images.size() == cameras.size() && images.size() == kinematic.size() && !images.empty());
  THROW_CHECK(sift == nullptr || (sift->size() == images.size() && sift->request().Covers(options.features.Sift())));
  THROW_CHECK(!stated_accuracy || (stated_accuracy->rotation_deg > 0 && stated_accuracy->translation_m > 0));
  const SharedSift own_sift(images, options.features.Sift());
  const SharedSift& passes = sift ? *sift : own_sift;
  const int n = static_cast<int>(images.size());
  PoseRefinementResult result;
  result.frames.resize(n);
  result.accuracy_stated = stated_accuracy.has_value();
  PoseAccuracy prior = stated_accuracy.value_or(options.unstated_accuracy);
  // Expected failures come back as a status with the kinematic poses.
  auto fail = [&](PoseRefinementResult::Status status, const std::string& message) {
    result.status = status;
    result.status_message = message;
    result.world_from_camera = kinematic;
    result.kinematic_camera_from_camera = Rigid3d();
    return result;
  };
  auto leave_out = [&](int f, const std::string& note) {
    result.frames[f].registered = false;
    result.frames[f].prior_replaced = false;
    result.frames[f].note = note;
  };
  auto registered = [&](int f) { return result.frames[f].registered; };
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto report = [&](const char* stage, std::size_t total) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress(stage, done, total);
  };

  Timer timer;
  std::vector<FrameFeatures> features(n);
  std::vector<cv::Mat> thumbnails(n);
  tbb::parallel_for(0, n, [&](int i) {
    features[i] = ExtractFeatures(images[i], passes.Frame(i), options.features);
    thumbnails[i] = Thumbnail(images[i]);
    report("features", n);
  });
  result.features_s = timer.ElapsedSeconds();

  // Screening: images without features, and an image that repeats its predecessor's although
  // the arm moved.
  timer.Restart();
  std::vector<int> keypoint_counts;
  for (const FrameFeatures& f : features) keypoint_counts.push_back(static_cast<int>(f.keypoints.size()));
  std::vector<int> sorted_counts = keypoint_counts;
  std::nth_element(sorted_counts.begin(), sorted_counts.begin() + n / 2, sorted_counts.end());
  const int median_count = sorted_counts[n / 2];
  int featureless = 0;
  for (int f = 0; f < n; ++f) {
    if (keypoint_counts[f] < std::max<double>(options.matching.min_inliers, options.screening.min_feature_share * median_count)) {
      ++featureless;
      leave_out(f, "only " + std::to_string(keypoint_counts[f]) + " features (the median frame has " +
                       std::to_string(median_count) + "): a dark, blurred or bare image");
    }
  }
  for (int f = 1; f < n; ++f) {
    if (!registered(f) || !registered(f - 1)) continue;
    const double difference = cv::mean(cv::abs(thumbnails[f] - thumbnails[f - 1]))[0];
    const double moved_deg = RotationDistanceDeg(kinematic[f], kinematic[f - 1]);
    const double moved_m = (kinematic[f].translation - kinematic[f - 1].translation).norm();
    if (difference < options.screening.max_duplicate_difference &&
        (moved_deg >= options.screening.min_motion_deg || moved_m >= options.screening.min_motion_m)) {
      leave_out(f, "the same image as frame " + std::to_string(f - 1) + " although the arm moved " +
                       FormatCorrection(moved_deg, moved_m) + " between them: a pose that does not belong to its image");
    }
  }

  // The epipolar band of a pair: band_sigmas times the offset the priors allow at the depth
  // where the pair's optical axes meet (both frames' errors, per axis, hence the sqrt(2)).
  auto band_px = [&](const ImagePair& pair) {
    const Camera& camera = cameras[pair.b];
    const double rotation = prior.rotation_deg * M_PI / 180;
    const double translation = prior.translation_m / std::max(pair.depth_m, 0.05);
    const double sigma = std::sqrt(camera.fx * camera.fy) * std::sqrt(2 * (rotation * rotation + translation * translation));
    return std::max(options.band_sigmas * sigma, 2 * ImageScale(camera));
  };
  // Pairs among the registered frames, from `poses`.
  auto select_pairs = [&](const std::vector<Rigid3d>& poses) {
    std::vector<int> usable;
    std::vector<Rigid3d> usable_poses;
    std::vector<Camera> usable_cameras;
    for (int f = 0; f < n; ++f) {
      if (!registered(f)) continue;
      usable.push_back(f);
      usable_poses.push_back(poses[f]);
      usable_cameras.push_back(cameras[f]);
    }
    std::vector<ImagePair> pairs = SelectImagePairs(usable_poses, usable_cameras, options.pairs);
    for (ImagePair& pair : pairs) pair = {usable[pair.a], usable[pair.b], pair.depth_m};
    return pairs;
  };
  std::vector<Rigid3d> band_poses = kinematic;
  std::vector<ImagePair> pairs = select_pairs(band_poses);
  // What moves with the camera (camera_mask.h), with the capture's own mask: no feature there
  // takes part. Found for a capture of one camera.
  const bool one_camera = std::all_of(cameras.begin(), cameras.end(), [&](const Camera& c) { return c == cameras[0]; });
  if (one_camera) {
    CameraMaskResult found = FindRigidToCamera(features, cameras[0], kinematic, pairs, options.camera_mask);
    AddConstantPixels(images, options.camera_mask, &found.masks);
    result.camera_masks = std::move(found.masks);
    result.rigid_to_camera_share = result.camera_masks.MaskedShare();
  }
  if (!given_mask.empty()) {
    THROW_CHECK(given_mask.type() == CV_8U && std::all_of(cameras.begin(), cameras.end(), [&](const Camera& c) {
                  return c.width == given_mask.cols && c.height == given_mask.rows;
                }));
    CameraMasks& masks = result.camera_masks;
    masks.given = masks.given.empty() ? given_mask.clone() : (masks.given & given_mask);
    masks.capture = masks.capture.empty() ? given_mask.clone() : (masks.capture & given_mask);
  }
  const bool rigid_found = result.rigid_to_camera_share > 0;
  if (!result.camera_masks.Empty()) {
    tbb::parallel_for(0, n, [&](int f) { features[f] = FeaturesInMask(features[f], result.camera_masks.Frame(f)); });
    for (int f = 0; f < n; ++f) keypoint_counts[f] = static_cast<int>(features[f].keypoints.size());
  }
  std::vector<PairMatches> matches(pairs.size());
  auto match_pairs = [&](const std::vector<bool>& redo) {
    done = 0;
    tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t p) {
      const auto [a, b, depth] = pairs[p];
      if (redo.empty() || redo[p]) {
        matches[p] = {a, b, MatchGuided(features[a], features[b], cameras[a], cameras[b], band_poses[a], band_poses[b],
                                        band_px(pairs[p]), options.matching)};
        // Only where something rigid to the camera was found: on a capture without, such matches
        // are scene points near the pair's horopter (dropping them cost the dense cloud 0.009 of
        // F at 2 mm on the benchmark's clean scenes).
        if (rigid_found && cameras[a] == cameras[b]) {
          DropStaticMatches(features[a], features[b], cameras[a], kinematic[a], kinematic[b], depth, options.camera_mask,
                            &matches[p].matches);
        }
      }
      report("matching", pairs.size());
    });
  };
  match_pairs({});
  // The pairs chosen again among the registered frames from `band_poses` (a left-out frame's
  // partners get others); new pairs and those of the frames in `touched` are matched again.
  auto rematch = [&](const std::vector<bool>& touched) {
    std::map<std::pair<int, int>, PairMatches> earlier;
    for (std::size_t p = 0; p < pairs.size(); ++p) earlier[{pairs[p].a, pairs[p].b}] = std::move(matches[p]);
    pairs = select_pairs(band_poses);
    matches.assign(pairs.size(), PairMatches{});
    std::vector<bool> redo(pairs.size(), false);
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto found = earlier.find({pairs[p].a, pairs[p].b});
      redo[p] = found == earlier.end() || touched[pairs[p].a] || touched[pairs[p].b];
      if (!redo[p]) matches[p] = std::move(found->second);
    }
    match_pairs(redo);
  };

  std::vector<const Camera*> camera_pointers;
  for (const Camera& camera : cameras) camera_pointers.push_back(&camera);
  std::vector<double> bands;
  for (const ImagePair& pair : pairs) bands.push_back(band_px(pair));
  TriangulationOptions triangulation;
  triangulation.min_angle_deg = options.min_triangulation_angle_deg;
  if (!bands.empty()) {
    std::nth_element(bands.begin(), bands.begin() + bands.size() / 2, bands.end());
    triangulation.max_reprojection_px = bands[bands.size() / 2];
  }
  BundleAdjustmentProblem problem;
  problem.kinematic_world_from_camera = kinematic;
  problem.prior_scale.assign(n, 1.0);
  problem.cameras = camera_pointers;
  for (const FrameFeatures& f : features) problem.keypoints.push_back(f.keypoints);
  // Tracks of the registered frames' matches, triangulated from `poses`.
  std::vector<Track> all_tracks;
  std::vector<int> track_sources;  // per problem track, its index in all_tracks
  auto build_problem = [&](const std::vector<Rigid3d>& poses, const TriangulationOptions& tolerance) {
    std::vector<PairMatches> kept;
    for (const PairMatches& m : matches) {
      if (registered(m.frame_a) && registered(m.frame_b)) kept.push_back(m);
    }
    all_tracks = BuildTracks(kept, keypoint_counts);
    TriangulateAll(all_tracks, features, camera_pointers, poses, tolerance, &problem.tracks, &problem.points,
                   &track_sources);
  };
  build_problem(kinematic, triangulation);

  // A frame that far fewer tracks reach than the median frame (weak) has a prior that the
  // epipolar band disagrees with: a few sigmas off moves its true matches out of the band. Such a
  // frame is matched again without the band (with its pairs and its neighbours in capture order)
  // and resected to its partners' track points (triangulated from their priors, so the hand-eye
  // error is common to both); every other frame is resected from its own tracks. Near its prior,
  // a weak frame's resection replaces that prior for the band; far from it (beyond
  // max_correction_sigmas), the resection replaces the prior itself when the evidence is strong
  // (enough inliers, spread over the image, from several partners), and a weak frame is left out
  // when it is not.
  const double max_sigmas = options.max_correction_sigmas;
  std::vector<std::optional<Resection>> strong_resections(n);  // by frame, where the evidence is strong
  // The kinematic pose of `f` replaced by its strong resection: held by its images (the
  // resection is good to a few times the priors at best), not by the arm.
  auto replace_prior = [&](int f) {
    const Resection& resection = *strong_resections[f];
    const double off_deg = RotationDistanceDeg(resection.world_from_camera, kinematic[f]);
    const double off_m = (resection.world_from_camera.translation - kinematic[f].translation).norm();
    std::ostringstream note;
    note.precision(2);
    note << "its images put it " << FormatCorrection(off_deg, off_m)
         << " from its kinematic pose: the pose was replaced by a resection (" << resection.inliers << " matches with "
         << resection.partners << " frames, spread " << resection.spread << ")";
    problem.kinematic_world_from_camera[f] = resection.world_from_camera;
    problem.prior_scale[f] = options.max_correction_sigmas;
    band_poses[f] = resection.world_from_camera;
    result.frames[f].prior_replaced = true;
    result.frames[f].note = note.str();
  };
  std::vector<bool> resected_frame(n, false);
  std::vector<int> registered_frames;
  for (int f = 0; f < n; ++f) {
    if (registered(f)) registered_frames.push_back(f);
  }

  const std::vector<bool> weak = WeakFrames(problem.tracks, n, registered_frames);
  std::vector<std::optional<Resection>> resections(n);
  // The points come from the priors, so they are as far off as the priors allow: the PnP
  // threshold is half the triangulation tolerance (at least 4 px at 640x480).
  auto pnp_threshold = [&](int f) { return std::max(4 * ImageScale(cameras[f]), triangulation.max_reprojection_px / 2); };
  {
    const TrackIndex track_of(problem.tracks);
    tbb::parallel_for(std::size_t{0}, registered_frames.size(), [&](std::size_t k) {
      const int f = registered_frames[k];
      if (!weak[f]) {
        resections[f] = ResectFromTracks(f, all_tracks, problem.tracks, track_sources, problem.points, features,
                                         cameras[f], kinematic[f], pnp_threshold(f), options.matching.min_inliers);
        return;
      }
      std::set<int> partners;
      for (const ImagePair& pair : pairs) {
        if (pair.a == f || pair.b == f) partners.insert(pair.a == f ? pair.b : pair.a);
      }
      for (const int g : {f - 2, f - 1, f + 1, f + 2}) {
        if (g >= 0 && g < n && registered(g)) partners.insert(g);
      }
      resections[f] = ResectWithoutBand(f, std::vector<int>(partners.begin(), partners.end()), features, cameras,
                                        kinematic, track_of, problem.points, options.matching, pnp_threshold(f));
    });
  }

  for (const int f : registered_frames) {
    const std::optional<Resection>& resected = resections[f];
    if (!resected) continue;  // judged by its observations after the adjustment
    const double off_deg = RotationDistanceDeg(resected->world_from_camera, kinematic[f]);
    const double off_m = (resected->world_from_camera.translation - kinematic[f].translation).norm();
    const bool near = off_deg <= max_sigmas * prior.rotation_deg && off_m <= max_sigmas * prior.translation_m;
    // Far from the prior is a contradiction only where the resection fits at least twice as many
    // matches as the kinematic pose (where the pose fits them about as well, as a narrow field of
    // view lets a rotation pass for a translation, the images do not tell the two apart). Strong:
    // many inliers from several frames, spread over the image.
    const bool contradicted = !near && 2 * resected->prior_inliers <= resected->inliers;
    const bool strong = resected->inliers >= options.resection.min_inliers &&
                        resected->partners >= options.resection.min_partners &&
                        resected->spread >= options.resection.min_spread;
    // A frame its tracks reach is acted on only when most of its own matches contradict its prior
    // on strong evidence (on less, a neighbour's bad prior can bend the points it is resected to,
    // and RANSAC can find a far pose that a minority of them fit).
    if (!weak[f] && (!contradicted || !strong || 2 * resected->inliers < resected->correspondences)) continue;
    if (!near && !contradicted) continue;  // a weak frame whose prior its images do not contradict
    if (strong) strong_resections[f] = resected;
    if (near) {
      band_poses[f] = resected->world_from_camera;
      resected_frame[f] = true;
    } else if (strong) {
      resected_frame[f] = true;
      replace_prior(f);
    } else {
      std::ostringstream evidence;
      evidence.precision(2);
      evidence << resected->inliers << " matches with " << resected->partners << " frames, spread " << resected->spread;
      leave_out(f, "its images match its neighbours only " + FormatCorrection(off_deg, off_m) +
                       " from its kinematic pose, with too little evidence to correct it (" + evidence.str() + ")");
    }
  }
  if (std::find(resected_frame.begin(), resected_frame.end(), true) != resected_frame.end() ||
      std::any_of(registered_frames.begin(), registered_frames.end(), [&](int f) { return !registered(f); })) {
    rematch(resected_frame);
    build_problem(band_poses, triangulation);
  }
  result.num_pairs = static_cast<int>(pairs.size());
  result.num_matched_pairs = static_cast<int>(std::count_if(matches.begin(), matches.end(),
                                                            [](const PairMatches& m) { return !m.matches.empty(); }));
  result.matching_s = timer.ElapsedSeconds();

  timer.Restart();
  if (progress) progress("adjustment", 0, 2);
  // The first round only has to bring the outliers out; a few iterations do.
  BundleAdjustmentOptions first_round = options.bundle_adjustment;
  first_round.max_iterations = std::min(first_round.max_iterations, 10);
  TriangulationOptions strict = triangulation;
  strict.max_reprojection_px = options.max_final_reprojection_px * ImageScale(cameras[0]);
  // Every observation left after the first round is within max_final_reprojection_px: the loss
  // need not cut them off any more, and with all of them in its quadratic part LM converges in a
  // few iterations (at 1 px, Ceres's robust step kept the trust-region ratio at 2 and took 50
  // iterations).
  BundleAdjustmentOptions final_round = options.bundle_adjustment;
  final_round.loss_scale_px = std::max(final_round.loss_scale_px, strict.max_reprojection_px);
  const PoseAccuracy first_prior = prior;
  // The adjustment of the problem as it stands, from the priors: the first round; the tracks
  // triangulated again from its poses, observations that still reproject badly dropped; the
  // second round from the first's result; and where the capture states no accuracy, a third on
  // the spread of the second's corrections (the arm's accuracy as the images see it).
  auto adjust = [&]() {
    prior = first_prior;
    problem.prior = prior;
    BundleAdjustmentResult first = RunBundleAdjustment(problem, first_round);
    result.initial_rms_px = first.initial_rms_px;
    TriangulateAll(all_tracks, features, camera_pointers, first.world_from_camera, strict, &problem.tracks,
                   &problem.points, &track_sources);
    if (progress) progress("adjustment", 1, 2);
    BundleAdjustmentResult adjusted = RunBundleAdjustment(problem, final_round, &first);
    const std::vector<int> counts = ObservationsPerFrame(problem.tracks, n);
    std::vector<int> well_observed;
    for (int f = 0; f < n; ++f) {
      if (registered(f) && !result.frames[f].prior_replaced && counts[f] >= 50) well_observed.push_back(f);
    }
    result.estimated_accuracy.reset();
    if (well_observed.size() >= 5) result.estimated_accuracy = CorrectionSpread(adjusted.deltas, well_observed);
    if (!stated_accuracy && result.estimated_accuracy) {
      // Bounded below: the images cannot tell corrections much under the reprojection noise.
      prior = {std::max(result.estimated_accuracy->rotation_deg, 0.01),
               std::max(result.estimated_accuracy->translation_m, 0.0001)};
      problem.prior = prior;
      adjusted = RunBundleAdjustment(problem, final_round, &adjusted);
    }
    return adjusted;
  };
  BundleAdjustmentResult second = adjust();

  // Frames the images no longer reach are left out; a frame whose correction is beyond the
  // priors gets its strong resection as its prior, or is left out without one. Then the pairs
  // are chosen again among the registered frames (a left-out frame's partners get others), the
  // new ones matched with the bands of the first priors, and the whole adjusted again from the
  // priors: the frames left out leave no trace in the first round, the retriangulation or the
  // estimated accuracy of the others (5 bad frames of 60, the others against a run without the 4
  // that cannot be placed: 0.0131 -> 0.0034 deg, 0.266 -> 0.030 mm with the accuracy estimated;
  // 0.0110 -> 0.0148 deg, 0.117 -> 0.142 mm stated; about a second more; docs/benchmarks.md).
  bool changed = false;
  {
    const std::vector<int> counts = ObservationsPerFrame(problem.tracks, n);
    for (int f = 0; f < n; ++f) {
      if (!registered(f)) continue;
      const double scale = problem.prior_scale[f];
      const double rotation_deg = RotationDistanceDeg(second.deltas[f], Rigid3d());
      const double translation_m = second.deltas[f].translation.norm();
      const double area = static_cast<double>(cameras[f].width) * cameras[f].height / (640.0 * 480.0);
      const int min_observations = std::max(1, static_cast<int>(std::ceil(options.min_frame_observations * std::min(1.0, area))));
      if (counts[f] < min_observations) {
        // A handful of tracks is more likely chance than a view.
        leave_out(f, counts[f] == 0 ? "it matches no other frame: a view of something else, past the table, or without texture"
                                    : "it matches its neighbours too little to be registered (" +
                                          std::to_string(counts[f]) +
                                          " observations): a view of something else, past the table, or without texture");
        changed = true;
      } else if (rotation_deg > max_sigmas * scale * prior.rotation_deg ||
                 translation_m > max_sigmas * scale * prior.translation_m) {
        if (strong_resections[f] && !result.frames[f].prior_replaced) {
          replace_prior(f);
          second.deltas[f] = Rigid3d();
          second.world_from_camera[f] = band_poses[f];
        } else {
          leave_out(f, "its images need a correction of " + FormatCorrection(rotation_deg, translation_m) +
                           ", beyond the priors (" + FormatCorrection(prior.rotation_deg, prior.translation_m) +
                           " per axis)");
        }
        changed = true;
      }
    }
  }
  if (changed) {
    std::vector<bool> replaced(n);
    for (int f = 0; f < n; ++f) replaced[f] = result.frames[f].prior_replaced;
    prior = first_prior;  // the bands the other pairs were matched with
    rematch(replaced);
    build_problem(band_poses, triangulation);
    second = adjust();
  }
  if (progress) progress("adjustment", 2, 2);
  result.adjustment_s = timer.ElapsedSeconds();
  result.accuracy = prior;
  result.final_rms_px = second.final_rms_px;
  result.world_from_camera = second.world_from_camera;
  for (int f = 0; f < n; ++f) {
    if (!registered(f)) result.world_from_camera[f] = kinematic[f];
  }
  result.kinematic_camera_from_camera = second.kinematic_camera_from_camera;
  // Each registered frame's own correction, against the accuracy its prior had (a replaced
  // prior's is the resection's, held with wider sigmas: its correction is from that pose).
  for (int f = 0; f < n; ++f) {
    if (!registered(f)) continue;
    const double rotation_deg = RotationDistanceDeg(second.deltas[f], Rigid3d());
    const double translation_m = second.deltas[f].translation.norm();
    const double scale = problem.prior_scale[f];
    const FrameRegistration::Correction correction{
        rotation_deg, translation_m,
        std::max(rotation_deg / (scale * prior.rotation_deg), translation_m / (scale * prior.translation_m))};
    result.frames[f].correction = correction;
    if (correction.sigmas > options.suspect_sigmas) {
      std::ostringstream why;
      why.precision(2);
      why << "its images correct its pose by " << FormatCorrection(rotation_deg, translation_m) << ", "
          << correction.sigmas << " sigmas of the priors: more than the arm's accuracy makes likely (something that "
          << "moves with the camera, or a pose that does not belong to its image)";
      result.frames[f].suspect = why.str();
    }
  }
  result.num_tracks = static_cast<int>(problem.tracks.size());
  result.observations = ObservationsPerFrame(problem.tracks, n);

  // Sparse cloud with its visibility, and per-frame depth ranges.
  for (std::size_t t = 0; t < problem.tracks.size(); ++t) {
    Eigen::Vector3f color = Eigen::Vector3f::Zero();
    std::vector<int> frames;
    for (const Observation& o : problem.tracks[t].observations) {
      color += features[o.frame].colors[o.keypoint];
      frames.push_back(o.frame);
      ++result.num_observations;
    }
    result.sparse_points.points.push_back(problem.points[t].cast<float>());
    result.sparse_points.colors.push_back(color / static_cast<float>(problem.tracks[t].observations.size()));
    result.visibility.points.push_back(problem.points[t].cast<float>());
    result.visibility.frames.push_back(std::move(frames));
  }
  result.depth_ranges = DepthRangesFromSparsePoints(result.world_from_camera, result.visibility);
  if (result.num_tracks == 0 && 2 * featureless >= n) {
    return fail(PoseRefinementResult::Status::kNoTracks,
                "no feature tracks (images without texture, or views that do not overlap)");
  }
  const int left_out = static_cast<int>(
      std::count_if(result.frames.begin(), result.frames.end(), [](const FrameRegistration& f) { return !f.registered; }));
  const double hand_eye_deg = RotationDistanceDeg(second.kinematic_camera_from_camera, Rigid3d());
  const double hand_eye_m = second.kinematic_camera_from_camera.translation.norm();
  if (2 * left_out > n || result.num_tracks == 0) {
    // The first frame left out, with its reason, as the user's first lead.
    const auto first = std::find_if(result.frames.begin(), result.frames.end(),
                                    [](const FrameRegistration& f) { return !f.registered; });
    std::ostringstream message;
    message << "the images contradict the kinematic poses: " << left_out << " of " << n
            << " frames could not be registered";
    if (first != result.frames.end()) message << " (frame " << first - result.frames.begin() << ": " << first->note << ")";
    message << ", with priors of " << FormatCorrection(prior.rotation_deg, prior.translation_m) << " per axis ("
            << (stated_accuracy ? "scene.json's pose_accuracy" : "estimated") << "); check that images and poses "
            << "belong together (the same frames, the camera's and not another sensor's poses, in time), and that "
            << "pose_accuracy is not smaller than the arm's";
    return fail(PoseRefinementResult::Status::kContradictsPriors, message.str());
  }
  // A constant offset that the registered frames agree on, beyond the bounds: a camera mount
  // farther from its nominal calibration than allowed, or poses of another frame; the user decides.
  const bool rotation_beyond = hand_eye_deg > options.max_hand_eye_rotation_deg;
  if (rotation_beyond || hand_eye_m > options.max_hand_eye_translation_m) {
    const double asked = rotation_beyond ? std::ceil(hand_eye_deg * 1.2 * 10) / 10 : std::ceil(hand_eye_m * 1.2 * 100) / 100;
    std::ostringstream message;
    message << n - left_out << " of " << n << " frames agree on a constant hand-eye offset of "
            << FormatCorrection(hand_eye_deg, hand_eye_m) << " (kinematic camera from camera), beyond the bound "
            << (rotation_beyond ? "max_hand_eye_rotation_deg = " : "max_hand_eye_translation_m = ")
            << (rotation_beyond ? options.max_hand_eye_rotation_deg : options.max_hand_eye_translation_m)
            << ": if the camera's mount is that far from its nominal calibration, or the poses are another sensor's "
            << "on the same rig, raise the bound to " << asked << " (or correct the hand-eye calibration); "
            << "otherwise the poses do not belong to these images";
    PoseRefinementResult refused = fail(PoseRefinementResult::Status::kContradictsPriors, message.str());
    refused.status_option = rotation_beyond ? "max_hand_eye_rotation_deg" : "max_hand_eye_translation_m";
    refused.status_option_value = asked;
    return refused;
  }
  return result;
}

}  // namespace mvf
