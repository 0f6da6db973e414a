#include "mvf/recon/pose_refinement.h"

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "mvf/geometry/pnp.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

// Triangulates every track with the given poses; returns the kept tracks (inlier observations
// only) and their points.
void TriangulateAll(const std::vector<Track>& tracks, const std::vector<FrameFeatures>& features,
                    const std::vector<const Camera*>& cameras, const std::vector<Rigid3d>& poses,
                    const TriangulationOptions& options, std::vector<Track>* kept, std::vector<Eigen::Vector3d>* points) {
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
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (!triangulated[t]) continue;
    Track track;
    for (std::size_t k = 0; k < tracks[t].observations.size(); ++k) {
      if (triangulated[t]->inliers[k]) track.observations.push_back(tracks[t].observations[k]);
    }
    kept->push_back(std::move(track));
    points->push_back(triangulated[t]->point);
  }
}

// Frames that far fewer tracks reach than the median frame (under a quarter; none included).
std::vector<int> WeakFrames(const std::vector<Track>& tracks, std::size_t n) {
  std::vector<int> observations(n, 0);
  for (const Track& track : tracks) {
    for (const Observation& o : track.observations) ++observations[o.frame];
  }
  std::vector<int> sorted = observations;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  std::vector<int> weak;
  for (std::size_t f = 0; f < n; ++f) {
    if (4 * observations[f] < sorted[n / 2] || observations[f] == 0) weak.push_back(static_cast<int>(f));
  }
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

// Frame `f` resected from its matches without the epipolar band (`unguided`) to the points of
// its partners' tracks (PnP-RANSAC at 4 px); nullopt when too few of them resect it.
std::optional<Rigid3d> ResectWithoutBand(int f, const std::vector<std::pair<int, int>>& pairs,
                                         const std::vector<FrameFeatures>& features, const std::vector<Camera>& cameras,
                                         const std::vector<Rigid3d>& kinematic, const TrackIndex& track_of,
                                         const std::vector<Eigen::Vector3d>& points, const MatchingOptions& unguided) {
  std::vector<cv::Point2f> pixels;
  std::vector<cv::Point3f> world_points;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const auto [a, b] = pairs[p];
    if (a != f && b != f) continue;
    for (const auto& [ka, kb] :
         MatchGuided(features[a], features[b], cameras[a], cameras[b], kinematic[a], kinematic[b], unguided, p)) {
      const int track = a == f ? track_of.Find(b, kb) : track_of.Find(a, ka);
      if (track < 0) continue;
      const Eigen::Vector2d& pixel = features[f].keypoints[a == f ? ka : kb];
      const Eigen::Vector3d& point = points[track];
      pixels.emplace_back(pixel.x(), pixel.y());
      world_points.emplace_back(point.x(), point.y(), point.z());
    }
  }
  PnpRansacOptions pnp;
  pnp.min_inliers = unguided.min_inliers;
  const std::optional<PnpRansacResult> resected = SolvePnpRansac(world_points, pixels, cameras[f], pnp);
  if (!resected) return std::nullopt;
  return resected->camera_from_points.Inverse();
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(PoseRefinementOptions, features, pairs, matching, triangulation, bundle_adjustment, max_final_reprojection_px, max_correction_sigmas, max_hand_eye_rotation_deg, max_hand_eye_translation_m)

bool PoseRefinementOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("features", features)
      .Part("pairs", pairs)
      .Part("matching", matching)
      .Part("triangulation", triangulation)
      .Part("bundle_adjustment", bundle_adjustment)
      .Greater("max_final_reprojection_px", max_final_reprojection_px, 0)
      .Greater("max_correction_sigmas", max_correction_sigmas, 0)
      .Greater("max_hand_eye_rotation_deg", max_hand_eye_rotation_deg, 0)
      .Greater("max_hand_eye_translation_m", max_hand_eye_translation_m, 0);
}

std::string PoseRefinementResult::BriefReport() const {
  std::ostringstream text;
  text.precision(3);
  text << num_matched_pairs << "/" << num_pairs << " pairs matched, " << num_tracks << " tracks, " << num_observations
       << " observations, reprojection RMS " << initial_rms_px << " -> " << final_rms_px << " px; features "
       << features_s << " s, matching " << matching_s << " s, adjustment " << adjustment_s << " s";
  return text.str();
}

PoseRefinementResult RefinePoses(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                                 const std::vector<Rigid3d>& kinematic, const PoseRefinementOptions& options,
                                 const ProgressCallback& progress, const SharedSift* sift) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  THROW_CHECK(images.size() == cameras.size() && images.size() == kinematic.size() && !images.empty());
  THROW_CHECK(sift == nullptr || (sift->size() == images.size() && sift->request().Covers(options.features.Sift())));
  const SharedSift own_sift(images, options.features.Sift());
  const SharedSift& passes = sift ? *sift : own_sift;
  const std::size_t n = images.size();
  PoseRefinementResult result;
  // Expected failures come back as a status with the kinematic poses.
  auto fail = [&](PoseRefinementResult::Status status, const std::string& message) {
    result.status = status;
    result.status_message = message;
    result.world_from_camera = kinematic;
    result.kinematic_camera_from_camera = Rigid3d();
    return result;
  };
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto report = [&](const char* stage, std::size_t total) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress(stage, done, total);
  };

  Timer timer;
  std::vector<FrameFeatures> features(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    features[i] = ExtractFeatures(images[i], passes.Frame(i), options.features);
    report("features", n);
  });
  result.features_s = timer.ElapsedSeconds();

  timer.Restart();
  const std::vector<std::pair<int, int>> pairs = SelectImagePairs(kinematic, cameras, options.pairs);
  std::vector<PairMatches> matches(pairs.size());
  done = 0;
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t p) {
    const auto [a, b] = pairs[p];
    matches[p] = {a, b, MatchGuided(features[a], features[b], cameras[a], cameras[b], kinematic[a], kinematic[b],
                                    options.matching, p)};
    report("matching", pairs.size());
  });
  std::vector<int> keypoint_counts;
  for (const FrameFeatures& f : features) keypoint_counts.push_back(static_cast<int>(f.keypoints.size()));
  std::vector<Track> all_tracks = BuildTracks(matches, keypoint_counts);
  std::vector<const Camera*> camera_pointers;
  for (const Camera& camera : cameras) camera_pointers.push_back(&camera);
  BundleAdjustmentProblem problem;
  problem.kinematic_world_from_camera = kinematic;
  problem.cameras = camera_pointers;
  for (const FrameFeatures& f : features) problem.keypoints.push_back(f.keypoints);
  TriangulateAll(all_tracks, features, camera_pointers, kinematic, options.triangulation, &problem.tracks, &problem.points);

  // A frame that far fewer tracks reach than the median frame has a prior that the epipolar
  // band disagrees with: about a degree off (ordinary noise at 3 sigma) moves its true matches
  // out of the band; centimetres off along the baseline lets a few through, and the prior would
  // hold the pose where it is. Such a frame is matched again without the band and resected from
  // those matches to its partners' track points (triangulated from their priors, so the hand-eye
  // error is common to both). A pose farther from its prior than `max_correction_sigmas` allow
  // means the prior is off, an error; a nearer one replaces the prior for the band, and the
  // frame's pairs are matched again.
  const BundleAdjustmentOptions& ba = options.bundle_adjustment;
  const double max_rotation_deg = options.max_correction_sigmas * ba.prior_rotation_sigma_deg;
  const double max_translation_m = options.max_correction_sigmas * ba.prior_translation_sigma_m;
  MatchingOptions unguided = options.matching;
  unguided.epipolar_band_px = 200;
  std::vector<Rigid3d> band_poses = kinematic;
  std::vector<bool> resected_frame(n, false);
  std::vector<int> contradicted;
  const std::vector<int> weak = WeakFrames(problem.tracks, n);
  if (!weak.empty()) {
    const TrackIndex track_of(problem.tracks);
    for (const int f : weak) {
      const std::optional<Rigid3d> resected =
          ResectWithoutBand(f, pairs, features, cameras, kinematic, track_of, problem.points, unguided);
      if (!resected) continue;
      if (RotationDistanceDeg(*resected, kinematic[f]) > max_rotation_deg ||
          (resected->translation - kinematic[f].translation).norm() > max_translation_m) {
        contradicted.push_back(f);
      } else {
        band_poses[f] = *resected;
        resected_frame[f] = true;
      }
    }
  }
  if (!contradicted.empty()) {
    std::ostringstream frames;
    for (const int f : contradicted) frames << (frames.tellp() > 0 ? ", " : "") << f;
    return fail(PoseRefinementResult::Status::kContradictsPriors,
                "the images of frames " + frames.str() +
                    " contradict the kinematic poses: they match their neighbours only far from where their poses "
                    "put them, farther than the priors allow; check that images and poses belong together");
  }
  if (std::find(resected_frame.begin(), resected_frame.end(), true) != resected_frame.end()) {
    tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t p) {
      const auto [a, b] = pairs[p];
      if (!resected_frame[a] && !resected_frame[b]) return;
      matches[p].matches = MatchGuided(features[a], features[b], cameras[a], cameras[b], band_poses[a], band_poses[b],
                                       options.matching, p);
    });
    all_tracks = BuildTracks(matches, keypoint_counts);
    TriangulateAll(all_tracks, features, camera_pointers, band_poses, options.triangulation, &problem.tracks,
                   &problem.points);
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
  BundleAdjustmentResult first = RunBundleAdjustment(problem, first_round);
  result.initial_rms_px = first.initial_rms_px;

  // Second round: retriangulate all tracks from the refined poses, drop observations that
  // still reproject badly, and adjust again from the first round's hand-eye estimate.
  TriangulationOptions strict = options.triangulation;
  strict.max_reprojection_px = options.max_final_reprojection_px;
  std::vector<Track> kept;
  std::vector<Eigen::Vector3d> points;
  TriangulateAll(all_tracks, features, camera_pointers, first.world_from_camera, strict, &kept, &points);
  problem.tracks = std::move(kept);
  problem.points = std::move(points);
  if (progress) progress("adjustment", 1, 2);
  const BundleAdjustmentResult second = RunBundleAdjustment(problem, options.bundle_adjustment,
                                                            first.kinematic_camera_from_camera);
  if (progress) progress("adjustment", 2, 2);
  result.adjustment_s = timer.ElapsedSeconds();
  result.final_rms_px = second.final_rms_px;
  result.world_from_camera = second.world_from_camera;
  result.kinematic_camera_from_camera = second.kinematic_camera_from_camera;
  result.num_tracks = static_cast<int>(problem.tracks.size());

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
  if (result.num_tracks == 0) {
    return fail(PoseRefinementResult::Status::kNoTracks,
                "no feature tracks (images without texture, or views that do not overlap)");
  }
  // A frame that no track reaches even so overlaps no other image well enough (e.g. an edge frame
  // on a bare table; one whose prior is off was refused above): no reason to fail the run.
  std::vector<bool> observed(n, false);
  for (const std::vector<int>& frames : result.visibility.frames) {
    for (const int f : frames) observed[f] = true;
  }
  for (std::size_t f = 0; f < n; ++f) {
    if (!observed[f]) result.unobserved_frames.push_back(static_cast<int>(f));
  }
  std::size_t implausible = 0;
  double worst_rotation_deg = 0, worst_translation_m = 0;
  for (const Rigid3d& delta : second.deltas) {
    const double rotation_deg = RotationDistanceDeg(delta, Rigid3d());
    const double translation_m = delta.translation.norm();
    implausible += rotation_deg > max_rotation_deg || translation_m > max_translation_m;
    worst_rotation_deg = std::max(worst_rotation_deg, rotation_deg);
    worst_translation_m = std::max(worst_translation_m, translation_m);
  }
  const double hand_eye_deg = RotationDistanceDeg(second.kinematic_camera_from_camera, Rigid3d());
  const double hand_eye_m = second.kinematic_camera_from_camera.translation.norm();
  if (implausible * 10 > n || hand_eye_deg > options.max_hand_eye_rotation_deg ||
      hand_eye_m > options.max_hand_eye_translation_m) {
    std::ostringstream message;
    message.precision(3);
    message << "the images contradict the kinematic poses: fitting them needs per-frame corrections of up to "
            << worst_rotation_deg << " deg / " << 1000 * worst_translation_m << " mm (priors " << ba.prior_rotation_sigma_deg
            << " deg / " << 1000 * ba.prior_translation_sigma_m << " mm) and a hand-eye offset of " << hand_eye_deg
            << " deg / " << 1000 * hand_eye_m << " mm; check that images and poses belong together";
    return fail(PoseRefinementResult::Status::kContradictsPriors, message.str());
  }
  return result;
}

}  // namespace mvf
