#include "mvf/shapes/primitive_shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PrimitiveShapesOptions, refinement, segmentation, voting, fit, min_inlier_ratio, max_size_to_points, min_size_m, type_switch_margin, type_normal_max_deg, fit_cloud_points, min_points, split_touching, footprint_split, split_margin, notch_cut_max_score, notch_cut_min_part_share, split_min_colour_step, merge_fragments, fragment_margin_m, fragment_share, merge_pieces, piece_gap_m, piece_overlap_share, piece_margin, drop_duplicates, duplicate_share)

bool PrimitiveShapesOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("refinement", refinement)
      .Part("segmentation", segmentation)
      .Part("voting", voting)
      .Part("fit", fit)
      .InRange("min_inlier_ratio", min_inlier_ratio, 0.0, 1.0)
      .AtLeast("max_size_to_points", max_size_to_points, 1.0)
      .AtLeast("min_size_m", min_size_m, 0.0)
      .InRange("type_switch_margin", type_switch_margin, 0.0, 1.0)
      .InOpenClosed("type_normal_max_deg", type_normal_max_deg, 0.0, 180.0)
      .AtLeast("min_points", min_points, 10)
      .Part("footprint_split", footprint_split)
      .InRange("split_margin", split_margin, 0.0, 1.0)
      .InRange("notch_cut_max_score", notch_cut_max_score, 0.0, 1.0)
      .InRange("notch_cut_min_part_share", notch_cut_min_part_share, 0.0, 1.0)
      .AtLeast("split_min_colour_step", split_min_colour_step, 0.0)
      .AtLeast("fragment_margin_m", fragment_margin_m, 0.0)
      .InOpenClosed("fragment_share", fragment_share, 0.0, 1.0)
      .AtLeast("piece_gap_m", piece_gap_m, 0.0)
      .InOpenClosed("piece_overlap_share", piece_overlap_share, 0.0, 1.0)
      .InRange("piece_margin", piece_margin, 0.0, 1.0)
      .InOpenClosed("duplicate_share", duplicate_share, 0.0, 1.0);
}

std::string PrimitiveShapesResult::BriefReport() const {
  std::ostringstream text;
  int instances_total = 0;
  for (const auto& view : instances) instances_total += static_cast<int>(view.size());
  text << refinement.BriefReport() << "; " << instances_total << " instances in " << instances.size() << " views; "
       << voting.objects.size() << " merged objects (" << voting.num_suppressed << " suppressed, " << voting.num_fragments
       << " fragments dropped); " << primitives.size()
       << " primitives (" << counts.split << " objects split as touching, " << counts.rejected << " fits rejected, "
       << counts.absorbed << " fragments merged, " << counts.pieces << " pieces joined, " << counts.duplicates
       << " duplicates dropped)";
  return text.str();
}

std::vector<std::vector<SegmentedInstance>> SegmentViews(const std::vector<VirtualView>& views, const TablePlane& table,
                                                         const PrimitiveSegmenter& segmenter,
                                                         std::vector<InstancePoints>* points) {
  const ViewSurfaceOptions surface = segmenter.Surface();
  std::vector<std::vector<SegmentedInstance>> instances(views.size());
  std::vector<std::vector<InstancePoints>> per_view(views.size());
  tbb::parallel_for(std::size_t{0}, views.size(), [&](std::size_t k) {
    const ViewSurface view_surface = ComputeViewSurface(views[k], surface);
    instances[k] = segmenter.Segment(views[k], view_surface, table);
    if (points) per_view[k] = UnprojectInstances(static_cast<int>(k), view_surface, instances[k], surface.border_px);
  });
  if (points) {
    points->clear();
    for (auto& view : per_view) {
      for (InstancePoints& instance : view) points->push_back(std::move(instance));
    }
  }
  return instances;
}

namespace {

std::optional<FittedPrimitive> FitOne(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<Eigen::Vector3d>& normals, PrimitiveClass label, int views,
                                      const TablePlane& table, const PrimitiveShapesOptions& options) {
  const std::optional<Primitive::Type> type = FittedType(label);
  if (!type) return std::nullopt;
  // Normals are needed by the fits; drop the points without one.
  std::vector<Eigen::Vector3d> p, n;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (normals[i].isZero()) continue;
    p.push_back(points[i]);
    n.push_back(normals[i]);
  }
  if (static_cast<int>(p.size()) < options.min_points) return std::nullopt;
  std::optional<PrimitiveFit> fit = FitPrimitive(*type, p, n, table, options.fit);
  if (options.type_switch_margin < 1) {
    const Primitive::Type other = *type == Primitive::Type::kCuboid ? Primitive::Type::kCylinder : Primitive::Type::kCuboid;
    std::optional<PrimitiveFit> alternative = FitPrimitive(other, p, n, table, options.fit);
    const double min_cos = std::cos(options.type_normal_max_deg * M_PI / 180);
    auto share = [&](const PrimitiveFit& f) {
      return NormalConsistentShare(f.shape, p, n, options.fit.inlier_threshold_m, min_cos);
    };
    if (alternative && (!fit || share(*alternative) > share(*fit) + options.type_switch_margin)) {
      fit = std::move(alternative);
      label = other == Primitive::Type::kCuboid ? PrimitiveClass::kCuboid : PrimitiveClass::kCylinder;
    }
  }
  if (!fit || fit->inlier_ratio < options.min_inlier_ratio) return std::nullopt;
  // A solid far larger than its points (a disc 40 cm across through a 3 cm sliver) is not what
  // they show: a can seen from one side spans about its whole size already.
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3d& point : p) bounds.extend(point);
  // (A cylinder's size is its diameter twice and its height.)
  if (fit->shape.size.maxCoeff() > options.max_size_to_points * bounds.diagonal().norm()) return std::nullopt;
  if (fit->shape.size.minCoeff() < options.min_size_m) return std::nullopt;
  return FittedPrimitive{fit->shape, label, fit->inlier_ratio, views, points};
}

// Parts of a split object are split again at most this many times (three levels in all).
constexpr int kMaxSplitDepth = 2;

// The points of one solid, what it was fitted from.
struct FitInput {
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<Eigen::Vector3f> colors;  // RGB in [0, 1], one per point, or empty
  // Appends point i of `from`.
  void Add(const FitInput& from, std::size_t i) {
    points.push_back(from.points[i]);
    normals.push_back(from.normals[i]);
    if (!from.colors.empty()) colors.push_back(from.colors[i]);
  }
};

// How many of `points` `shape` explains with their `normals` (NormalConsistentShare, as for the type).
double Explained(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                 const std::vector<Eigen::Vector3d>& normals, const PrimitiveShapesOptions& options) {
  const double min_cos = std::cos(options.type_normal_max_deg * M_PI / 180);
  return NormalConsistentShare(shape, points, normals, options.fit.inlier_threshold_m, min_cos) *
         static_cast<double>(points.size());
}

// A solid of a split object and its points.
struct SplitPart {
  FittedPrimitive fit;
  FitInput input;
};

// The footprint split of one object (see the header), its parts split again up to `depth` more
// times: the parts with their fits, or nothing where the split is not kept. Where the object has
// a solid (`whole`), every part must have one, and the parts' solids must explain more than
// split_margin of their points more than the whole's does, or no less with a colour step of
// split_min_colour_step across every part's border (a cut at a neck only); where it has none,
// the parts whose fits are rejected are left out.
std::vector<SplitPart> SplitTouching(const std::optional<FittedPrimitive>& whole, const FitInput& input,
                                     const MergedObject& object, const TablePlane& table,
                                     const PrimitiveShapesOptions& options, int depth) {
  if (depth < 0 || static_cast<int>(input.points.size()) < 2 * options.min_points) return {};
  // The notch cut only where the object has no solid (a blob of several) or a solid that fits
  // it poorly (two objects that one solid explains in part): an outline loses bites where no view
  // saw the points, and the parts of a can cut at such bites can explain its points better than
  // its one well-fitting solid does (false solids on the sparse and default benchmark levels,
  // docs/decisions/2026-12-22-notch-cut-on-blobs-only.md).
  FootprintSplitOptions footprint = options.footprint_split;
  if (whole && whole->score >= options.notch_cut_max_score) footprint.min_notch_m = 0;
  int num_parts = 1;
  bool by_notch = false;
  const std::vector<int> part = SplitFootprint(input.points, table, footprint, &num_parts, &by_notch);
  if (num_parts < 2) return {};
  std::vector<FitInput> inputs(num_parts);
  for (std::size_t i = 0; i < part.size(); ++i) inputs[part[i]].Add(input, i);
  if (whole && by_notch) {
    for (const FitInput& piece : inputs) {
      if (piece.points.size() < options.notch_cut_min_part_share * input.points.size()) return {};
    }
  }
  std::vector<SplitPart> parts;
  double explained = 0, explained_by_whole = 0;
  std::size_t num_points = 0;
  for (const FitInput& piece : inputs) {
    std::optional<FittedPrimitive> fit = FitOne(piece.points, piece.normals, object.label, object.views, table, options);
    std::vector<SplitPart> pieces = SplitTouching(fit, piece, object, table, options, depth - 1);
    if (pieces.empty() && fit) pieces.push_back({std::move(*fit), piece});
    if (pieces.empty() && whole) return {};
    for (SplitPart& p : pieces) {
      explained += Explained(p.fit.shape, p.input.points, p.input.normals, options);
      if (whole) explained_by_whole += Explained(whole->shape, p.input.points, p.input.normals, options);
      num_points += p.input.points.size();
      parts.push_back(std::move(p));
    }
  }
  if (parts.empty()) return {};
  const double margin = options.split_margin * static_cast<double>(num_points);
  if (explained > explained_by_whole + margin) return parts;
  // Where one solid explains the points as well, the colours decide: every part's border with
  // the rest shows a colour step (the step is symmetric: of two parts, one is enough).
  // Not for a notch cut of a solid: a tall can's halo, cut off at a notch, steps in colour too.
  if (!whole || by_notch || options.split_min_colour_step == 0 || explained < explained_by_whole - margin) return {};
  for (std::size_t k = 0; k < (inputs.size() == 2 ? 1 : inputs.size()); ++k) {
    FitInput rest;
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      if (j == k) continue;
      for (std::size_t i = 0; i < inputs[j].points.size(); ++i) rest.Add(inputs[j], i);
    }
    if (ColourStep(inputs[k].points, inputs[k].colors, rest.points, rest.colors) < options.split_min_colour_step) {
      return {};
    }
  }
  return parts;
}

// The parts' borders from the footprint are where it narrows, not always where the objects
// touch (a box's corner against another's side goes to the side's part): each point of the parts
// goes to the part whose solid's surface is nearest, and the parts are fitted again; kept where
// every refit is accepted.
void ReassignToNearestSolid(const MergedObject& object, const TablePlane& table, const PrimitiveShapesOptions& options,
                            std::vector<SplitPart>* parts) {
  std::vector<FitInput> inputs(parts->size());
  for (const SplitPart& part : *parts) {
    for (std::size_t i = 0; i < part.input.points.size(); ++i) {
      const Eigen::Vector3d& p = part.input.points[i];
      std::size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < parts->size(); ++k) {
        const double d = std::abs((*parts)[k].fit.shape.SignedDistance(p));
        if (d < best) {
          best = d;
          nearest = k;
        }
      }
      inputs[nearest].Add(part.input, i);
    }
  }
  std::vector<SplitPart> refitted;
  for (FitInput& input : inputs) {
    std::optional<FittedPrimitive> fit = FitOne(input.points, input.normals, object.label, object.views, table, options);
    if (!fit) return;
    refitted.push_back({std::move(*fit), std::move(input)});
  }
  *parts = std::move(refitted);
}

// `options` for a refit that keeps the solid's type (the other solid never replaces it).
PrimitiveShapesOptions KeepingTheType(const PrimitiveShapesOptions& options) {
  PrimitiveShapesOptions same_type = options;
  same_type.type_switch_margin = 1;
  return same_type;
}

// The fragment merge (see the header). `points` and `normals` are what each fit was made from;
// a fit absorbed into another becomes nullopt. Returns the number absorbed.
int MergeFragments(std::vector<std::optional<FittedPrimitive>>* fits, std::vector<std::vector<Eigen::Vector3d>>* points,
                   std::vector<std::vector<Eigen::Vector3d>>* normals, const TablePlane& table,
                   const PrimitiveShapesOptions& options) {
  std::vector<std::size_t> order;  // by volume, largest first
  for (std::size_t k = 0; k < fits->size(); ++k) {
    if ((*fits)[k]) order.push_back(k);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return (*fits)[a]->shape.Volume() > (*fits)[b]->shape.Volume();
  });
  std::vector<char> grown(fits->size(), 0);
  int absorbed = 0;
  // Smallest first, so that a fragment of a fragment reaches the largest solid with the points.
  for (std::size_t i = order.size(); i-- > 1;) {
    const std::size_t small = order[i];
    if (!(*fits)[small]) continue;  // absorbed by a smaller duplicate (below)
    double best_share = 0;
    std::size_t best = small;
    for (std::size_t j = 0; j < i; ++j) {
      if (!(*fits)[order[j]]) continue;
      const double share = ShareInsideGrown((*fits)[small]->points, (*fits)[order[j]]->shape, options.fragment_margin_m);
      if (share > best_share) {
        best_share = share;
        best = order[j];
      }
    }
    if (best == small || best_share < options.fragment_share) continue;
    // A fragment is seen by fewer views than its solid. A smaller solid that more views found is
    // no fragment: it keeps its own points, unless the larger one lies mostly on or inside it too
    // (the same object found twice, the larger copy fattened), which then goes.
    std::size_t from = small, to = best;
    if ((*fits)[small]->views > (*fits)[best]->views) {
      if (ShareInsideGrown((*fits)[best]->points, (*fits)[small]->shape, options.fragment_margin_m) < options.fragment_share) {
        continue;
      }
      std::swap(from, to);
    }
    auto append = [](std::vector<Eigen::Vector3d>* target, std::vector<Eigen::Vector3d>* source) {
      target->insert(target->end(), source->begin(), source->end());
      source->clear();
    };
    append(&(*points)[to], &(*points)[from]);
    append(&(*normals)[to], &(*normals)[from]);
    (*fits)[from].reset();
    grown[from] = 0;
    grown[to] = 1;
    ++absorbed;
  }
  // Refitted with the fragments' points, as the solid its own points chose (the fragments' points
  // lie off its surface by up to the margin, which should not decide the type); kept as it was
  // when the refit is rejected.
  const PrimitiveShapesOptions same_type = KeepingTheType(options);
  tbb::parallel_for(std::size_t{0}, fits->size(), [&](std::size_t k) {
    if (!grown[k]) return;
    const FittedPrimitive& before = *(*fits)[k];
    std::optional<FittedPrimitive> refit = FitOne((*points)[k], (*normals)[k], before.label, before.views, table, same_type);
    if (refit) (*fits)[k] = std::move(refit);
  });
  return absorbed;
}

// The pieces' merge (see the header): pairs in the order of `fits`, a joined solid tried again
// against the rest. Returns the number joined.
int MergePieces(std::vector<std::optional<FittedPrimitive>>* fits, std::vector<std::vector<Eigen::Vector3d>>* points,
                std::vector<std::vector<Eigen::Vector3d>>* normals, const TablePlane& table,
                const PrimitiveShapesOptions& options) {
  auto axis_of = [](const Primitive& shape) -> Eigen::Vector3d {
    return shape.world_from_shape.rotation * Eigen::Vector3d::UnitZ();
  };
  auto on_one_axis = [&](const Primitive& a, const Primitive& b) {
    if (a.type != Primitive::Type::kCylinder || b.type != Primitive::Type::kCylinder) return false;
    // The longer piece's axis is the better one: a short piece's may be 10-20 deg off.
    const Eigen::Vector3d axis = axis_of(a.size.z() >= b.size.z() ? a : b);
    const double r = std::min(a.radius(), b.radius());
    if (std::abs(axis_of(a).dot(axis_of(b))) < std::cos(20 * M_PI / 180)) return false;
    if (std::abs(a.radius() - b.radius()) > std::max(0.003, 0.15 * r)) return false;
    const Eigen::Vector3d d = b.world_from_shape.translation - a.world_from_shape.translation;
    if ((d - d.dot(axis) * axis).norm() > 0.3 * r) return false;  // off the axis line
    const double gap = std::abs(d.dot(axis)) - 0.5 * (a.size.z() + b.size.z());
    return gap <= options.piece_gap_m;
  };
  // Solids that cannot both be objects: one's volume in part inside the other.
  auto overlapping = [&](const Primitive& a, const Primitive& b) {
    return OverlapsAny(a, {b}, options.piece_overlap_share) || OverlapsAny(b, {a}, options.piece_overlap_share);
  };
  const PrimitiveShapesOptions same_type = KeepingTheType(options);
  int merged = 0;
  for (std::size_t i = 0; i < fits->size(); ++i) {
    for (std::size_t j = i + 1; j < fits->size() && (*fits)[i]; ++j) {
      if (!(*fits)[j]) continue;
      const bool on_axis = on_one_axis((*fits)[i]->shape, (*fits)[j]->shape);
      if (!on_axis && !overlapping((*fits)[i]->shape, (*fits)[j]->shape)) continue;
      std::vector<Eigen::Vector3d> p = (*points)[i], n = (*normals)[i];
      p.insert(p.end(), (*points)[j].begin(), (*points)[j].end());
      n.insert(n.end(), (*normals)[j].begin(), (*normals)[j].end());
      const FittedPrimitive &a = *(*fits)[i], &b = *(*fits)[j];
      // Pieces on one axis stay a cylinder; overlapping solids are fitted as any object is.
      std::optional<FittedPrimitive> whole =
          FitOne(p, n, a.label, std::max(a.views, b.views), table, on_axis ? same_type : options);
      if (!whole || (on_axis && whole->shape.type != Primitive::Type::kCylinder)) continue;
      const double by_pieces =
          Explained(a.shape, (*points)[i], (*normals)[i], options) + Explained(b.shape, (*points)[j], (*normals)[j], options);
      const double margin = on_axis ? options.piece_margin : options.split_margin;
      if (Explained(whole->shape, p, n, options) < by_pieces - margin * static_cast<double>(p.size())) {
        continue;
      }
      (*fits)[i] = std::move(whole);
      (*points)[i] = std::move(p);
      (*normals)[i] = std::move(n);
      (*fits)[j].reset();
      (*points)[j].clear();
      (*normals)[j].clear();
      ++merged;
      j = i;  // the grown solid may meet one it passed
    }
  }
  return merged;
}

// The duplicates' drop (see the header): `fits` by views, then points, each kept unless it or a
// kept one lies mostly inside the other. Returns the number dropped.
int DropDuplicates(std::vector<std::optional<FittedPrimitive>>* fits, double share) {
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < fits->size(); ++k) {
    if ((*fits)[k]) order.push_back(k);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const FittedPrimitive &x = *(*fits)[a], &y = *(*fits)[b];
    return std::make_pair(x.views, x.points.size()) > std::make_pair(y.views, y.points.size());
  });
  std::vector<Primitive> kept;
  int dropped = 0;
  for (const std::size_t k : order) {
    const Primitive& solid = (*fits)[k]->shape;
    const bool duplicate = OverlapsAny(solid, kept, share) || std::any_of(kept.begin(), kept.end(), [&](const Primitive& other) {
                             return OverlapsAny(other, {solid}, share);
                           });
    if (duplicate) {
      (*fits)[k].reset();
      ++dropped;
    } else {
      kept.push_back(solid);
    }
  }
  return dropped;
}

}  // namespace

std::vector<FittedPrimitive> FitMergedObjects(const std::vector<MergedObject>& objects, const PointCloud& cloud,
                                              const TablePlane& table, const PrimitiveShapesOptions& options,
                                              FitCounts* counts) {
  std::vector<std::vector<Eigen::Vector3d>> points(objects.size()), normals(objects.size());
  std::vector<std::vector<Eigen::Vector3f>> colors(objects.size());
  const bool with_colors = cloud.HasColors();
  if (options.fit_cloud_points && cloud.HasNormals()) {
    const std::vector<int> owner = AssignToObjects(cloud, objects, options.voting.voxel_size_m);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (owner[i] < 0) continue;
      points[owner[i]].push_back(cloud.points[i].cast<double>());
      normals[owner[i]].push_back(cloud.normals[i].cast<double>());
      if (with_colors) colors[owner[i]].push_back(cloud.colors[i]);
    }
  }
  std::vector<std::optional<FittedPrimitive>> fits(objects.size());
  std::vector<std::vector<SplitPart>> parts(objects.size());
  tbb::parallel_for(std::size_t{0}, objects.size(), [&](std::size_t k) {
    if (static_cast<int>(points[k].size()) < options.min_points) {
      points[k] = objects[k].points;
      normals[k] = objects[k].normals;
    }
    fits[k] = FitOne(points[k], normals[k], objects[k].label, objects[k].views, table, options);
    if (!options.split_touching) return;
    // The fallback points (the objects' voxel means) have no colours.
    if (colors[k].size() != points[k].size()) colors[k].clear();
    FitInput input{std::move(points[k]), std::move(normals[k]), std::move(colors[k])};
    parts[k] = SplitTouching(fits[k], input, objects[k], table, options, kMaxSplitDepth);
    if (parts[k].size() > 1) ReassignToNearestSolid(objects[k], table, options, &parts[k]);
    points[k] = std::move(input.points);
    normals[k] = std::move(input.normals);
  });
  FitCounts fit_counts;
  // The split objects' parts replace them, each a solid of its own from here on.
  for (std::size_t k = 0, n = objects.size(); k < n; ++k) {
    if (parts[k].empty()) continue;
    ++fit_counts.split;
    fits[k].reset();
    points[k].clear();
    normals[k].clear();
    for (SplitPart& part : parts[k]) {
      fits.emplace_back(std::move(part.fit));
      points.push_back(std::move(part.input.points));
      normals.push_back(std::move(part.input.normals));
    }
  }
  for (std::size_t k = 0; k < objects.size(); ++k) fit_counts.rejected += !fits[k] && parts[k].empty();
  fit_counts.absorbed = options.merge_fragments ? MergeFragments(&fits, &points, &normals, table, options) : 0;
  fit_counts.pieces = options.merge_pieces ? MergePieces(&fits, &points, &normals, table, options) : 0;
  fit_counts.duplicates = options.drop_duplicates ? DropDuplicates(&fits, options.duplicate_share) : 0;
  std::vector<FittedPrimitive> out;
  for (std::optional<FittedPrimitive>& fit : fits) {
    if (fit) out.push_back(std::move(*fit));
  }
  if (counts) *counts = fit_counts;
  return out;
}

std::vector<FittedPrimitive> FitSingleView(const std::vector<InstancePoints>& view_instances, const TablePlane& table,
                                           const PrimitiveShapesOptions& options) {
  std::vector<FittedPrimitive> out;
  for (const InstancePoints& instance : view_instances) {
    std::vector<Eigen::Vector3d> points, normals;
    for (std::size_t i = 0; i < instance.points.size(); ++i) {
      points.push_back(instance.points[i].cast<double>());
      normals.push_back(instance.normals[i].cast<double>());
    }
    std::optional<FittedPrimitive> fit = FitOne(points, normals, instance.label, 1, table, options);
    if (fit) out.push_back(std::move(*fit));
  }
  return out;
}

PrimitiveShapesResult EstimatePrimitiveShapes(const PointCloud& cloud, const std::vector<Camera>& cameras,
                                              const std::vector<Rigid3d>& world_from_camera,
                                              const std::vector<FusedDepthMap>& depth_maps,
                                              const PrimitiveShapesOptions& options, const ProgressCallback& progress,
                                              const std::optional<Eigen::Vector3d>& gravity) {
  THROW_CHECK_OPTIONS(options);
  PrimitiveShapesResult result;
  Timer timer;
  result.refinement = RefineDepth(cloud, cameras, world_from_camera, depth_maps, options.refinement, gravity);
  result.refinement_s = timer.ElapsedSeconds();
  if (progress) progress("depth refinement", 1, 1);
  if (!result.refinement.table) {
    spdlog::warn("primitive shapes: no table plane in the cloud; no primitives");
    return result;
  }
  const TablePlane& table = *result.refinement.table;
  timer.Restart();
  const std::unique_ptr<PrimitiveSegmenter> segmenter = options.segmentation.Make();
  std::vector<InstancePoints> points;
  result.instances = SegmentViews(result.refinement.views, table, *segmenter, &points);
  result.segmentation_s = timer.ElapsedSeconds();
  if (progress) progress("segmentation", 1, 1);
  timer.Restart();
  result.voting = VoteMultiView(points, options.voting);
  result.voting.num_fragments =
      FilterByDetectionShare(result.refinement.views, options.voting.min_view_share, &result.voting.objects);
  result.voting_s = timer.ElapsedSeconds();
  if (progress) progress("voting", 1, 1);
  timer.Restart();
  result.primitives =
      FitMergedObjects(result.voting.objects, result.refinement.object_cloud, table, options, &result.counts);
  result.fitting_s = timer.ElapsedSeconds();
  if (progress) progress("fitting", 1, 1);
  return result;
}

}  // namespace mvf
