#include "render/internal/mesh_builder.h"

#include <cmath>
#include <numbers>

namespace mrsim::render::internal {

namespace {

LitVertex Make(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgba& c) {
  return LitVertex{{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
                   {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
                   {c.r, c.g, c.b, c.a}};
}

}  // namespace

void MeshBuilder::AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                              const Eigen::Vector3d& na, const Eigen::Vector3d& nb, const Eigen::Vector3d& nc,
                              const Rgba& color) {
  v_.push_back(Make(a, na, color));
  v_.push_back(Make(b, nb, color));
  v_.push_back(Make(c, nc, color));
  bounds_.extend(a);
  bounds_.extend(b);
  bounds_.extend(c);
}

void MeshBuilder::AddBox(const Eigen::Vector3d& size, const Eigen::Isometry3d& X, const Rgba& c) {
  const Eigen::Vector3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n(axis) = sign;
      auto corner = [&](double su, double sw) {
        Eigen::Vector3d p;
        p(axis) = sign * h(axis);
        p(u) = su * h(u);
        p(w) = sw * h(w);
        return Eigen::Vector3d(X * p);
      };
      // (u, w) is right-handed with +axis, so this order is CCW seen from +n.
      Eigen::Vector3d p00 = corner(-1, -1), p10 = corner(1, -1), p11 = corner(1, 1), p01 = corner(-1, 1);
      if (sign < 0) std::swap(p10, p01);
      const Eigen::Vector3d nw = X.linear() * n;
      AddTriangle(p00, p10, p11, nw, nw, nw, c);
      AddTriangle(p00, p11, p01, nw, nw, nw, c);
    }
}

void MeshBuilder::AddCylinder(double radius, double length, const Eigen::Isometry3d& X, const Rgba& c, int segments) {
  const double h = length / 2;
  const Eigen::Matrix3d R = X.linear();
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments, a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Eigen::Vector3d d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d b0 = X * Eigen::Vector3d(radius * d0 + Eigen::Vector3d(0, 0, -h));
    const Eigen::Vector3d b1 = X * Eigen::Vector3d(radius * d1 + Eigen::Vector3d(0, 0, -h));
    const Eigen::Vector3d t0 = X * Eigen::Vector3d(radius * d0 + Eigen::Vector3d(0, 0, h));
    const Eigen::Vector3d t1 = X * Eigen::Vector3d(radius * d1 + Eigen::Vector3d(0, 0, h));
    const Eigen::Vector3d n0 = R * d0, n1 = R * d1;
    AddTriangle(b0, b1, t1, n0, n1, n1, c);
    AddTriangle(b0, t1, t0, n0, n1, n0, c);
    const Eigen::Vector3d up = R.col(2), down = -R.col(2);
    const Eigen::Vector3d top = X * Eigen::Vector3d(0, 0, h), bottom = X * Eigen::Vector3d(0, 0, -h);
    AddTriangle(top, t0, t1, up, up, up, c);
    AddTriangle(bottom, b1, b0, down, down, down, c);
  }
}

void MeshBuilder::AddSphere(double radius, const Eigen::Isometry3d& X, const Rgba& c, int stacks, int slices) {
  auto point = [&](int i, int j) {
    const double th = std::numbers::pi * i / stacks, ph = 2 * std::numbers::pi * j / slices;
    return Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  const Eigen::Matrix3d R = X.linear();
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const Eigen::Vector3d a = point(i, j), b = point(i + 1, j), cc = point(i + 1, j + 1), d = point(i, j + 1);
      if (i > 0) AddTriangle(X * (radius * a), X * (radius * b), X * (radius * d), R * a, R * b, R * d, c);
      if (i < stacks - 1) AddTriangle(X * (radius * d), X * (radius * b), X * (radius * cc), R * d, R * b, R * cc, c);
    }
}

void MeshBuilder::AddCone(double radius, double height, const Eigen::Isometry3d& X, const Rgba& c, int segments) {
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d apex = X * Eigen::Vector3d(0, 0, height), center = X.translation();
  const double slope = radius / height;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments, a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Eigen::Vector3d d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d p0 = X * Eigen::Vector3d(radius * d0), p1 = X * Eigen::Vector3d(radius * d1);
    const Eigen::Vector3d n0 = R * (d0 + Eigen::Vector3d(0, 0, slope)).normalized();
    const Eigen::Vector3d n1 = R * (d1 + Eigen::Vector3d(0, 0, slope)).normalized();
    const Eigen::Vector3d na = (n0 + n1).normalized();
    AddTriangle(p0, p1, apex, n0, n1, na, c);
    const Eigen::Vector3d down = -R.col(2);
    AddTriangle(center, p1, p0, down, down, down, c);
  }
}

void MeshBuilder::AddMesh(const sim::TriangleMesh& mesh, const Eigen::Isometry3d& X, const Rgba& c) {
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = X * mesh.vertices[t[0]], b = X * mesh.vertices[t[1]], d = X * mesh.vertices[t[2]];
    Eigen::Vector3d n = (b - a).cross(d - a);
    const double len = n.norm();
    if (!(len > 0)) continue;  // degenerate
    n /= len;
    AddTriangle(a, b, d, n, n, n, c);
  }
}

}  // namespace mrsim::render::internal
