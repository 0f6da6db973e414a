#include "mvf/geometry/mesh.h"

#include <algorithm>
#include <cmath>

#include "mvf/util/check.h"

namespace mvf {

Eigen::AlignedBox3d TriangleMesh::BoundingBox() const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& v : vertices) box.extend(v.cast<double>());
  return box;
}

void TriangleMesh::Transform(const Rigid3d& transform) {
  const Eigen::Matrix3f r = transform.RotationMatrix().cast<float>();
  const Eigen::Vector3f t = transform.translation.cast<float>();
  for (Eigen::Vector3f& v : vertices) v = r * v + t;
  for (Eigen::Vector3f& n : vertex_normals) n = r * n;
}

void TriangleMesh::Scale(double factor) {
  for (Eigen::Vector3f& v : vertices) v *= static_cast<float>(factor);
}

namespace {

// Bilinear lookup with wrap-around, texture coordinates in OBJ convention (v up). Returns BGR in
// [0, 1].
Eigen::Vector3f SampleTexture(const cv::Mat& texture, const Eigen::Vector2f& uv) {
  const float x = uv.x() * texture.cols - 0.5f;
  const float y = (1.0f - uv.y()) * texture.rows - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const int x0 = wrap(static_cast<int>(fx), texture.cols), x1 = wrap(x0 + 1, texture.cols);
  const int y0 = wrap(static_cast<int>(fy), texture.rows), y1 = wrap(y0 + 1, texture.rows);
  auto at = [&](int r, int c) {
    const cv::Vec3b& p = texture.at<cv::Vec3b>(r, c);
    return Eigen::Vector3f(p[0], p[1], p[2]);
  };
  const Eigen::Vector3f value = (1 - ay) * ((1 - ax) * at(y0, x0) + ax * at(y0, x1)) +
                                ay * ((1 - ax) * at(y1, x0) + ax * at(y1, x1));
  return value / 255.0f;
}

}  // namespace

Eigen::Vector3f TriangleMesh::AlbedoAt(std::size_t t, float u, float v) const {
  const Material& material = materials.empty() ? Material() : materials[MaterialOf(t)];
  if (material.texture.empty() || !HasUvs()) {
    return Eigen::Vector3f(material.diffuse.z(), material.diffuse.y(), material.diffuse.x());
  }
  const Eigen::Vector2f* uv = &triangle_uvs[3 * t];
  return SampleTexture(material.texture, (1 - u - v) * uv[0] + u * uv[1] + v * uv[2]);
}

SurfaceSamples SampleSurface(const TriangleMesh& mesh, double spacing, Rng& rng) {
  THROW_CHECK(spacing > 0);
  SurfaceSamples samples;
  if (mesh.triangles.empty()) return samples;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    total += 0.5 * (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                       .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]])
                       .norm();
    cumulative[t] = total;
  }
  const auto count = static_cast<std::size_t>(std::max(1.0, std::round(total / (spacing * spacing))));
  samples.points.reserve(count);
  samples.normals.reserve(count);
  samples.colors.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double pick = rng.Uniform(0, total);
    const std::size_t t = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1);
    const Eigen::Vector3i& tri = mesh.triangles[t];
    double a = rng.Uniform(0, 1), b = rng.Uniform(0, 1);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Eigen::Vector3f& p0 = mesh.vertices[tri[0]];
    const Eigen::Vector3f e1 = mesh.vertices[tri[1]] - p0;
    const Eigen::Vector3f e2 = mesh.vertices[tri[2]] - p0;
    samples.points.push_back(p0 + static_cast<float>(a) * e1 + static_cast<float>(b) * e2);
    samples.normals.push_back(e1.cross(e2).normalized());
    const Eigen::Vector3f bgr = mesh.AlbedoAt(t, static_cast<float>(a), static_cast<float>(b));
    samples.colors.push_back(Eigen::Vector3f(bgr.z(), bgr.y(), bgr.x()));
  }
  return samples;
}

namespace {

// Face f of a box in MakeBoxMesh's order (+x, -x, +y, -y, +z, -z): its normal's axis and sign,
// its tangent axes (u x v = the outward normal) and the lower-left corner of its cell in the
// 3 x 2 uv atlas (cells 1/3 wide, 1/2 high).
struct BoxFace {
  int axis;
  float sign;
  int u_axis, v_axis;
  Eigen::Vector2f atlas_corner;
};

BoxFace BoxFaceOf(int f) {
  BoxFace face{f / 2, f % 2 == 0 ? 1.0f : -1.0f, (f / 2 + 1) % 3, (f / 2 + 2) % 3, {}};
  if (face.sign < 0) std::swap(face.u_axis, face.v_axis);
  face.atlas_corner = Eigen::Vector2f(static_cast<float>(f % 3) / 3.0f, f < 3 ? 0.5f : 0.0f);
  return face;
}

}  // namespace

void AppendGeometry(const TriangleMesh& part, TriangleMesh* mesh) {
  const int offset = static_cast<int>(mesh->vertices.size());
  mesh->vertices.insert(mesh->vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const Eigen::Vector3i& t : part.triangles) mesh->triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size) {
  THROW_CHECK((size.array() > 0).all());
  TriangleMesh mesh;
  const Eigen::Vector3f half = (0.5 * size).cast<float>();
  for (int f = 0; f < 6; ++f) {
    const BoxFace face = BoxFaceOf(f);
    const Eigen::Vector3f normal = face.sign * Eigen::Vector3f::Unit(face.axis);
    const Eigen::Vector3f u = Eigen::Vector3f::Unit(face.u_axis), v = Eigen::Vector3f::Unit(face.v_axis);
    const int base = static_cast<int>(mesh.vertices.size());
    const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : corners) {
      Eigen::Vector3f p = normal.cwiseProduct(half) + c[0] * u.cwiseProduct(half) +
                          c[1] * v.cwiseProduct(half);
      mesh.vertices.push_back(p);
      mesh.vertex_normals.push_back(normal);
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
    mesh.triangles.emplace_back(base, base + 2, base + 3);
    auto uv = [&](int corner) {
      return Eigen::Vector2f(face.atlas_corner.x() + (corners[corner][0] + 1) / 2 / 3.0f,
                             face.atlas_corner.y() + (corners[corner][1] + 1) / 2 / 2.0f);
    };
    for (int corner : {0, 1, 2, 0, 2, 3}) mesh.triangle_uvs.push_back(uv(corner));
  }
  mesh.materials.emplace_back();
  return mesh;
}

TriangleMesh MakeRoundedBoxMesh(const Eigen::Vector3d& size, double radius, int steps) {
  THROW_CHECK(radius > 0 && (size.array() > 2 * radius).all() && steps >= 1);
  const Eigen::Vector3d half = 0.5 * size, inner = half - Eigen::Vector3d::Constant(radius);
  // Grid coordinates along one axis of a face: `steps` rows over each rounded band, the flat part
  // in rows about `radius` apart.
  auto coordinates = [&](int axis) {
    std::vector<double> c;
    for (int k = 0; k < steps; ++k) c.push_back(-half[axis] + radius * k / steps);
    const int flat = std::max(1, static_cast<int>(std::ceil(2 * inner[axis] / radius)));
    for (int k = 0; k < flat; ++k) c.push_back(-inner[axis] + 2 * inner[axis] * k / flat);
    for (int k = 0; k <= steps; ++k) c.push_back(inner[axis] + radius * k / steps);
    return c;
  };
  TriangleMesh mesh;
  for (int f = 0; f < 6; ++f) {
    const BoxFace face = BoxFaceOf(f);
    const int a = face.axis, u_axis = face.u_axis, v_axis = face.v_axis;
    const std::vector<double> us = coordinates(u_axis), vs = coordinates(v_axis);
    const int base = static_cast<int>(mesh.vertices.size());
    std::vector<Eigen::Vector2f> uvs;
    for (const double v : vs) {
      for (const double u : us) {
        Eigen::Vector3d on_box;
        on_box[a] = face.sign * half[a];
        on_box[u_axis] = u;
        on_box[v_axis] = v;
        // The nearest point of the inner box, grown by `radius` towards the grid point.
        const Eigen::Vector3d centre = on_box.cwiseMax(-inner).cwiseMin(inner);
        const Eigen::Vector3d normal = (on_box - centre).normalized();
        mesh.vertices.push_back((centre + radius * normal).cast<float>());
        mesh.vertex_normals.push_back(normal.cast<float>());
        uvs.push_back(face.atlas_corner + Eigen::Vector2f(static_cast<float>((u / half[u_axis] + 1) / 6),
                                                          static_cast<float>((v / half[v_axis] + 1) / 4)));
      }
    }
    const int nu = static_cast<int>(us.size());
    for (int j = 0; j + 1 < static_cast<int>(vs.size()); ++j) {
      for (int i = 0; i + 1 < nu; ++i) {
        const int c00 = j * nu + i, c10 = c00 + 1, c11 = c00 + nu + 1, c01 = c00 + nu;
        mesh.triangles.emplace_back(base + c00, base + c10, base + c11);
        mesh.triangles.emplace_back(base + c00, base + c11, base + c01);
        for (int corner : {c00, c10, c11, c00, c11, c01}) mesh.triangle_uvs.push_back(uvs[corner]);
      }
    }
  }
  mesh.materials.emplace_back();
  return mesh;
}

TriangleMesh MakeCylinderMesh(double radius, double height, int segments) {
  THROW_CHECK(radius > 0 && height > 0 && segments >= 3);
  TriangleMesh mesh;
  const float r = static_cast<float>(radius), h = static_cast<float>(height / 2);
  // Side: segments + 1 columns so the texture seam has its own vertices.
  for (int i = 0; i <= segments; ++i) {
    const double phi = 2 * M_PI * i / segments;
    const Eigen::Vector3f n(static_cast<float>(std::cos(phi)), static_cast<float>(std::sin(phi)), 0);
    mesh.vertices.push_back(Eigen::Vector3f(r * n.x(), r * n.y(), -h));
    mesh.vertices.push_back(Eigen::Vector3f(r * n.x(), r * n.y(), h));
    mesh.vertex_normals.push_back(n);
    mesh.vertex_normals.push_back(n);
  }
  for (int i = 0; i < segments; ++i) {
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * i + 2, t1 = 2 * i + 3;
    const float u0 = static_cast<float>(i) / segments, u1 = static_cast<float>(i + 1) / segments;
    mesh.triangles.emplace_back(b0, b1, t1);
    mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {{u0, 0.25f}, {u1, 0.25f}, {u1, 1.0f}});
    mesh.triangles.emplace_back(b0, t1, t0);
    mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {{u0, 0.25f}, {u1, 1.0f}, {u0, 1.0f}});
  }
  // Caps: a centre vertex and a ring each, flat normals.
  for (int cap = 0; cap < 2; ++cap) {
    const float z = cap == 0 ? h : -h;
    const Eigen::Vector3f n(0, 0, cap == 0 ? 1.f : -1.f);
    const Eigen::Vector2f centre_uv(cap == 0 ? 0.125f : 0.375f, 0.125f);
    const int centre = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(0, 0, z);
    mesh.vertex_normals.push_back(n);
    for (int i = 0; i < segments; ++i) {
      const double phi = 2 * M_PI * i / segments;
      mesh.vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
      mesh.vertex_normals.push_back(n);
    }
    for (int i = 0; i < segments; ++i) {
      const int a = centre + 1 + i, b = centre + 1 + (i + 1) % segments;
      const double pa = 2 * M_PI * i / segments, pb = 2 * M_PI * (i + 1) / segments;
      const Eigen::Vector2f uva = centre_uv + 0.12f * Eigen::Vector2f(std::cos(pa), std::sin(pa));
      const Eigen::Vector2f uvb = centre_uv + 0.12f * Eigen::Vector2f(std::cos(pb), std::sin(pb));
      if (cap == 0) {
        mesh.triangles.emplace_back(centre, a, b);
        mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {centre_uv, uva, uvb});
      } else {
        mesh.triangles.emplace_back(centre, b, a);
        mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {centre_uv, uvb, uva});
      }
    }
  }
  mesh.materials.emplace_back();
  return mesh;
}

TriangleMesh MakeRevolvedMesh(const std::vector<Eigen::Vector2d>& profile, int segments) {
  THROW_CHECK(profile.size() >= 2 && segments >= 3);
  for (std::size_t k = 0; k < profile.size(); ++k) {
    THROW_CHECK(profile[k].x() > 0);
    if (k > 0) THROW_CHECK(profile[k].y() > profile[k - 1].y());
  }
  TriangleMesh mesh;
  const std::size_t rings = profile.size();
  const double z0 = profile.front().y(), z1 = profile.back().y();
  // Side: per ring, segments + 1 vertices (the texture seam has its own); the normal of a ring
  // is perpendicular to the profile's mean tangent there.
  for (std::size_t k = 0; k < rings; ++k) {
    const Eigen::Vector2d tangent =
        (profile[std::min(k + 1, rings - 1)] - profile[k == 0 ? 0 : k - 1]).normalized();
    const Eigen::Vector2d outward(tangent.y(), -tangent.x());  // (radial, z)
    for (int i = 0; i <= segments; ++i) {
      const double phi = 2 * M_PI * i / segments;
      const double c = std::cos(phi), s = std::sin(phi);
      mesh.vertices.emplace_back(static_cast<float>(profile[k].x() * c), static_cast<float>(profile[k].x() * s),
                                 static_cast<float>(profile[k].y()));
      mesh.vertex_normals.push_back(Eigen::Vector3f(static_cast<float>(outward.x() * c), static_cast<float>(outward.x() * s),
                                                    static_cast<float>(outward.y()))
                                        .normalized());
    }
  }
  const auto at = [&](std::size_t k, int i) { return static_cast<int>(k * (segments + 1) + i); };
  for (std::size_t k = 0; k + 1 < rings; ++k) {
    const float v0 = static_cast<float>((profile[k].y() - z0) / (z1 - z0));
    const float v1 = static_cast<float>((profile[k + 1].y() - z0) / (z1 - z0));
    for (int i = 0; i < segments; ++i) {
      const float u0 = static_cast<float>(i) / segments, u1 = static_cast<float>(i + 1) / segments;
      mesh.triangles.emplace_back(at(k, i), at(k, i + 1), at(k + 1, i + 1));
      mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {{u0, v0}, {u1, v0}, {u1, v1}});
      mesh.triangles.emplace_back(at(k, i), at(k + 1, i + 1), at(k + 1, i));
      mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {{u0, v0}, {u1, v1}, {u0, v1}});
    }
  }
  for (const bool top : {false, true}) {
    const Eigen::Vector2d& end = top ? profile.back() : profile.front();
    const Eigen::Vector3f n(0, 0, top ? 1.f : -1.f);
    const int centre = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(0, 0, static_cast<float>(end.y()));
    mesh.vertex_normals.push_back(n);
    for (int i = 0; i < segments; ++i) {
      const double phi = 2 * M_PI * i / segments;
      mesh.vertices.emplace_back(static_cast<float>(end.x() * std::cos(phi)), static_cast<float>(end.x() * std::sin(phi)),
                                 static_cast<float>(end.y()));
      mesh.vertex_normals.push_back(n);
    }
    const Eigen::Vector2f corner(0.01f, 0.01f);
    for (int i = 0; i < segments; ++i) {
      const int a = centre + 1 + i, b = centre + 1 + (i + 1) % segments;
      if (top) mesh.triangles.emplace_back(centre, a, b);
      else mesh.triangles.emplace_back(centre, b, a);
      mesh.triangle_uvs.insert(mesh.triangle_uvs.end(), {corner, corner, corner});
    }
  }
  mesh.materials.emplace_back();
  return mesh;
}

}  // namespace mvf
