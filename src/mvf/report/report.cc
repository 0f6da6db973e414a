#include "mvf/report/report.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/grasp/grasp_planner.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/stage_names.h"
#include "mvf/render/renderer.h"
#include "mvf/report/evaluation.h"
#include "mvf/report/html.h"
#include "mvf/util/check.h"
#include "mvf/util/markup.h"
#include "mvf/util/options_json.h"
#include "mvf/util/text_table.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(ReportOptions, picture_width_px)

bool ReportOptions::Check(std::string* why) const {
  return OptionChecks(why).InRange("picture_width_px", picture_width_px, 64, 4096);
}

namespace {

// An HTML table; cells are escaped.
std::string Table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string html = "<table><tr>";
  for (const std::string& h : header) html += "<th>" + EscapeMarkup(h) + "</th>";
  html += "</tr>\n";
  for (const std::vector<std::string>& row : rows) {
    html += "<tr>";
    for (const std::string& cell : row) html += "<td>" + EscapeMarkup(cell) + "</td>";
    html += "</tr>\n";
  }
  return html + "</table>\n";
}

// An accuracy-threshold curve as an SVG plot over 0-100 mm and 0-1: every 5th of its thresholds
// (60 of 300), as eval.json keeps them.
std::string CurveSvg(const AccuracyCurve& curve, const std::string& label) {
  constexpr double kWidth = 420, kHeight = 260, kLeft = 48, kBottom = 36, kTop = 12, kRight = 12;
  const auto x = [&](double mm) { return kLeft + (kWidth - kLeft - kRight) * mm / 100.0; };
  const auto y = [&](double a) { return kHeight - kBottom - (kHeight - kBottom - kTop) * a; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
      << "\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int k = 0; k <= 10; ++k) {
    const double mm = 10 * k, a = 0.1 * k;
    svg << "<line x1=\"" << x(mm) << "\" y1=\"" << y(0) << "\" x2=\"" << x(mm) << "\" y2=\"" << y(1)
        << "\" stroke=\"#eee\"/><line x1=\"" << x(0) << "\" y1=\"" << y(a) << "\" x2=\"" << x(100) << "\" y2=\"" << y(a)
        << "\" stroke=\"#eee\"/>\n";
    if (k % 2 == 0) {
      svg << "<text x=\"" << x(mm) << "\" y=\"" << y(0) + 14 << "\" text-anchor=\"middle\">" << mm << "</text>"
          << "<text x=\"" << x(0) - 6 << "\" y=\"" << y(a) + 4 << "\" text-anchor=\"end\">" << FormatFixed(a, 1) << "</text>\n";
    }
  }
  svg << "<text x=\"" << x(50) << "\" y=\"" << kHeight - 4 << "\" text-anchor=\"middle\">threshold (mm)</text>\n";
  svg << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" points=\"" << x(0) << "," << y(0);
  for (std::size_t k = 4; k < curve.thresholds.size() && k < curve.accuracy.size(); k += 5) {
    svg << " " << x(1000 * curve.thresholds[k]) << "," << y(curve.accuracy[k]);
  }
  svg << "\"/>\n<text x=\"" << x(60) << "\" y=\"" << y(0.1) << "\">" << EscapeMarkup(label) << ", AUC " << FormatFixed(curve.auc, 3)
      << "</text>\n</svg>\n";
  return svg.str();
}

// An overview camera: 4:3, 50 degree vertical field of view, looking down at the box's centre
// from the front left, far enough to see all of it.
std::pair<Camera, Rigid3d> OverviewCamera(const Eigen::AlignedBox3f& box, int width) {
  const int height = width * 3 / 4;
  const double half_fov = 25.0 * M_PI / 180.0;
  const Camera camera = Camera::Pinhole(width, height, 0.5 * height / std::tan(half_fov));
  const Eigen::Vector3d centre = box.center().cast<double>();
  const double size = std::max(1e-3, static_cast<double>(box.diagonal().norm()));
  const Eigen::Vector3d eye = centre + Eigen::Vector3d(-0.45, -0.6, 0.55).normalized() * (0.45 * size / std::tan(half_fov));
  const Eigen::Vector3d forward = (centre - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d rotation;
  rotation << right, forward.cross(right), forward;
  return {camera, Rigid3d(Eigen::Quaterniond(rotation), eye)};
}

// One level's picture: the meshes ray cast, the cloud's points splatted around them (2x2 pixels,
// depth-tested; dimmed to grey when meshes are the subject). BGR, 8 bits, white background.
cv::Mat RenderPicture(const PointCloud& cloud, std::vector<TriangleMesh> meshes, const Camera& camera,
                      const Rigid3d& world_from_camera) {
  cv::Mat colour(camera.height, camera.width, CV_32FC3, cv::Scalar(1, 1, 1));
  cv::Mat depth(camera.height, camera.width, CV_32F, cv::Scalar(0));
  const bool dim = !meshes.empty();
  if (dim) {
    RenderScene scene;
    for (TriangleMesh& mesh : meshes) scene.AddMesh(std::move(mesh), {});
    scene.Commit();
    RenderOptions options;
    options.shadows = false;
    options.ambient = 0.45;
    const RenderedView view = RenderView(scene, camera, world_from_camera, options);
    view.color.copyTo(colour, view.depth > 0);
    depth = view.depth;
  }
  const Eigen::Matrix3f camera_from_world = world_from_camera.RotationMatrix().transpose().cast<float>();
  const Eigen::Vector3f origin = world_from_camera.translation.cast<float>();
  cv::Mat point_depth(camera.height, camera.width, CV_32F, cv::Scalar(INFINITY));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f p = camera_from_world * (cloud.points[i] - origin);
    if (p.z() <= 0) continue;
    const Eigen::Vector2d uv = camera.Project(p.cast<double>());
    const int u0 = static_cast<int>(std::floor(uv.x())), v0 = static_cast<int>(std::floor(uv.y()));
    Eigen::Vector3f c = cloud.HasColors() ? cloud.colors[i] : Eigen::Vector3f::Constant(0.5f);
    if (dim) c = Eigen::Vector3f::Constant(0.35f + 0.3f * c.mean());
    for (int v = v0; v <= v0 + 1; ++v) {
      for (int u = u0; u <= u0 + 1; ++u) {
        if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
        const float mesh_depth = depth.at<float>(v, u);
        // Over a mesh only where clearly in front of it: the points on its surface would hide it.
        if ((mesh_depth > 0 && p.z() > mesh_depth - 0.01f) || p.z() >= point_depth.at<float>(v, u)) continue;
        point_depth.at<float>(v, u) = p.z();
        colour.at<cv::Vec3f>(v, u) = cv::Vec3f(c.z(), c.y(), c.x());
      }
    }
  }
  cv::Mat picture;
  colour.convertTo(picture, CV_8UC3, 255.0);
  return picture;
}

std::string PictureHtml(const cv::Mat& picture, const std::string& caption) {
  std::vector<uchar> png;
  cv::imencode(".png", picture, png);
  return "<figure><img src=\"data:image/png;base64," +
         Base64(std::string_view(reinterpret_cast<const char*>(png.data()), png.size())) + "\"><figcaption>" +
         EscapeMarkup(caption) + "</figcaption></figure>\n";
}

std::string Pictures(const SceneModel& model, const PointCloud& cloud, const std::vector<ObjectModel>& models,
                     const ReportOptions& options) {
  std::vector<TriangleMesh> primitives, objects;
  for (const ScenePrimitive& primitive : model.primitives) {
    TriangleMesh mesh = primitive.shape.ToMesh();
    mesh.materials = {Material{"", PrimitiveColour(primitive.shape.type), {}}};
    mesh.triangle_materials.clear();
    mesh.triangle_uvs.clear();
    primitives.push_back(std::move(mesh));
  }
  for (const SceneObject& object : model.objects) {
    const ObjectModel* found = FindObjectModel(models, object.name);
    if (found == nullptr) continue;
    TriangleMesh mesh = found->mesh;
    mesh.Transform(object.world_from_object);
    objects.push_back(std::move(mesh));
  }
  Eigen::AlignedBox3f solids;
  for (const std::vector<TriangleMesh>* list : {&primitives, &objects}) {
    for (const TriangleMesh& mesh : *list) {
      for (const Eigen::Vector3f& v : mesh.vertices) solids.extend(v);
    }
  }
  const Eigen::AlignedBox3f box = SceneFocus(cloud, solids);
  if (box.isEmpty()) return "";
  const auto [camera, world_from_camera] = OverviewCamera(box, options.picture_width_px);
  std::string html = "<h2>The scene, level by level</h2>\n<div class=\"pictures\">\n";
  if (!cloud.points.empty()) {
    html += PictureHtml(RenderPicture(cloud, {}, camera, world_from_camera),
                        "Level 1: dense cloud (" + std::to_string(cloud.points.size()) + " points)");
  }
  if (!primitives.empty()) {
    html += PictureHtml(RenderPicture(cloud, primitives, camera, world_from_camera),
                        "Level 2: " + std::to_string(primitives.size()) + " primitives (cuboids orange, cylinders blue)");
  }
  if (!objects.empty()) {
    html += PictureHtml(RenderPicture(cloud, objects, camera, world_from_camera),
                        "Level 3: " + std::to_string(objects.size()) + " known objects at their fused poses");
  }
  return html + "</div>\n";
}

std::string Timings(const SceneModel& model) {
  std::vector<std::vector<std::string>> rows;
  double total = 0;
  for (const auto& [stage, seconds] : model.timings_s) total += seconds;
  // Stages in the order they ran, then the bookkeeping entries (validate, write...).
  std::vector<std::string> order = {stage_names::kValidate};
  order.insert(order.end(), model.stages.begin(), model.stages.end());
  for (const auto& [stage, seconds] : model.timings_s) {
    if (std::find(order.begin(), order.end(), stage) == order.end()) order.push_back(stage);
  }
  for (const std::string& stage : order) {
    const auto found = model.timings_s.find(stage);
    if (found == model.timings_s.end()) continue;
    rows.push_back({stage, FormatFixed(found->second, 2), FormatFixed(100 * found->second / std::max(total, 1e-9), 1)});
  }
  rows.push_back({"total", FormatFixed(total, 2), "100.0"});
  return "<h2>Stages</h2>\n" + Table({"stage", "seconds", "%"}, rows);
}

std::string Counts(const SceneModel& model, const PointCloud& cloud) {
  const auto cylinders = std::count_if(model.primitives.begin(), model.primitives.end(), [](const ScenePrimitive& p) {
    return p.shape.type == Primitive::Type::kCylinder;
  });
  std::string levels;
  for (const int level : model.levels) levels += (levels.empty() ? "" : ", ") + std::to_string(level);
  return "<h2>Counts</h2>\n" +
         Table({"what", "count"},
               {{"levels", levels.empty() ? "none" : levels},
                {"frames", std::to_string(model.frames.size())},
                {"dense cloud points", std::to_string(cloud.points.size())},
                {"primitives: cylinders", std::to_string(cylinders)},
                {"primitives: cuboids", std::to_string(model.primitives.size() - cylinders)},
                {"primitives explained by known objects", std::to_string(model.explained_primitives.size())},
                {"known objects found", std::to_string(model.objects.size())}});
}

// Each registered frame's correction in sigmas of the priors along the sequence (dots), the
// frames left out in red at the bottom: an arc that the images pulled off its priors shows as a
// hump.
std::string CorrectionsSvg(const SceneModel& model) {
  constexpr int kWidth = 640, kHeight = 180, kLeft = 40, kBottom = 24;
  double top = 3;
  for (const SceneFrame& frame : model.frames) {
    if (frame.registration.correction) top = std::max(top, frame.registration.correction->sigmas);
  }
  const double n = std::max<std::size_t>(1, model.frames.size() - 1);
  const auto x = [&](std::size_t i) { return kLeft + (kWidth - kLeft - 10) * (i / n); };
  const auto y = [&](double sigmas) { return kHeight - kBottom - (kHeight - kBottom - 10) * sigmas / top; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
      << "\" font-size=\"11\">\n<line x1=\"" << kLeft << "\" y1=\"" << y(0) << "\" x2=\"" << kWidth - 10 << "\" y2=\""
      << y(0) << "\" stroke=\"#888\"/>\n";
  for (int sigmas = 1; sigmas <= static_cast<int>(top); ++sigmas) {
    svg << "<text x=\"" << kLeft - 6 << "\" y=\"" << y(sigmas) + 4 << "\" text-anchor=\"end\">" << sigmas << "</text>\n";
  }
  svg << "<text x=\"" << kWidth / 2 << "\" y=\"" << kHeight - 4
      << "\" text-anchor=\"middle\">frame (correction in sigmas of the priors; red: left out)</text>\n";
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    const FrameRegistration& r = model.frames[i].registration;
    if (r.correction) {
      svg << "<circle cx=\"" << x(i) << "\" cy=\"" << y(r.correction->sigmas) << "\" r=\"2.5\" fill=\"#1f77b4\"/>\n";
    } else if (!r.registered) {
      svg << "<circle cx=\"" << x(i) << "\" cy=\"" << y(0) << "\" r=\"3\" fill=\"#d62728\"/>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

// Level 1's poses: the accuracy its priors used, the hand-eye offset, what was found rigid to the
// camera (the mask in `out`), every frame it left out or resected, with why, and the corrections
// along the sequence.
std::string Poses(const SceneModel& model, const std::filesystem::path& out) {
  if (!model.pose_accuracy && !model.kinematic_camera_from_camera) return "";
  std::vector<std::vector<std::string>> rows;
  if (model.pose_accuracy) {
    const ScenePoseAccuracy& accuracy = *model.pose_accuracy;
    const auto text = [](const PoseAccuracy& a) {
      return FormatFixed(a.rotation_deg, 3) + " deg / " + FormatFixed(1000 * a.translation_m, 2) + " mm";
    };
    rows.push_back({"priors (per axis, one sigma)",
                    text(accuracy.used) + (accuracy.source == "capture" ? " (stated in scene.json)" : " (estimated)")});
    rows.push_back({"spread of the corrections", accuracy.estimated ? text(*accuracy.estimated) : "too few frames to tell"});
    if (const std::optional<ScenePlacement>& placement = accuracy.placement) {
      rows.push_back({"placement in the world frame (predicted, per axis, one sigma)",
                      text(placement->median) + "; arm errors correlated " + FormatFixed(placement->correlation, 2) +
                          " from frame to frame, worth " + FormatFixed(placement->independent_frames, 1) +
                          " independent frames" +
                          (placement->hand_eye ? "; hand-eye offset to " + text(*placement->hand_eye) : std::string())});
      if (!placement->warning.empty()) rows.push_back({"placement weak", placement->warning});
    }
  }
  if (model.kinematic_camera_from_camera) {
    const Rigid3d& hand_eye = *model.kinematic_camera_from_camera;
    rows.push_back({"hand-eye offset", FormatFixed(RotationDistanceDeg(hand_eye, Rigid3d()), 3) + " deg / " +
                                           FormatFixed(1000 * hand_eye.translation.norm(), 2) + " mm"});
  }
  std::vector<std::vector<std::string>> frames;
  int registered = 0, keyframes = 0;
  for (const SceneFrame& frame : model.frames) {
    registered += frame.registration.registered;
    keyframes += frame.registration.keyframe;
    if (!frame.registration.suspect.empty()) {
      frames.push_back({frame.image, "suspect", frame.registration.suspect});
    }
    // A frame between keyframes has its note in the scene model (how it was followed).
    if (frame.registration.note.empty() || !frame.registration.keyframe) continue;
    frames.push_back({frame.image, frame.registration.registered ? "resected" : "left out", frame.registration.note});
  }
  rows.push_back({"frames registered", std::to_string(registered) + " of " + std::to_string(model.frames.size())});
  if (keyframes < static_cast<int>(model.frames.size())) {
    rows.push_back({"keyframes", std::to_string(keyframes) + " of " + std::to_string(model.frames.size()) +
                                     " (the others followed from them: scene model frames[i].keyframe and "
                                     "registration_note)"});
  }
  cv::Mat mask;
  if (!model.camera_mask.empty()) mask = cv::imread((out / model.camera_mask).string(), cv::IMREAD_GRAYSCALE);
  if (!mask.empty()) {
    rows.push_back({"rigid to the camera (masked)",
                    FormatFixed(100.0 * (1.0 - cv::countNonZero(mask) / static_cast<double>(mask.total())), 1) +
                        "% of the image"});
  }
  std::string html = "<h2>Camera poses</h2>\n" + Table({"what", "value"}, rows);
  if (!frames.empty()) html += Table({"frame", "outcome", "why"}, frames);
  html += CorrectionsSvg(model);
  if (!mask.empty()) {
    cv::Mat shown;
    cv::cvtColor(mask, shown, cv::COLOR_GRAY2BGR);
    html += PictureHtml(shown, "what Level 1 found rigid to the camera (black: masked in the frames that see it)");
  }
  return html;
}

// The sections of an evaluation (report/evaluation.h).
std::string Evaluation(const SceneEvaluation& eval) {
  std::string html = "<h2>Against the ground truth</h2>\n";
  if (!eval.cameras.empty()) {
    std::vector<std::vector<std::string>> table;
    for (const CameraPoseErrors& c : eval.cameras) {
      if (c.key == "limit_without_hand_eye") continue;
      table.push_back({c.label, FormatFixed(c.rotation_deg.mean, 3), FormatFixed(c.rotation_deg.max, 3),
                       FormatFixed(1000 * c.translation_m.mean, 2), FormatFixed(1000 * c.translation_m.max, 2)});
    }
    html += "<h3>Camera poses</h3>\n" + Table({"poses", "rot mean deg", "rot max deg", "pos mean mm", "pos max mm"}, table);
  }
  if (!eval.clouds.empty()) {
    // By name, as eval.json lists them.
    std::vector<const CloudEvaluation*> clouds;
    for (const CloudEvaluation& cloud : eval.clouds) clouds.push_back(&cloud);
    std::sort(clouds.begin(), clouds.end(), [](const CloudEvaluation* a, const CloudEvaluation* b) { return a->name < b->name; });
    std::vector<std::vector<std::string>> table;
    for (const CloudEvaluation* cloud : clouds) {
      for (const FScore& f : cloud->scores) {
        table.push_back({cloud->name, FormatFixed(1000 * f.threshold_m, 0), FormatFixed(f.precision, 3),
                         FormatFixed(f.recall, 3), FormatFixed(f.fscore, 3)});
      }
    }
    html += "<h3>Level 1: cloud F-score</h3>\n" + Table({"cloud", "tau mm", "precision", "recall", "F-score"}, table);
  }
  if (eval.primitives) {
    const PrimitiveMetrics& p = eval.primitives->metrics;
    html += "<h3>Level 2: primitives</h3>\n" +
            Table({"true", "predicted", "detected", "false pos", "type acc", "ADD-S AUC", "ADD-S < 2 cm"},
                  {{std::to_string(p.num_truth), std::to_string(p.num_predictions), std::to_string(p.num_detected),
                    std::to_string(p.num_false_positives), FormatFixed(p.type_accuracy, 3), FormatFixed(p.add_s.auc, 3),
                    FormatFixed(p.add_s_accuracy_2cm, 3)}});
    html += CurveSvg(p.add_s, "primitives ADD-S");
  }
  if (eval.objects) {
    const PoseMetrics& o = eval.objects->metrics;
    std::vector<std::vector<std::string>> table;
    for (const PoseMatch& m : o.matches) {
      const bool found = m.predicted >= 0;
      table.push_back({eval.objects->true_names[m.truth], found ? "yes" : "no", found ? FormatFixed(1000 * m.add_m, 1) : "-",
                       found ? FormatFixed(m.rotation_deg, 2) : "-", found ? FormatFixed(1000 * m.translation_m, 1) : "-",
                       found ? eval.objects->predicted[m.predicted].detector : "-"});
    }
    html += "<h3>Level 3: known-object poses (ADD, ADD-S if symmetric)</h3>\n" +
            Table({"true object", "found", "ADD mm", "rot deg", "trans mm", "detector"}, table) + "<p>ADD AUC " +
            FormatFixed(o.auc, 3) + ", ADD &lt; 2 cm " + FormatFixed(o.accuracy_2cm, 3) + ", false positives " +
            std::to_string(o.num_false_positives) + "</p>\n";
    html += CurveSvg(o.curve, "known objects ADD");
  }
  if (const std::optional<DetectionRates>& d = eval.detection_rates) {
    const auto row = [&](const char* label, int detected, double rate) {
      return std::vector<std::string>{label, std::to_string(detected) + " / " + std::to_string(d->num_objects),
                                      FormatFixed(rate, 3)};
    };
    html += "<h3>Detection rate (the paper's Table I rule)</h3>\n" +
            Table({"module", "detected", "rate"},
                  {row("Level 2 primitives alone", d->primitives_detected, d->primitives_rate),
                   row("Level 3 known objects alone", d->known_detected, d->known_rate),
                   row("integrated scene", d->integrated_detected, d->integrated_rate)});
  }
  return html;
}

// Per object: its grasps, the best one's score, width and robustness, and what blocked the rest.
std::string Grasps(const GraspPlan& plan) {
  std::vector<std::vector<std::string>> rows;
  for (const ObjectGrasps& object : plan.objects) {
    std::vector<std::string> row = {object.object, object.kind, std::to_string(object.grasps.size())};
    if (object.grasps.empty()) {
      row.insert(row.end(), {"-", "-", "-"});
    } else {
      const Grasp& best = object.grasps.front();
      row.insert(row.end(), {FormatFixed(best.score(), 2), FormatFixed(1000 * best.width, 1), FormatFixed(best.robustness, 2)});
    }
    row.push_back(std::to_string(object.collision_free) + " / " + std::to_string(object.closing));
    row.push_back("table " + std::to_string(object.blocked_by_table) + ", objects " + std::to_string(object.blocked_by_objects) +
                  ", cloud " + std::to_string(object.blocked_by_cloud) + ", itself " + std::to_string(object.blocked_by_itself) +
                  "; fragile " + std::to_string(object.fragile));
    rows.push_back(std::move(row));
  }
  return "<h2>Grasps</h2>\n<p>" + EscapeMarkup(plan.BriefReport()) + " (OUT/grasps.json; the best of each in the 3D view's grasp layer).</p>\n" +
         Table({"object", "kind", "grasps", "best score", "width mm", "robustness", "free / closing", "blocked by"}, rows);
}

}  // namespace

void WriteReportPage(const std::filesystem::path& path, const std::string& title, const SceneModel& model,
                     const PointCloud& cloud, const std::vector<ObjectModel>& models, const SceneEvaluation* evaluation,
                     const ReportOptions& options, const GraspPlan* grasps) {
  THROW_CHECK_OPTIONS(options);
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>mvfusion report: " +
                     EscapeMarkup(title) +
                     "</title>\n<style>\nbody { font: 14px sans-serif; margin: 24px; max-width: 1200px; }\n"
                     "table { border-collapse: collapse; margin: 8px 0 16px; }\n"
                     "th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }\n"
                     "th:first-child, td:first-child { text-align: left; }\n"
                     ".pictures { display: flex; flex-wrap: wrap; gap: 12px; }\nfigure { margin: 0; }\n"
                     "</style>\n</head>\n<body>\n<h1>mvfusion report: " +
                     EscapeMarkup(title) + "</h1>\n<p>The 3D view is in <a href=\"index.html\">index.html</a>.</p>\n";
  page += Pictures(model, cloud, models, options);
  page += Timings(model);
  page += Poses(model, path.parent_path());
  page += Counts(model, cloud);
  if (grasps) page += Grasps(*grasps);
  if (evaluation) page += Evaluation(*evaluation);
  page += "</body>\n</html>\n";
  WriteFileAtomically(path, page);
}

}  // namespace mvf
