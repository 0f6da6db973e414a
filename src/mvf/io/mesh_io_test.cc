#include "mvf/io/mesh_io.h"

#include <gtest/gtest.h>

#include "mvf/io/atomic_file.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

using ::testing::HasSubstr;

TEST(MeshIo, ObjRoundTripKeepsGeometryUvsAndTexture) {
  testing::ScopedTempDir dir;
  TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.1, 0.2, 0.3));
  box.materials[0].texture = cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3));
  WriteObj(dir.path() / "box.obj", box);
  const TriangleMesh read = ReadMesh(dir.path() / "box.obj");
  ASSERT_EQ(read.vertices.size(), box.vertices.size());
  ASSERT_EQ(read.triangles.size(), box.triangles.size());
  ASSERT_TRUE(read.HasUvs());
  for (std::size_t i = 0; i < box.vertices.size(); ++i) {
    EXPECT_THAT(read.vertices[i], testing::MatrixNear(box.vertices[i], 1e-7));
  }
  for (std::size_t i = 0; i < box.triangle_uvs.size(); ++i) {
    EXPECT_THAT(read.triangle_uvs[i], testing::MatrixNear(box.triangle_uvs[i], 1e-7));
  }
  ASSERT_FALSE(read.materials[0].texture.empty());
  EXPECT_EQ(read.materials[0].texture.at<cv::Vec3b>(3, 3), cv::Vec3b(1, 2, 3));
}

TEST(MeshIo, PointCloudPlyRoundTrip) {
  testing::ScopedTempDir dir;
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) {
    cloud.points.emplace_back(i * 0.1f, 1, 2);
    cloud.colors.emplace_back(i / 10.f, 0.5f, 0);
    cloud.normals.emplace_back(0, 0, 1);
  }
  WritePointCloudPly(dir.path() / "cloud.ply", cloud);
  const PointCloud read = ReadPointCloudPly(dir.path() / "cloud.ply");
  ASSERT_EQ(read.size(), cloud.size());
  ASSERT_TRUE(read.HasColors());
  ASSERT_TRUE(read.HasNormals());
  EXPECT_THAT(read.points[7], testing::MatrixNear(cloud.points[7], 1e-6));
  EXPECT_NEAR(read.colors[7].x(), 0.7f, 1.0f / 255);
}

TEST(MeshIo, RejectsUnknownExtensionAndBrokenFiles) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "mesh.stl", "solid");
  EXPECT_THAT([&] { ReadMesh(dir.path() / "mesh.stl"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("unknown mesh format '.stl'")));
  WriteFileAtomically(dir.path() / "empty.obj", "# nothing\nv 0 0 0\n");
  EXPECT_THAT([&] { ReadMesh(dir.path() / "empty.obj"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("mesh has no triangles")));
  WriteFileAtomically(dir.path() / "broken.ply", "ply\nformat binary_little_endian 1.0\nelement");
  EXPECT_THROW(ReadMesh(dir.path() / "broken.ply"), std::runtime_error);
  EXPECT_THAT([&] { ReadMesh(dir.path() / "missing.obj"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("mesh file not found")));
}

// Open3D crashes on a face of no corners (found by fuzz/ply_fuzzer), reads face indices past the
// vertex list and element counts the file cannot hold: all are errors naming the problem.
TEST(MeshIo, RejectsPlyFaceIndicesOutOfRangeAndShortElements) {
  testing::ScopedTempDir dir;
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  WriteFileAtomically(dir.path() / "good.ply", header + "3 0 1 2\n");
  EXPECT_EQ(ReadMesh(dir.path() / "good.ply").triangles.size(), 1u);
  WriteFileAtomically(dir.path() / "index.ply", header + "3 0 1 29\n");
  EXPECT_THAT([&] { ReadMesh(dir.path() / "index.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("face 0 has vertex index 29 outside the 3 vertices")));
  WriteFileAtomically(dir.path() / "huge.ply", header + "3 0 1 1e300\n");  // no integer holds it (found by fuzzing)
  EXPECT_THAT([&] { ReadMesh(dir.path() / "huge.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("face 0 has vertex index 1.0000000000000001e+300 outside")));
  WriteFileAtomically(dir.path() / "corners.ply", header + "0\n");
  EXPECT_THAT([&] { ReadMesh(dir.path() / "corners.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("face 0 has 0 corners")));
  WriteFileAtomically(dir.path() / "short.ply", header);
  EXPECT_THAT([&] { ReadMesh(dir.path() / "short.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("element 'face' of 1 items is cut short")));
  WriteFileAtomically(dir.path() / "huge.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n0000");
  EXPECT_THAT([&] { ReadPointCloudPly(dir.path() / "huge.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("cut short")));
}

// Open3D reads a PLY header word by word and misreads some (a "property end_header" line made it
// write past its arrays; found by fuzz/ply_fuzzer): any header line that is not one of the
// format's keyword lines is an error naming the line.
TEST(MeshIo, RejectsPlyHeaderLinesItCannotRead) {
  testing::ScopedTempDir dir;
  const auto read_error = [&](const std::string& header_lines) {
    WriteFileAtomically(dir.path() / "cloud.ply", "ply\nformat ascii 1.0\n" + header_lines + "end_header\n0 0 0\n");
    try {
      ReadPointCloudPly(dir.path() / "cloud.ply");
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  EXPECT_EQ(read_error("comment made by hand\nelement vertex 1\n" + xyz), "no error");
  EXPECT_THAT(read_error("element vertex 1\n" + xyz + "property end_header\n"),
              HasSubstr("cloud.ply: PLY header line 7 ('property end_header'): expected 'property TYPE NAME'"));
  EXPECT_THAT(read_error("element vertex 1\n" + xyz + "property float x\n"), HasSubstr("a second property 'x'"));
  EXPECT_THAT(read_error("element vertex 1x\n" + xyz), HasSubstr("the element count is not a count"));
  EXPECT_THAT(read_error("element vertex 1\nproperty float x\nproperty float y\nproperty list uchar float z\n"),
              HasSubstr("vertex property 'z' must be a scalar"));
  EXPECT_THAT(read_error("element vertex 1\n" + xyz + "element face 0\nproperty int vertex_indices\n"),
              HasSubstr("face indices must be a list of integers"));
  EXPECT_THAT(read_error("element vertex 1\n" + xyz + "vertices follow\n"), HasSubstr("unknown keyword 'vertices'"));
  WriteFileAtomically(dir.path() / "open.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz);
  EXPECT_THAT([&] { ReadPointCloudPly(dir.path() / "open.ply"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("PLY header has no end_header line")));
}

}  // namespace
}  // namespace mvf
