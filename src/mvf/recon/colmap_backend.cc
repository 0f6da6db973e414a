#include "mvf/recon/colmap_backend.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "mvf/geometry/sim3d.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/colmap_text.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/threads.h"
#include "mvf/util/timer.h"

extern char** environ;

namespace mvf {

namespace {

// Runs `arguments` (argv[0] looked up on PATH) with stdout and stderr appended to `log`, and
// COLMAP's headless setting in the environment. Returns the exit code (-1 if it could not start).
int RunProcess(const std::vector<std::string>& arguments, const std::filesystem::path& log) {
  std::vector<char*> argv;
  for (const std::string& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> environment_strings = {"QT_QPA_PLATFORM=offscreen"};
  for (char** e = environ; *e; ++e) {
    if (std::string_view(*e).rfind("QT_QPA_PLATFORM=", 0) != 0) environment_strings.emplace_back(*e);
  }
  std::vector<char*> envp;
  for (std::string& e : environment_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string LogTail(const std::filesystem::path& log) {
  std::string text;
  try {
    text = ReadFileToString(log);
  } catch (const std::runtime_error&) {
    return "(no log)";
  }
  return text.size() > 600 ? "..." + text.substr(text.size() - 600) : text;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(ColmapBackendOptions, executable, matcher, sequential_overlap, num_threads)

bool ColmapBackendOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(!executable.empty(), "executable", executable, "must name the COLMAP program")
      .AtLeast("sequential_overlap", sequential_overlap, 1)
      .AtLeast("num_threads", num_threads, 0);
}

bool ColmapAvailable(const std::string& executable) {
  return RunProcess({executable, "help"}, "/dev/null") == 0;
}

ColmapBackendResult RefinePosesWithColmap(const std::filesystem::path& image_root, const std::vector<std::string>& names,
                                          const Camera& camera, const std::vector<Rigid3d>& kinematic,
                                          const std::filesystem::path& workspace, const ColmapBackendOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(names.size() == kinematic.size() && names.size() >= 2);
  const Timer timer;
  std::filesystem::remove_all(workspace);
  for (const char* folder : {"known", "triangulated", "adjusted", "text"}) {
    std::filesystem::create_directories(workspace / folder);
  }
  const std::filesystem::path log = workspace / "colmap.log";
  const std::string database = (workspace / "database.db").string();
  const std::string threads =
      std::to_string(options.num_threads > 0 ? options.num_threads : AvailableThreads());
  auto run = [&](std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), options.executable);
    if (RunProcess(arguments, log) != 0) {
      throw std::runtime_error("COLMAP backend: '" + options.executable + " " + arguments[1] +
                               "' failed (log " + log.string() + "): " + LogTail(log));
    }
  };

  std::ostringstream list;
  for (const std::string& name : names) list << name << "\n";
  WriteFileAtomically(workspace / "images.txt", list.str());
  // The camera as the text model names it (its pixel convention, k3 as FULL_OPENCV).
  const ColmapCameraParams colmap_camera = ToColmapCamera(camera);
  std::ostringstream params;
  params.precision(17);
  for (std::size_t k = 0; k < colmap_camera.params.size(); ++k) params << (k ? "," : "") << colmap_camera.params[k];
  run({"feature_extractor", "--database_path", database, "--image_path", image_root.string(), "--image_list_path",
       (workspace / "images.txt").string(), "--ImageReader.camera_model", colmap_camera.model,
       "--ImageReader.single_camera", "1", "--ImageReader.camera_params", params.str(), "--SiftExtraction.use_gpu", "0",
       "--SiftExtraction.num_threads", threads});
  if (options.matcher == ColmapMatcher::kExhaustive) {
    run({"exhaustive_matcher", "--database_path", database, "--SiftMatching.use_gpu", "0",
         "--SiftMatching.num_threads", threads});
  } else {
    run({"sequential_matcher", "--database_path", database, "--SiftMatching.use_gpu", "0",
         "--SiftMatching.num_threads", threads, "--SequentialMatching.overlap", std::to_string(options.sequential_overlap)});
  }
  // The known poses as a text model; point_triangulator re-keys the images by name.
  std::vector<CaptureFrame> frames;
  for (std::size_t i = 0; i < names.size(); ++i) frames.push_back({names[i], kinematic[i], camera, false, std::nullopt});
  WriteColmapText(ColmapModelFromFrames(frames), workspace / "known");
  run({"point_triangulator", "--database_path", database, "--image_path", image_root.string(), "--input_path",
       (workspace / "known").string(), "--output_path", (workspace / "triangulated").string(), "--clear_points", "1"});
  run({"bundle_adjuster", "--input_path", (workspace / "triangulated").string(), "--output_path",
       (workspace / "adjusted").string(), "--BundleAdjustment.refine_focal_length", "0",
       "--BundleAdjustment.refine_principal_point", "0", "--BundleAdjustment.refine_extra_params", "0"});
  run({"model_converter", "--input_path", (workspace / "adjusted").string(), "--output_path",
       (workspace / "text").string(), "--output_type", "TXT"});

  const ColmapModel model = ReadColmapText(workspace / "text");
  std::map<std::string, Rigid3d> refined_by_name;
  for (const ColmapImage& image : model.images) refined_by_name[image.name] = image.camera_from_world.Inverse();
  // Similarity from COLMAP's frame to the kinematic one, fitted on the registered centres.
  std::vector<std::size_t> registered;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (refined_by_name.count(names[i])) registered.push_back(i);
  }
  if (registered.size() < 3) {
    throw std::runtime_error("COLMAP backend: only " + std::to_string(registered.size()) + " of " +
                             std::to_string(names.size()) + " images registered (log " + log.string() + ")");
  }
  Eigen::Matrix3Xd source(3, registered.size()), target(3, registered.size());
  for (std::size_t k = 0; k < registered.size(); ++k) {
    source.col(k) = refined_by_name[names[registered[k]]].translation;
    target.col(k) = kinematic[registered[k]].translation;
  }
  const std::optional<Sim3d> colmap_to_world = EstimateSimilarity(source, target);
  if (!colmap_to_world) {
    throw std::runtime_error("COLMAP backend: the registered camera centres lie on a line; cannot realign them");
  }
  ColmapBackendResult result;
  result.world_from_camera = kinematic;
  result.registered.assign(names.size(), false);
  for (std::size_t i : registered) {
    result.world_from_camera[i] = *colmap_to_world * refined_by_name[names[i]];
    result.registered[i] = true;
  }
  std::map<int, int> frame_of_image;
  for (const ColmapImage& image : model.images) {
    const auto at = std::find(names.begin(), names.end(), image.name);
    if (at != names.end()) frame_of_image[image.image_id] = static_cast<int>(at - names.begin());
  }
  for (const ColmapPoint& point : model.points) {
    std::vector<int> frames;
    for (int id : point.image_ids) {
      if (frame_of_image.count(id)) frames.push_back(frame_of_image[id]);
    }
    if (frames.size() < 2) continue;
    result.visibility.points.push_back((*colmap_to_world * point.position).cast<float>());
    result.visibility.frames.push_back(std::move(frames));
  }
  result.num_registered = static_cast<int>(registered.size());
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
