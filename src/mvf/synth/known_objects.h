// Known objects for generated captures: procedural textured grocery boxes and cans, or meshes
// the user brings (e.g. a scanned HOPE object).
#pragma once

#include <filesystem>
#include <string>

#include "mvf/geometry/mesh.h"
#include "mvf/io/capture.h"
#include "mvf/util/random.h"

namespace mvf {

struct KnownModel {
  std::string name;
  TriangleMesh mesh;  // metres, in the object (mesh) frame
  Symmetry symmetry = Symmetry::kNone;
  // Empty for procedural models (written as OBJ); else the user's mesh file, copied with the
  // other files of its folder, and the scale that turns its units into metres.
  std::filesystem::path source;
  double source_scale = 1.0;
  // Instances placed on the table, side by side when 2; 0 lists the model in scene.json only
  // (a model the user has that is not on the table).
  int copies = 1;
};

// A box of cereal/cracker/gelatin proportions with a distinct label on each face, centred on
// its bounding box.
KnownModel MakeGroceryBox(const std::string& name, Rng& rng);
// A can with a label; half of them carry only horizontal bands and are marked cylindrical.
KnownModel MakeCan(const std::string& name, Rng& rng);
// A bottle's profile for MakeRevolvedMesh with a body of `radius`: 10-15 cm of body, a rounded
// shoulder and a neck of 30-45% of the radius, centred on its bounding box.
std::vector<Eigen::Vector2d> BottleProfile(double radius, Rng& rng);

// A bottle of one plain colour (no print, so keypoint detectors find nothing on it): a body, a
// rounded shoulder and a neck, revolved about z, marked cylindrical.
KnownModel MakeBottle(const std::string& name, Rng& rng);
// A box of one plain colour on every face (no print): sizes as the grocery boxes'.
KnownModel MakePlainBox(const std::string& name, Rng& rng);
// A box model (MakeGroceryBox, MakePlainBox) 10-15% longer along its longest side, same
// material, named box.name + "Large", not placed (copies 0): a model of a slightly different
// size that the detector must tell apart from the box on the table.
KnownModel MakeNearSizeTwin(const KnownModel& box, Rng& rng);
// Reads a user's mesh (OBJ or PLY), scaled into metres. Throws naming the file.
KnownModel LoadKnownModel(const std::filesystem::path& path, double scale, const std::string& name,
                          Symmetry symmetry);

}  // namespace mvf
